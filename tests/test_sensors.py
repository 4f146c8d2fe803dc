"""The sensor layer (:mod:`warnsim.sensors`) against the ground truth of synthetic scenes:
each effect on its own, with the other values ideal.

Statistical checks use tolerances of ``Z`` standard errors of the sample (a false failure
about once in 16 000 checks; every draw is seeded, so a run is repeatable).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from warnsim.scenario import load_scenario
from warnsim.scene import Scene
from warnsim.sensors import (
    CLUTTER_RANGE,
    Perception,
    PerceptionParams,
    SensorParams,
    TrackerParams,
)
from warnsim.sumo.world import SumoWorld

ROOT = Path(__file__).resolve().parents[1]
DT = 0.1
LANE_YS = (-4.8, -1.6)
EGO_S, EGO_Y = 100.0, LANE_YS[0]
Z = 4.0
OFF = SensorParams(enabled=False)


@dataclass(frozen=True)
class T:
    """A target by its relative state: range to its rear bumper, lateral offset."""

    vid: str
    r: float
    dy: float = 0.0
    v: float = 10.0
    a: float = 0.0
    vy: float = 0.0
    length: float = 5.0
    width: float = 1.8


def scene(t: float, targets: list[T], ego_s: float = EGO_S, ego_v: float = 10.0,
          ego_y: float = EGO_Y) -> Scene:
    n = len(targets)

    def col(f: str) -> np.ndarray:
        return np.array([getattr(x, f) for x in targets], dtype=float).reshape(n)

    y = ego_y + col("dy")
    return Scene(t=t, ego_s=ego_s, ego_v=ego_v, ego_a=0.3, ego_y=ego_y, ego_lane=0,
                 ego_length=5.0, ego_lane_y=LANE_YS[0], lane_width=3.2,
                 ids=tuple(x.vid for x in targets), s=ego_s + col("r") + col("length"),
                 v=col("v"), a=col("a"), y=y, vy=col("vy"),
                 lane=np.abs(y[:, None] - np.array(LANE_YS)[None, :]).argmin(axis=1)
                 if n else np.zeros(0, dtype=int),
                 length=col("length"), width=col("width"), lane_ys=LANE_YS)


def params(radar: SensorParams = OFF, camera: SensorParams = OFF, confirm: int = 1,
           coast: int = 0) -> PerceptionParams:
    return PerceptionParams(radar, camera, TrackerParams(confirm, coast))


def run(p: PerceptionParams, scenes: list[Scene], seed: int = 1) -> list[Scene]:
    per = Perception(p, seed, DT)
    return [per.observe(sc) for sc in scenes]


def run_det(p: PerceptionParams, scenes: list[Scene], seed: int = 1
            ) -> tuple[list[Scene], list[dict]]:
    """The object lists and each step's raw detections (:attr:`Perception.detections`)."""
    per = Perception(p, seed, DT)
    outs, dets = [], []
    for sc in scenes:
        outs.append(per.observe(sc))
        dets.append(dict(per.detections))
    return outs, dets


def measured(dets: list[dict], truth: list[Scene], vid: str, lag: int = 0
             ) -> list[tuple[float, float, float] | None]:
    """Per step, ``vid``'s detection (the one of latency ``lag``) as (range, range rate,
    lateral offset) from the ego of the measurement's time, or None."""
    out: list[tuple[float, float, float] | None] = []
    for k, d in enumerate(dets):
        got = [x for x in d.get(vid, []) if x.lag == lag]
        if not got:
            out.append(None)
            continue
        x, then = got[0], truth[k - lag]
        n = float(then.length[then.ids.index(vid)])
        out.append((x.s - n - then.ego_s, x.v - then.ego_v, x.y - then.ego_y))
    return out


def static(targets: list[T], steps: int, **kw: float) -> list[Scene]:
    return [scene(k * DT, targets, **kw) for k in range(steps)]


def rel(out: Scene, vid: str) -> tuple[float, float, float] | None:
    """(range, range rate, lateral offset) of ``vid`` in a perceived scene, or None."""
    if vid not in out.ids:
        return None
    i = out.ids.index(vid)
    return (float(out.s[i] - out.length[i] - out.ego_s), float(out.v[i] - out.ego_v),
            float(out.y[i] - out.ego_y))


