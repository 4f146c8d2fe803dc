"""The tracks' filters (:mod:`warnsim.tracker`) inside the sensor layer: what the IMM buys
over a single filter on the production preset's noise, latency handled by running the
filters behind, a stopped target, the compiled kernels against plain Python, and the causal
predictor's use of a tracked scene.

The figures the docs quote (``warnsim/sensors.py``, ``production.sources.yaml``) are
measured here: a lead at 20 m/s, 30 m ahead, braking at 6 m/s^2 from step 100, 20 seeds.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from warnsim.config import CausalParams, load_config
from warnsim.planner.causal import CausalPredictor
from warnsim.scene import Scene
from warnsim.sensors import Perception, PerceptionParams, SensorParams, TrackerParams
from warnsim.tracker import VAR_MIN, Filters, imm_correct, imm_predict

DT = 0.1
EGO_Y = -1.6
ONSET = 100


def lead_scene(t: float, r: float, v: float, a: float, ego_s: float, ego_v: float,
               dy: float = 0.0) -> Scene:
    return Scene(t=t, ego_s=ego_s, ego_v=ego_v, ego_a=0.0, ego_y=EGO_Y, ego_lane=0,
                 ego_length=5.0, ego_lane_y=EGO_Y, lane_width=3.2, ids=("lead",),
                 s=np.array([ego_s + r + 5.0]), v=np.array([v]), a=np.array([a]),
                 y=np.array([EGO_Y + dy]), vy=np.zeros(1), lane=np.zeros(1, dtype=int),
                 length=np.array([5.0]), width=np.array([1.8]), lane_ys=(EGO_Y,))


def braking_lead(steps: int = 160, decel: float = 6.0, onset: int = ONSET) -> list[Scene]:
    """Ego and lead at 20 m/s, 30 m apart; the lead brakes from step ``onset`` to a stop."""
    out = []
    for k in range(steps):
        t, tb = k * DT, max(0.0, (k - onset) * DT)
        stop = 20.0 / decel
        tb_ = min(tb, stop)
        v = max(0.0, 20.0 - decel * tb)
        lead_s = 20.0 * t - 0.5 * decel * tb_ * tb_ - (20.0 * (tb - tb_) if tb > stop else 0.0)
        out.append(lead_scene(t, 30.0 + lead_s - 20.0 * t, v,
                              -decel if (k >= onset and v > 0.0) else 0.0, 100.0 + 20.0 * t,
                              20.0))
    return out


def response(p: PerceptionParams, seeds: int = 20, decel: float = 6.0
             ) -> tuple[float, float, float]:
    """Mean over the seeds of: the SD of the reported acceleration while the lead holds its
    speed (steps 30-99), and the time after the onset at which it first reports half and 90 %
    of the brake."""
    sd, t50, t90 = [], [], []
    truth = braking_lead(decel=decel)
    for seed in range(seeds):
        per = Perception(p, seed, DT)
        a = np.array([(o.a[0] if o.ids else np.nan) for o in map(per.observe, truth)])
        sd.append(np.nanstd(a[30:ONSET]))
        post = a[ONSET:]
        t50.append(np.argmax(post < -0.5 * decel) * DT)
        t90.append(np.argmax(post < -0.9 * decel) * DT)
    return float(np.mean(sd)), float(np.mean(t50)), float(np.mean(t90))


def production() -> PerceptionParams:
    return load_config().sensors


def test_the_imm_is_both_smoother_and_quicker_than_a_single_filter() -> None:
    """The production tracker against a single constant-acceleration filter (both models at
    3 m/s^3, the compromise value of a single filter): less acceleration noise while the lead
    holds its speed, and the brake reported sooner. The figures are the ones quoted in
    ``warnsim/sensors.py`` and ``production.sources.yaml``."""
    p = production()
    sd, t50, t90 = response(p)
    single = dataclasses.replace(p, tracker=dataclasses.replace(
        p.tracker, jerk_sigma=3.0, manoeuvre_jerk_sigma=3.0))
    sd1, t50_1, t90_1 = response(single)
    assert sd < 0.2 and t50 <= 0.3 and t90 <= 0.35  # measured: 0.15, 0.25 s, 0.30 s
    assert sd1 > 0.2 and t90_1 > 0.55  # measured: 0.25, 0.41 s, 0.64 s
    assert sd < 0.7 * sd1 and t50 < t50_1 and t90 < 0.6 * t90_1


def test_latency_is_the_time_a_change_takes_to_reach_the_object_list() -> None:
    """The production preset with its latency (0.1 s) and without: the same tracker, a brake
    reported one step later, the steady lead no noisier."""
    p = production()
    assert p.radar.latency == p.camera.latency == 0.1
    now = dataclasses.replace(p, radar=dataclasses.replace(p.radar, latency=0.0),
                              camera=dataclasses.replace(p.camera, latency=0.0))
    sd, t50, _ = response(p)
    sd0, t50_0, _ = response(now)
    assert t50 == pytest.approx(t50_0 + 0.1, abs=0.06)
    assert sd == pytest.approx(sd0, rel=0.25)


def test_sensors_of_different_latencies_are_fused_at_the_latest_ones_step() -> None:
    """Exact radar 0.1 s late and exact camera 0.3 s late: the filters wait for the camera, so
    the first track appears at step 3, a lead at a steady speed is reported where it is now,
    and both sensors' detections are used (the fused lateral position is the
    inverse-variance mean of the two)."""
    rad = SensorParams(latency=0.1, sigma_lateral=0.3)
    cam = SensorParams(latency=0.3, sigma_lateral=0.1)
    p = PerceptionParams(rad, cam, TrackerParams(1, 0))
    truth = [lead_scene(k * DT, 25.0 + 2.0 * k * DT, 12.0, 0.0, 100.0 + 10.0 * k * DT, 10.0)
             for k in range(200)]
    per = Perception(p, 3, DT)
    outs = [per.observe(sc) for sc in truth]
    assert [bool(o.ids) for o in outs[:4]] == [False, False, False, True]
    for k in range(3, len(truth)):
        assert outs[k].s[0] == pytest.approx(truth[k].s[0], abs=1e-6)
        assert outs[k].v[0] == pytest.approx(12.0, abs=1e-6)
    # the lateral estimate's SD over the run is below what the camera alone gives
    cam_only = PerceptionParams(SensorParams(enabled=False), cam, TrackerParams(1, 0))
    per1 = Perception(cam_only, 3, DT)
    one = [per1.observe(sc) for sc in truth]
    err = np.array([o.y[0] - EGO_Y for o in outs[50:]])
    err1 = np.array([o.y[0] - EGO_Y for o in one[50:]])
    assert err.std() < err1.std()


def test_a_stopped_target_never_reverses() -> None:
    p = production()

    def at(k: int) -> Scene:  # both brake from step 100, the lead at 8 m/s^2, the ego at 6
        t, tb = k * DT, max(0.0, (k - ONSET) * DT)
        tl, te = min(tb, 2.5), min(tb, 20.0 / 6.0)
        lead = 20.0 * (t - tb) + 20.0 * tl - 4.0 * tl * tl
        ego = 20.0 * (t - tb) + 20.0 * te - 3.0 * te * te
        return lead_scene(t, 30.0 + lead - ego, max(0.0, 20.0 - 8.0 * tb), 0.0, 100.0 + ego,
                          max(0.0, 20.0 - 6.0 * tb))

    truth = [at(k) for k in range(200)]
    for seed in range(5):
        per = Perception(p, seed, DT)
        outs = [per.observe(sc) for sc in truth]
        v = np.array([o.v[0] for o in outs if o.ids])
        assert (v >= 0.0).all()
        # the stopped lead (from step 125) is reported about stopped
        stopped = [o.v[0] for o, t in zip(outs, truth, strict=True)
                   if o.ids and t.t >= 13.5]
        assert len(stopped) > 5 and max(stopped) < 0.5


def test_the_manoeuvre_model_takes_over_at_a_brake_and_hands_back() -> None:
    p = production()
    per = Perception(p, 1, DT)
    mu = []
    for sc in braking_lead(steps=220, decel=6.0):
        per.observe(sc)
        tr = per._tracks.get("lead")
        mu.append(math.nan if tr is None else float(tr.mu[1]))
    mu_arr = np.array(mu)
    assert mu_arr[60:ONSET].mean() < 0.2  # holding its speed: the quiet model
    assert mu_arr[ONSET + 1:ONSET + 5].max() > 0.8  # the onset: the manoeuvre model
    assert mu_arr[ONSET + 15:ONSET + 30].mean() < 0.3  # a steady brake: quiet again


def test_noise_free_measurements_are_taken_with_the_variance_floor() -> None:
    """Exact sensors: a brake's onset is followed without ringing (the floor
    :data:`VAR_MIN`); a steady target is still reported exactly."""
    exact = PerceptionParams(SensorParams(latency=0.1), SensorParams(enabled=False),
                             TrackerParams(1, 0))
    truth = braking_lead(decel=5.0)
    per = Perception(exact, 0, DT)
    a = np.array([o.a[0] if o.ids else math.nan for o in map(per.observe, truth)])
    assert np.abs(a[20:ONSET]).max() < 1e-9
    after = a[ONSET + 2:ONSET + 12]
    assert np.all(np.abs(np.diff(after)) < 1.0)  # no swing from step to step
    assert abs(a[ONSET + 20] + 5.0) < 0.05
    assert VAR_MIN > 0.0


def test_compiled_kernels_agree_with_plain_python() -> None:
    rng = np.random.default_rng(5)
    filters = Filters(DT, production().tracker)
    X = rng.normal(size=(2, 3))
    A = rng.normal(size=(2, 3, 3))
    P = np.einsum("mij,mkj->mik", A, A) + np.eye(3)
    mu = np.array([0.3, 0.7])
    args = (X.copy(), P.copy(), mu.copy())
    ref = (X.copy(), P.copy(), mu.copy())
    for fn, out in ((imm_predict, args), (getattr(imm_predict, "py_func", imm_predict), ref)):
        fn(*out, filters.Pi, filters.F, filters.Q)
    for fn, out in ((imm_correct, args), (getattr(imm_correct, "py_func", imm_correct), ref)):
        fn(*out, 0.3, -0.2, 0.04, 0.01)
    for x, y in zip(args, ref, strict=True):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-12)
    assert math.isclose(float(args[2].sum()), 1.0)


def test_the_causal_predictor_reads_a_tracked_scene_as_filtered() -> None:
    """On the sensors' object list (``tracked``) the causal predictor takes the tracker's
    speed and acceleration as they are; on an exact scene it runs its own speed filter."""
    settings = CausalParams()  # priors 0.5, 0.3, 0.18, 0.02
    sc = lead_scene(0.0, 20.0, 12.0, -3.0, 100.0, 14.0)
    tracked = dataclasses.replace(sc, tracked=True)
    for first in (sc, tracked):
        pred = CausalPredictor(settings, DT, 0.03)
        pred.update(first)
        nxt = dataclasses.replace(first, t=DT, v=np.array([11.7]))
        pred.update(nxt)
        x = pred.tracks["lead"].x
        if first.tracked:
            assert tuple(x) == (11.7, -3.0)
        else:
            assert x[0] != 11.7 and x[1] != -3.0  # its own filter's estimate
