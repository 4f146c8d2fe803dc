"""The closed loop's compiled shortcuts against their plain references, to the bit: the
driver model's means (:func:`warnsim.driver.means3`) and the ground truth's action, the
estimator's compiled step (:meth:`BeliefFilter.observe_step` against :meth:`correct` then
:meth:`advance`), numpy's pairwise sum, the noise and uniforms drawn in blocks, the
transition sampling, and the scene built without ``__init__``."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from warnsim import numpy_loops
from warnsim.config import load_config
from warnsim.driver import (
    DriverModel,
    GroundTruthDriver,
    _driver_action,
    means3,
)
from warnsim.estimator import PAIRWISE_BLOCK, BeliefFilter, _block_sum
from warnsim.modes import ModeSpace
from warnsim.scene import Scene, make_scene
from warnsim.transition import TransitionModel
from warnsim.warning import WarningLevel

SETTINGS = [{}, {"driver.car_following": "idm_cah"}, {"driver.jerk_max": 20.0},
            {"estimator.outlier_weight": 0.0}]


def _model(overrides: dict) -> tuple:
    cfg = load_config(None, {"reward.v_desire": 13.0, **overrides})
    return cfg, DriverModel.from_config(cfg, 13.0, 0.1)


def _scene(rng: np.random.Generator) -> tuple[float, float, float, float, float | None]:
    v = 0.0 if rng.random() < 0.1 else float(rng.uniform(0, 20))
    gap = math.inf if rng.random() < 0.2 else float(rng.uniform(-1, 60))
    v_lead = float(rng.uniform(0, 20)) if math.isfinite(gap) else math.nan
    a_prev = None if rng.random() < 0.3 else float(rng.normal(0, 3))
    return v, gap, v_lead, float(rng.normal(0, 2)), a_prev


@pytest.mark.parametrize("overrides", SETTINGS)
def test_compiled_means_and_action_equal_the_plain_ones(overrides: dict) -> None:
    _, model = _model(overrides)
    rng = np.random.default_rng(1)
    for _ in range(3000):
        v, gap, v_lead, a_lead, a_prev = _scene(rng)
        ref = model.behaviour_means_scalar(v, gap, v_lead, a_lead, a_prev)
        got = means3(v, gap, v_lead, a_lead, math.nan if a_prev is None else a_prev,
                     model.numbers)
        assert np.array(got).tobytes() == np.array(ref).tobytes()
        prev = 0.0 if a_prev is None else a_prev
        b, noise = int(rng.integers(3)), float(rng.normal(0, 0.5))
        m = model
        a = model.behaviour_means_scalar(v, gap, v_lead, a_lead, prev)[b] + noise
        want = min(max(a, -m.decel_max, -v / m.step_length), m.accel_max)
        assert np.float64(_driver_action(v, gap, v_lead, a_lead, prev, b, noise,
                                         model.numbers)).tobytes() == np.float64(want).tobytes()


@pytest.mark.parametrize("overrides", SETTINGS)
@pytest.mark.parametrize("steps", [(10, 10), (1, 1), (3, 7), (12, 5), (0, 4), (30, 40)])
@pytest.mark.parametrize("one_call", [True, False], ids=["one_call", "two_calls"])
def test_the_compiled_estimator_step_equals_correct_then_advance(overrides: dict,
                                                                  steps: tuple,
                                                                  one_call: bool) -> None:
    """Both compiled forms: one call that runs numpy's loops in it
    (:mod:`warnsim.numpy_loops`, where they are available) and two around numpy's calls."""
    cfg, model = _model(overrides)
    space = ModeSpace(*steps)
    fast, ref = (BeliefFilter.from_config(cfg, model, space) for _ in range(2))
    assert (fast._work is not None) == (numpy_loops.loops() is not None
                                         and len(space) <= PAIRWISE_BLOCK)
    if not one_call:
        fast._work = None
    rng = np.random.default_rng(2)
    for k in range(600):
        if k % 100 == 0:
            b = rng.random(len(space)) * (rng.random(len(space)) < 0.5)
            b[0] += 1e-3
            fast.belief, ref.belief = b / b.sum(), b / b.sum()
        if k % 7 == 0:
            w = WarningLevel(k % 5)
            fast.predict(w)
            ref.predict(w)
        v, gap, v_lead, a_lead, a_prev = _scene(rng)
        a_obs = float(rng.normal(0, 3)) if k % 50 else 40.0  # now and then none explains it
        fast.observe_step(v, gap, v_lead, a_obs, a_lead, a_prev)
        ref.correct(v, gap, v_lead, a_obs, a_lead, a_prev)
        ref.advance()
        assert fast.belief.tobytes() == ref.belief.tobytes()
        assert fast.just_expired.tobytes() == ref.just_expired.tobytes()
        assert fast.n_fallbacks == ref.n_fallbacks