def seen(outs: list[Scene], vid: str) -> np.ndarray:
    return np.array([vid in o.ids for o in outs])


def within_binomial(hits: int, n: int, p: float) -> bool:
    return abs(hits - n * p) <= Z * math.sqrt(n * p * (1 - p)) + 1e-9


# ---------------------------------------------------------------- ideal and exact
def test_ideal_values_return_the_very_same_scene() -> None:
    per = Perception(PerceptionParams(), 3, DT)
    sc = scene(0.0, [T("lead", 20.0), T("follower", -15.0)])
    assert per.ideal
    assert per.observe(sc) is sc
    # values that do nothing with the others ideal keep it ideal
    quiet = SensorParams(false_duration=2.0, occlusion=True, p_detect_occluded=1.0)
    assert Perception(PerceptionParams(quiet, quiet), 3, DT).ideal


@pytest.mark.parametrize("where, change", [
    ("radar", {"enabled": False}), ("camera", {"enabled": False}),
    ("radar", {"range_max": 200.0}), ("camera", {"fov": 50.0}),
    ("radar", {"occlusion": True, "p_detect_occluded": 0.5}),
    ("camera", {"sigma_range": 0.1}), ("radar", {"sigma_range_frac": 0.01}),
    ("radar", {"sigma_range_rate": 0.1}), ("camera", {"sigma_lateral": 0.1}),
    ("radar", {"latency": 0.1}), ("camera", {"p_detect": 0.99}),
    ("radar", {"false_rate": 0.1}), ("tracker", {"confirm": 2}), ("tracker", {"coast": 1}),
])
def test_any_value_off_ideal_makes_a_perceived_scene(where: str, change: dict) -> None:
    base = PerceptionParams()
    p = dataclasses.replace(base, **{where: dataclasses.replace(getattr(base, where),
                                                                **change)})
    per = Perception(p, 3, DT)
    sc = scene(0.0, [T("lead", 20.0)])
    assert not per.ideal
    assert per.observe(sc) is not sc


def test_exact_sensors_see_the_true_state_of_the_targets_ahead_only() -> None:
    exact = SensorParams(range_max=1e6)
    targets = [T("lead", 20.0, 0.0, 8.0, -1.0, 0.0, 4.5, 1.7), T("left", 35.0, 3.2, 12.0),
               T("truck", 60.0, 0.0, 9.0, length=12.0, width=2.5), T("beside", -2.0, 3.2),
               T("follower", -15.0)]
    sc = scene(0.0, targets)
    out = Perception(params(exact, exact), 3, DT).observe(sc)
    assert out.ids == ("lead", "left", "truck")
    for f in ("s", "v", "y", "length", "width", "lane"):
        np.testing.assert_array_equal(getattr(out, f), getattr(sc, f)[:3])
    for f in ("t", "ego_s", "ego_v", "ego_a", "ego_y", "ego_lane", "ego_length",
              "ego_lane_y", "lane_width", "lane_ys", "scripts"):
        assert getattr(out, f) == getattr(sc, f), f
    assert out.leader()[:2] == sc.leader()[:2]


# ---------------------------------------------------------------- range and field of view
@pytest.mark.parametrize("sensor", ["radar", "camera"])
def test_range_cut_off(sensor: str) -> None:
    sp = SensorParams(range_max=80.0)
    p = params(**{sensor: sp})
    out = run(p, [scene(0.0, [T("in", 79.99), T("out", 80.01), T("edge", 80.0),
                              T("behind", -10.0)])])[0]
    assert out.ids == ("in", "edge")


@pytest.mark.parametrize("fov", [20.0, 90.0, 180.0])
def test_field_of_view_cut_off(fov: float) -> None:
    half = math.radians(fov / 2)
    r = 30.0
    eps = 1e-4

    def at(angle: float, vid: str) -> T:
        return T(vid, r, r * math.tan(angle)) if abs(angle) < math.pi / 2 - 1e-6 else \
            T(vid, 1e-3, math.copysign(50.0, angle))

    p = params(SensorParams(fov=fov))
    out = run(p, [scene(0.0, [at(half - eps, "in_left"), at(-(half - eps), "in_right"),
                              at(half + eps, "out_left"), at(-(half + eps), "out_right")])])
    expect = ("in_left", "in_right") if fov < 180.0 else ("in_left", "in_right",
                                                          "out_left", "out_right")
    assert out[0].ids == expect


# ---------------------------------------------------------------- occlusion
def test_camera_never_sees_behind_the_lead_radar_sees_it_now_and_then() -> None:
    targets = [T("lead", 20.0), T("stopped", 50.0, 0.3, 0.0), T("beside", 50.0, 3.2)]
    scenes = static(targets, 2000)
    cam = run(params(camera=SensorParams(occlusion=True, p_detect_occluded=0.0)), scenes)
    assert seen(cam, "lead").all() and seen(cam, "beside").all()
    assert not seen(cam, "stopped").any()
    rad = run(params(SensorParams(occlusion=True, p_detect_occluded=0.3)), scenes)
    assert seen(rad, "lead").all() and seen(rad, "beside").all()
    assert within_binomial(int(seen(rad, "stopped").sum()), len(scenes), 0.3)
    # without occlusion the hidden car is as visible as any
    assert seen(run(params(camera=SensorParams()), scenes), "stopped").all()


def _clear(lead_dy: float, lead_r: float, lead_w: float, tgt_dy: float, tgt_r: float
           ) -> bool:
    """Whether the segment from the ego's front centre to the target's rear centre misses
    the lead's rear face (a segment across the lead at its range): both face ends lie on
    the same side of the line of sight."""
    def side(py: float, px: float) -> float:
        return tgt_r * py - tgt_dy * px  # cross product of (tgt_r, tgt_dy) and (px, py)
    return side(lead_dy - lead_w / 2, lead_r) * side(lead_dy + lead_w / 2, lead_r) > 0


@pytest.mark.parametrize("tgt_dy", [0.0, 0.6])
def test_a_cut_out_reveals_the_stopped_car_once_the_line_of_sight_clears(tgt_dy: float
                                                                         ) -> None:
    """The lead drifts to the left lane (0.05 m a step) and the camera first reports the
    stopped car at the step the line of sight clears the lead's rear face."""
    steps = 80
    lead_dy = [0.05 * k for k in range(steps)]
    scenes = [scene(k * DT, [T("lead", 25.0, lead_dy[k], vy=0.5),
                             T("stopped", 60.0, tgt_dy, 0.0)]) for k in range(steps)]
    outs = run(params(camera=SensorParams(occlusion=True, p_detect_occluded=0.0)), scenes)
    clear = np.array([_clear(d, 25.0, 1.8, tgt_dy, 60.0) for d in lead_dy])
    assert 0 < clear.argmax() < steps - 1  # it clears during the run
    np.testing.assert_array_equal(seen(outs, "stopped"), clear)
    assert seen(outs, "lead").all()


# ---------------------------------------------------------------- noise
@pytest.mark.parametrize("r, s_r, frac", [(20.0, 0.3, 0.0), (20.0, 0.2, 0.01),
                                          (120.0, 0.2, 0.01), (60.0, 0.0, 0.02)])
def test_noise_mean_zero_and_sd_as_configured(r: float, s_r: float, frac: float) -> None:
    n = 4000
    sp = SensorParams(sigma_range=s_r, sigma_range_frac=frac, sigma_range_rate=0.4,
                      sigma_lateral=0.25)
    tgt = T("lead", r, 0.4, 7.0)
    truth = static([tgt], n)
    outs, dets = run_det(params(sp), truth)
    err = np.array(measured(dets, truth, "lead")) - np.array([r, 7.0 - 10.0, 0.4])
    sds = np.array([math.hypot(s_r, frac * r), 0.4, 0.25])
    for q in range(3):
        e, sd = err[:, q], sds[q]
        assert abs(e.mean()) <= Z * sd / math.sqrt(n), q
        assert abs(e.std(ddof=1) - sd) <= Z * sd / math.sqrt(2 * (n - 1)), q
        lag1 = np.corrcoef(e[1:], e[:-1])[0, 1]
        assert abs(lag1) <= Z / math.sqrt(n), q  # white from cycle to cycle
    # the three errors are independent of each other
    c = np.corrcoef(err.T)
    assert np.all(np.abs(c[np.triu_indices(3, 1)]) <= Z / math.sqrt(n))
    # the perceived lane is the one nearest the estimated lateral position
    y = np.array([o.y[0] for o in outs])
    lanes = np.array([o.lane[0] for o in outs])
    np.testing.assert_array_equal(lanes, np.abs(y[:, None] - np.array(LANE_YS)).argmin(1))