def test_block_sum_is_numpys_sum() -> None:
    rng = np.random.default_rng(3)
    for _ in range(5000):
        n = int(rng.integers(0, PAIRWISE_BLOCK + 1))
        a = rng.random(n) * 10.0 ** rng.uniform(-30, 0, n)
        assert np.float64(_block_sum(a)).tobytes() == np.float64(a.sum()).tobytes()


def test_block_draws_and_bisect_sampling_give_the_single_draws() -> None:
    """The driver's noise and transition uniforms drawn in blocks are the numbers single
    draws give, in their order; the transition's bisect finds searchsorted's outcome."""
    for seed in range(20):
        a, b = (np.random.default_rng(seed).spawn(2) for _ in range(2))
        assert [float(a[0].standard_normal()) for _ in range(300)] == [
            *b[0].standard_normal(128), *b[0].standard_normal(128), *b[0].standard_normal(128)
        ][:300]
        assert [float(a[1].random()) for _ in range(70)] == [
            *b[1].random(32), *b[1].random(32), *b[1].random(32)][:70]
    cfg = load_config()
    space = ModeSpace(10, 10)
    tm = TransitionModel(cfg.transition, space)
    rng = np.random.default_rng(4)
    for _ in range(3000):
        mode = space.modes[int(rng.integers(len(space)))]
        w = WarningLevel(int(rng.integers(5)))
        u = float(rng.random())
        i = space.index[mode]
        j = int(np.searchsorted(tm._cumulative[w, i], u, side="right"))
        assert tm.sample(mode, w, u) == space.modes[min(j, int(tm._last[w, i]))]


def test_a_driver_acts_as_with_single_draws() -> None:
    """A ground-truth driver's actions and modes over an episode-long run equal the plain
    computation with a draw per step and per decision."""
    cfg, model = _model({})
    driver = GroundTruthDriver.from_config(cfg, model, np.random.default_rng(5))
    noise_rng, uniform_rng = np.random.default_rng(5).spawn(2)[1].spawn(2)
    rng = np.random.default_rng(6)
    mode = driver.mode
    a_prev = 0.0
    for k in range(300):
        if k % 5 == 0:
            w = WarningLevel(int(rng.integers(4)))
            u = float(uniform_rng.random())
            if driver.responds:
                mode = driver.transition.sample(mode, w, u)
            assert driver.warn(w) == mode
        v, gap, v_lead, a_lead, _ = _scene(rng)
        a = model.behaviour_means_scalar(v, gap, v_lead, a_lead, a_prev)[
            int(mode.behaviour)] + driver.noise_sigma * float(noise_rng.standard_normal())
        a_prev = min(max(a, -model.decel_max, -v / model.step_length), model.accel_max)
        assert driver.act(v, gap, v_lead, a_lead) == a_prev
        driver.advance()
        mode = mode.advance(driver.space.T_R_steps)
        assert driver.mode == mode