def test_range_sd_grows_with_range_by_sigma_range_frac() -> None:
    n = 3000
    sp = SensorParams(sigma_range=0.1, sigma_range_frac=0.02)
    near, far = T("near", 10.0, 0.0), T("far", 100.0, 3.2)
    truth = static([near, far], n)
    _, dets = run_det(params(sp), truth)
    sd = {t.vid: np.std([m[0] - t.r for m in measured(dets, truth, t.vid)], ddof=1)
          for t in (near, far)}
    for t in (near, far):
        want = math.hypot(0.1, 0.02 * t.r)
        assert abs(sd[t.vid] - want) <= Z * want / math.sqrt(2 * (n - 1))
    assert sd["far"] > 5 * sd["near"]


# ---------------------------------------------------------------- latency
def _moving(k: int) -> Scene:
    """Ego and lead both change speed and the lead drifts sideways: every relative quantity
    changes from step to step."""
    t = k * DT
    ego_s = 100.0 + 15.0 * t + 0.5 * math.sin(t)
    ego_v = 15.0 + 0.5 * math.cos(t)
    r = 30.0 + 3.0 * math.sin(0.7 * t) + 0.2 * t * t
    return scene(t, [T("lead", r, 0.3 * math.sin(0.5 * t), 12.0 + 2.0 * math.sin(0.3 * t))],
                 ego_s=ego_s, ego_v=ego_v, ego_y=EGO_Y + 0.1 * math.sin(t))


@pytest.mark.parametrize("sensor, latency", [("radar", 0.2), ("camera", 0.5)])
def test_latency_lags_the_relative_state_by_exactly_the_configured_time(sensor: str,
                                                                       latency: float
                                                                       ) -> None:
    """A detection at step k is the relative state of step k - lag, in the road frame of
    then (the ego's own position of then), and of no other step."""
    lag = round(latency / DT)
    truth = [_moving(k) for k in range(60)]
    outs, dets = run_det(params(**{sensor: SensorParams(latency=latency)}), truth)
    assert not any(o.ids for o in outs[:lag])  # the pipeline fills first
    assert not any(dets[:lag])
    got = measured(dets, truth, "lead", lag)
    for k in range(lag, len(truth)):
        np.testing.assert_allclose(got[k], rel(truth[k - lag], "lead"), rtol=0, atol=1e-9)
        d = dets[k]["lead"][0]
        i = truth[k - lag].ids.index("lead")  # where the lead was then
        assert d.s == pytest.approx(truth[k - lag].s[i], abs=1e-9)
        assert outs[k].ego_s == truth[k].ego_s and outs[k].ego_v == truth[k].ego_v
        for other in (lag - 1, lag + 1):  # and not any other lag
            if 0 <= k - other < len(truth):
                assert abs(got[k][0] - rel(truth[k - other], "lead")[0]) > 1e-6


def test_latency_delays_a_change_in_the_object_list_by_exactly_the_configured_time() -> None:
    """Exact sensors, latency 0.3 s: a lead driving at a steady speed is reported where it is
    now (the tracker runs its late measurements on); its brake from step 20 (its speed first
    lower at step 21) changes nothing in the object list before step 21 + 3, and shows
    then."""
    lag, onset, steps = 3, 20, 40

    def at(k: int) -> Scene:
        t, tb = k * DT, max(0.0, (k - onset) * DT)
        v = 12.0 - 5.0 * tb
        r = 25.0 + 2.0 * t - 2.5 * tb * tb
        return scene(t, [T("lead", r, 0.0, v, -5.0 if k >= onset else 0.0)],
                     ego_s=EGO_S + 10.0 * t)

    truth = [at(k) for k in range(steps)]
    late = run(params(SensorParams(latency=lag * DT)), truth)
    steady = run(params(SensorParams(latency=lag * DT)), [
        scene(k * DT, [T("lead", 25.0 + 2.0 * k * DT, 0.0, 12.0)], ego_s=EGO_S + 10.0 * k * DT)
        for k in range(steps)])
    for k in range(lag, onset):  # the state of now, while nothing has changed
        assert rel(late[k], "lead") == pytest.approx(rel(truth[k], "lead"), abs=1e-6)
    for k in range(lag, onset + lag + 1):  # the brake not seen yet
        assert late[k].s[0] == steady[k].s[0] and late[k].v[0] == steady[k].v[0]
    k = onset + lag + 1  # the first measurement of a changed state: step onset + 1's
    assert late[k].v[0] < steady[k].v[0] - 0.1 and late[k].a[0] < -1.0


# ---------------------------------------------------------------- detection and tracks
def test_detection_probability_per_cycle() -> None:
    n = 3000
    outs = run(params(SensorParams(p_detect=0.7)), static([T("lead", 30.0)], n))
    hits = seen(outs, "lead")
    assert within_binomial(int(hits.sum()), n, 0.7)
    # independent from cycle to cycle: a detection after a detection as often as after a miss
    after_hit, after_miss = hits[1:][hits[:-1]], hits[1:][~hits[:-1]]
    assert within_binomial(int(after_hit.sum()), len(after_hit), 0.7)
    assert within_binomial(int(after_miss.sum()), len(after_miss), 0.7)


def _reference_tracker(detected: np.ndarray, confirm: int, coast: int) -> np.ndarray:
    """Reported or not, per step, from the detections, by the tracker's rules as stated."""
    out = np.zeros(len(detected), dtype=bool)
    run_, confirmed, misses = 0, False, 0
    for k, d in enumerate(detected):
        if d:
            run_ += 1
            misses = 0
            confirmed = confirmed or run_ >= confirm
            out[k] = confirmed
        else:
            run_ = 0
            if confirmed and misses < coast:
                misses += 1
                out[k] = True
            else:
                confirmed, misses = False, 0
    return out


@pytest.mark.parametrize("confirm, coast", [(1, 0), (3, 0), (2, 2), (4, 5)])
def test_tracks_are_confirmed_coasted_lost_and_reacquired(confirm: int, coast: int) -> None:
    """The same seed gives the same detections (common random numbers), so the tracker's
    output with ``confirm`` and ``coast`` follows from the raw detections of ``(1, 0)``."""
    n = 1500
    sp = SensorParams(p_detect=0.6)
    scenes = static([T("lead", 30.0)], n)
    raw = seen(run(params(sp), scenes, seed=5), "lead")
    got = seen(run(params(sp, confirm=confirm, coast=coast), scenes, seed=5), "lead")
    np.testing.assert_array_equal(got, _reference_tracker(raw, confirm, coast))
    if (confirm, coast) != (1, 0):
        assert (got != raw).any()


def test_a_coasted_track_moves_at_its_last_velocity_then_is_dropped() -> None:
    """A car passes in front of the lead for six steps (the camera cannot see the lead then):
    the lead's track is held for ``coast`` steps, moving at its speed, then dropped and
    re-confirmed after ``confirm`` detections."""
    confirm, coast = 2, 3
    steps, hide = 30, range(10, 16)

    def at(k: int) -> Scene:
        lead = T("lead", 20.0 + 2.0 * k * DT, 0.0, 12.0)  # 2 m/s faster than the ego
        cross = [T("crossing", 10.0, 0.0)] if k in hide else []
        return scene(k * DT, [lead, *cross], ego_s=EGO_S + 10.0 * k * DT)

    truth = [at(k) for k in range(steps)]
    outs = run(params(camera=SensorParams(occlusion=True, p_detect_occluded=0.0),
                      confirm=confirm, coast=coast), truth)
    reported = seen(outs, "lead")
    expect = np.ones(steps, dtype=bool)
    expect[:confirm - 1] = False  # confirmation
    expect[hide.start + coast:hide.stop] = False  # dropped after coasting
    expect[hide.stop:hide.stop + confirm - 1] = False  # re-confirmation
    np.testing.assert_array_equal(reported, expect)
    for k in range(hide.start, hide.start + coast):  # constant velocity: the truth here
        i = outs[k].ids.index("lead")
        assert outs[k].s[i] == pytest.approx(truth[k].s[0], abs=1e-9)
        assert outs[k].v[i] == pytest.approx(12.0, abs=1e-9)