def test_make_scene_is_the_dataclass() -> None:
    a = np.arange(3.0)
    values = dict(t=0.1, ego_s=1.0, ego_v=2.0, ego_a=0.5, ego_y=1.6, ego_lane=0,
                  ego_length=5.0, ego_lane_y=1.6, lane_width=3.2, ids=("a", "b", "c"), s=a,
                  v=a + 1, a=a + 2, y=a + 3, vy=a + 4, lane=np.zeros(3, dtype=int),
                  length=a + 5, width=a + 6, lane_ys=(1.6, 4.8), scripts=())
    fast, ref = make_scene(*values.values()), Scene(**values)
    assert type(fast) is Scene
    for f in dataclasses.fields(Scene):
        x, y = getattr(fast, f.name), getattr(ref, f.name)
        assert (x is y) if isinstance(x, np.ndarray) else x == y
    assert fast.leader() == ref.leader()
    with pytest.raises(dataclasses.FrozenInstanceError):
        fast.t = 1.0  # type: ignore[misc]


def test_leader_ttc_is_leader_and_time_to_collision() -> None:
    from warnsim.scene import leader_ttc, time_to_collision

    rng = np.random.default_rng(7)
    for _ in range(3000):
        n = int(rng.integers(0, 6))
        s = rng.uniform(-20, 60, n)
        if n and rng.random() < 0.2:
            s[0] = 10.0 + 5.0  # a front at the ego's, a rear exactly on it: a -0.0 gap
        y = rng.choice([1.6, 4.8, 3.2], n) + rng.normal(0, 0.3, n)
        length, width = np.full(n, 5.0), np.full(n, 1.8)
        v, a = rng.uniform(0, 20, n), rng.normal(0, 2, n)
        ego_v = float(rng.choice([0.0, rng.uniform(0, 20)]))
        scene = Scene(t=0.0, ego_s=10.0, ego_v=ego_v, ego_a=0.0, ego_y=1.6, ego_lane=0,
                      ego_length=5.0, ego_lane_y=1.6, lane_width=3.2, ids=tuple("abcdef"[:n]),
                      s=s, v=v, a=a, y=y, vy=np.zeros(n), lane=np.zeros(n, dtype=int),
                      length=length, width=width)
        li, gap, v_lead = scene.leader()
        ttc = time_to_collision(gap, ego_v, v_lead)
        a_lead = float(scene.a[li]) if li >= 0 else 0.0
        got = leader_ttc(s, y, length, width, v, a, (10.0, 1.6, 3.2, ego_v))
        assert got[0] == li
        assert np.array(got[1:]).tobytes() == np.array([gap, v_lead, ttc, a_lead]).tobytes()


def test_pack_is_its_numpy_reference() -> None:
    from warnsim.planner.prediction import pack, pack_reference

    rng = np.random.default_rng(8)
    for _ in range(500):
        n, steps = int(rng.integers(0, 6)), int(rng.integers(1, 40))
        scene = Scene(t=0.0, ego_s=10.0, ego_v=10.0, ego_a=0.0, ego_y=1.6, ego_lane=0,
                      ego_length=5.0, ego_lane_y=1.6, lane_width=3.2,
                      ids=tuple("abcdef"[:n]), s=rng.uniform(0, 60, n), v=rng.uniform(0, 20, n),
                      a=rng.normal(0, 2, n), y=rng.choice([1.6, 4.8], n), vy=np.zeros(n),
                      lane=np.zeros(n, dtype=int), length=rng.uniform(4, 6, n),
                      width=rng.uniform(1.6, 2.2, n))
        ahead = np.flatnonzero(scene.s > scene.ego_s)
        shape = (steps + 1, len(ahead))
        front = rng.uniform(0, 100, shape)
        v = rng.uniform(0, 20, shape)
        y = rng.choice([1.6, 4.8], shape) + rng.normal(0, 1.0, shape)
        got, ref = (f(scene, ahead, front, v, y, 0.1) for f in (pack, pack_reference))
        assert got.ids == ref.ids and got.dt == ref.dt
        for name in ("front", "rear", "v", "in_path", "a_now"):
            x, r = getattr(got, name), getattr(ref, name)
            assert x.dtype == r.dtype and x.shape == r.shape and x.tobytes() == r.tobytes()