# ---------------------------------------------------------------- false targets
def test_false_targets_rate_stationary_in_the_ego_lane_for_their_duration() -> None:
    rate, duration, n = 2.0, 0.5, 5000
    sp = SensorParams(false_rate=rate, false_duration=duration, range_max=90.0)
    scenes = static([], n, ego_v=0.0)
    outs = run(params(sp), scenes, seed=11)
    life: dict[str, list[int]] = {}
    where: dict[str, set[tuple[float, float, float]]] = {}
    for k, o in enumerate(outs):
        assert all(v.startswith("clutter.") for v in o.ids)
        for i, vid in enumerate(o.ids):
            life.setdefault(vid, []).append(k)
            where.setdefault(vid, set()).add((round(float(o.s[i]), 6), round(float(o.y[i]), 6),
                                              round(float(o.v[i]), 6) + 0.0))
            assert o.lane[i] == o.ego_lane and o.y[i] == o.ego_lane_y
            assert max(abs(o.v[i]), abs(o.a[i]), abs(o.vy[i])) < 1e-9
            assert 0.0 < o.s[i] - o.length[i] - o.ego_s <= 90.0
    expect = rate * n * DT
    assert abs(len(life) - expect) <= Z * math.sqrt(expect)
    steps = round(duration / DT)
    assert all(ks == list(range(ks[0], ks[0] + steps)) for ks in list(life.values())[:-3])
    assert all(len(w) == 1 for w in where.values())  # stationary: one place, speed 0
    ranges = np.array([next(iter(w))[0] - 0.5 - EGO_S for w in where.values()])
    assert abs(ranges.mean() - 45.0) <= Z * 90.0 / math.sqrt(12 * len(ranges))  # uniform


def test_false_targets_stay_put_while_the_ego_drives_and_use_the_default_range() -> None:
    sp = SensorParams(false_rate=5.0, false_duration=1.0)
    n = 400
    outs = run(params(sp), [scene(k * DT, [], ego_s=EGO_S + 10.0 * k * DT) for k in range(n)])
    first: dict[str, float] = {}
    for o in outs:
        for i, vid in enumerate(o.ids):
            assert o.s[i] == pytest.approx(first.setdefault(vid, float(o.s[i])), abs=1e-9)
            assert o.s[i] - o.length[i] - o.ego_s <= CLUTTER_RANGE
    assert len(first) > 100
    # the clutter stream does not depend on the scene: another scene, the same clutter
    other = run(params(sp), [scene(k * DT, [T("lead", 40.0)], ego_s=EGO_S + 10.0 * k * DT)
                             for k in range(n)])
    assert [tuple(v for v in o.ids if v != "lead") for o in other] == [o.ids for o in outs]


# ---------------------------------------------------------------- fusion
def test_fusion_is_inverse_variance_and_beats_either_sensor() -> None:
    n = 4000
    rad = SensorParams(sigma_range=1.0, sigma_range_rate=0.2, sigma_lateral=0.6)
    cam = SensorParams(sigma_range=2.0, sigma_range_rate=0.6, sigma_lateral=0.2)
    tgt = T("lead", 40.0, 0.2, 8.0)
    truth = np.array([40.0, -2.0, 0.2])
    scenes = static([tgt], n)

    def errors(p: PerceptionParams) -> np.ndarray:
        return np.array(measured(run_det(p, scenes, seed=9)[1], scenes, "lead")) - truth

    e_r, e_c, e_f = errors(params(rad)), errors(params(camera=cam)), errors(params(rad, cam))
    var_r, var_c = np.array([1.0, 0.04, 0.36]), np.array([4.0, 0.36, 0.04])
    # the same draws per sensor (common random numbers): the fused error is the weighted one
    np.testing.assert_allclose(e_f, (e_r * var_c + e_c * var_r) / (var_r + var_c), atol=1e-9)
    sd_f = np.sqrt(var_r * var_c / (var_r + var_c))
    for q in range(3):
        sd = e_f[:, q].std(ddof=1)
        assert abs(sd - sd_f[q]) <= Z * sd_f[q] / math.sqrt(2 * (n - 1))
        assert sd < min(e_r[:, q].std(ddof=1), e_c[:, q].std(ddof=1))


def test_fusion_takes_the_one_sensor_that_detects() -> None:
    n = 500
    rad = SensorParams(sigma_range=1.0, p_detect=0.5)
    cam = SensorParams(sigma_range=2.0, p_detect=0.5)
    scenes = static([T("lead", 40.0)], n)
    only_r, only_c, both = (measured(run_det(p, scenes, seed=4)[1], scenes, "lead") for p in
                            (params(rad), params(camera=cam), params(rad, cam)))
    r_seen = np.array([m is not None for m in only_r])
    c_seen = np.array([m is not None for m in only_c])
    np.testing.assert_array_equal([m is not None for m in both], r_seen | c_seen)
    for k in np.flatnonzero(r_seen ^ c_seen):
        assert both[k] == (only_r[k] if r_seen[k] else only_c[k])


# ---------------------------------------------------------------- estimated a and vy
def test_acceleration_and_lateral_speed_are_estimated_from_the_track() -> None:
    """Exact sensors, a lead braking at 4 m/s^2 while drifting 1 m/s sideways: the filters
    start at zero and converge on both; the true values are never copied."""
    steps = 30

    def at(k: int) -> Scene:
        t = k * DT
        return scene(t, [T("lead", 30.0 + 4.0 * t - 2.0 * t * t, 1.0 * t, 14.0 - 4.0 * t,
                           -4.0, 1.0)],
                     ego_s=EGO_S + 10.0 * t)

    outs = run(params(SensorParams(range_max=1e6)), [at(k) for k in range(steps)])
    a = np.array([o.a[0] for o in outs])
    vy = np.array([o.vy[0] for o in outs])
    assert a[0] == 0.0 and vy[0] == 0.0
    assert abs(a[-1] + 4.0) < 1e-3 and abs(vy[-1] - 1.0) < 1e-3
    assert abs(a[5] + 4.0) < 0.5  # the IMM's manoeuvre model: within half a second


# ---------------------------------------------------------------- random numbers
NOISY = SensorParams(sigma_range=0.5, sigma_range_rate=0.3, sigma_lateral=0.2, p_detect=0.8,
                     false_rate=0.0)


def _errors(p: PerceptionParams, truth: list[Scene], vid: str, seed: int
            ) -> list[tuple[float, ...] | None]:
    """``vid``'s measurement errors per step (None where it is not detected)."""
    got = measured(run_det(p, truth, seed)[1], truth, vid)
    return [None if g is None else tuple(np.subtract(g, rel(t, vid)))
            for g, t in zip(got, truth, strict=True)]


def test_common_random_numbers_per_vehicle_id() -> None:
    n = 300
    p = params(NOISY, NOISY)
    a = static([T("x", 30.0), T("other", 50.0, 3.2)], n)
    # other vehicles, other order, and x only from step 100 on
    b = [scene(k * DT, ([T("y", 20.0, 3.2), T("z", 70.0, -3.2)]
                        + ([T("x", 30.0)] if k >= 100 else []))) for k in range(n)]
    ea = _errors(p, a, "x", 21)
    eb = _errors(p, b, "x", 21)
    assert ea[100:] == eb[100:]
    assert sum(e is None for e in ea) > 10  # detections missed, identically
    ec = _errors(p, a, "x", 22)
    assert sum(x == y for x, y in zip(ea, ec, strict=True) if x is not None) < 5
    # each vehicle has its own stream: the other car's errors are not x's
    eo = _errors(p, a, "other", 21)
    pairs = [(x[0], o[0]) for x, o in zip(ea, eo, strict=True) if x and o]
    assert len(pairs) > 100
    assert abs(np.corrcoef(np.array(pairs).T)[0, 1]) <= Z / math.sqrt(len(pairs))


def test_sensor_streams_are_apart_from_the_episode_rng() -> None:
    """The range errors are uncorrelated with the normals of ``default_rng(seed)`` (and of
    its children, where the driver draws), as they would be equal if both came from it."""
    n = 2000
    sp = SensorParams(sigma_range=1.0)
    sc = static([T("lead", 30.0)], n)
    seed = 13
    e = np.array([m[0] - 30.0 for m in measured(run_det(params(sp), sc, seed)[1], sc, "lead")])
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    streams = [rng, *rng.spawn(2)]
    for g in streams:
        for draws in (g.standard_normal(n), g.random(n)):
            assert abs(np.corrcoef(e, draws)[0, 1]) <= Z / math.sqrt(n)
    # and using the sensors does not move the episode's generator
    before = np.random.default_rng(seed).random(3)
    run(params(sp), sc[:50], seed=seed)
    assert (np.random.default_rng(seed).random(3) == before).all()


def test_latency_must_be_a_whole_number_of_steps() -> None:
    with pytest.raises(ValueError, match="latency"):
        Perception(params(SensorParams(latency=0.15)), 1, DT)


# ---------------------------------------------------------------- on SUMO's ground truth
def test_on_sumo_the_cut_out_reveals_the_stopped_car_once_the_line_of_sight_clears() -> None:
    """UN R157's cut-out in SUMO (the lead leaves the lane 50 m before a stopped car), the ego
    driving on at its speed: the camera first reports the stopped car at the step SUMO's
    positions clear the line of sight, a radar limited to 90 m from the step the car comes
    within 90 m, and a late radar shows SUMO's relative state of the step before."""
    sc = load_scenario(ROOT / "sumo_scenarios" / "protocols" / "un_r157.yaml#cut_out")
    truth = []
    with SumoWorld(sc, seed=0) as world:
        s = world.reset()
        while s.t < 4.0:
            truth.append(s)
            s = world.advance(sc.ego.speed, world.scripts.step(world.t, s))

    def r(s: Scene, vid: str) -> float:
        i = s.ids.index(vid)
        return float(s.s[i] - s.length[i] - s.ego_s)

    def dy(s: Scene, vid: str) -> float:
        return float(s.y[s.ids.index(vid)] - s.ego_y)

    width = float(truth[0].width[truth[0].ids.index("dangerous")])
    clear = np.array([_clear(dy(s, "dangerous"), r(s, "dangerous"), width, dy(s, "obstacle"),
                             r(s, "obstacle")) for s in truth])
    assert not clear[0] and clear[-1]
    cam = run(params(camera=SensorParams(occlusion=True, p_detect_occluded=0.0)), truth)
    np.testing.assert_array_equal(seen(cam, "obstacle"), clear)
    radar = run(params(SensorParams(range_max=90.0)), truth)
    near = np.array([r(s, "obstacle") <= 90.0 for s in truth])
    assert not near[0] and near[-1]
    np.testing.assert_array_equal(seen(radar, "obstacle"), near)
    _, dets = run_det(params(SensorParams(latency=0.1)), truth)
    got = measured(dets, truth, "dangerous", 1)
    for k in range(1, len(truth)):
        assert got[k] == pytest.approx(rel(truth[k - 1], "dangerous"), abs=1e-9)


def test_the_ideal_preset_is_what_perception_calls_ideal() -> None:
    """The configuration's ``ideal`` preset (whose sections this module builds its own
    parameters from) is exact perception, the default (``production``) is not."""
    from warnsim.config import load_config

    ideal = load_config(None, {"sensors.preset": "ideal"}).sensors
    assert Perception(ideal, 0, DT).ideal
    assert Perception(PerceptionParams(), 0, DT).ideal
    assert not Perception(load_config().sensors, 0, DT).ideal  # the default: production
