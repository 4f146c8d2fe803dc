"""The take-over as automatic emergency braking: its law, in SUMO against the reflex brake,
and the searcher's model of it, exact against SUMO."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from warnsim.aeb import aeb_accel, aeb_released
from warnsim.config import load_config
from warnsim.episode import resolve_config, run_episode
from warnsim.methods import EpisodeContext, make_method
from warnsim.methods.simple import Schedule
from warnsim.planner.predictors import make_predictor
from warnsim.rewards import trajectory_reward
from warnsim.scenario import load_scenario
from warnsim.warning import WarningLevel

ROOT = Path(__file__).resolve().parents[1]
CCRB = ROOT / "sumo_scenarios" / "protocols" / "euro_ncap_ccr.yaml#ccrb_6_12"
P = np.array(load_config().takeover.vector(9.0, 0.1))  # 9 m/s^2, 12.65 m/s^3, 2 m, 1, 1 s


def test_the_law_brakes_as_needed_within_its_limits() -> None:
    # closing at 5 m/s with 12.5 m left (10.5 m past the margin): 25/21 + 1 m/s^2 needed
    need = -(25.0 / 21.0 + 1.0)
    a = 0.0
    for _ in range(10):
        a = aeb_accel(a, 15.0, 12.5, 10.0, 0.0, P)
    assert a == pytest.approx(need)
    assert aeb_accel(0.0, 15.0, 12.5, 10.0, 0.0, P) == pytest.approx(-1.265)  # jerk-limited
    assert aeb_accel(-9.0, 15.0, 2.5, 0.0, -9.0, P) == pytest.approx(-9.0)  # at most 9
    # a lead that brakes is braked for although not yet closing
    assert aeb_accel(-9.0, 14.0, 12.0, 14.0, -6.0, P) < -5.0
    assert aeb_accel(-4.0, 10.0, 30.0, 12.0, 0.0, P) == pytest.approx(-4.0 + 1.265)  # release
    assert aeb_released(10.0, 12.0, 11.0, 1.0) and not aeb_released(10.0, 8.0, 11.0, 1.0)
    assert not aeb_released(10.0, 20.0, 9.0, 1.0) and aeb_released(0.0, 1.0, 0.0, 1.0)


def test_the_aeb_stops_behind_a_6_mps2_brake_where_the_reflex_brake_collides() -> None:
    """CCRb-like: both at 50 km/h, 8 m apart, the lead brakes at 6 m/s^2 from 1 s; the
    take-over comes at 1.5 s, the first decision after the brake begins."""
    sc = load_scenario(CCRB, {"dangerous.d_gap": 8.0})
    schedule = [(1.5, WarningLevel.takeover)]
    alone = {"aeb.independent": False}  # the take-over alone, not the independent layer
    reflex = run_episode(sc, load_config(overrides={"takeover.model": "reflex", **alone}),
                         Schedule(schedule), seed=1)
    assert reflex.summary.collided == 1
    r = run_episode(sc, load_config(overrides=alone), Schedule(schedule), seed=1)
    assert r.summary.collided == 0 and r.summary.min_gap > 1.0
    modes = [s.true_mode for s in r.steps]
    first = modes.index("AEB")
    assert first == 15 and "AEB" not in modes[:first]
    back = next(i for i in range(first, len(modes)) if modes[i] != "AEB")
    assert modes[back] == "SAFE" and "AEB" not in modes[back:]  # handed back to the driver
    a = np.array([s.ego_a for s in r.steps[first:back]])
    assert a.min() >= -9.0 - 1e-9
    # the jerk limit, but at the stop, where the speed floor cuts the last step short
    assert np.max(np.abs(np.diff(a[:-1]))) <= 12.65 * 0.1 + 1e-9
    safe = r.belief_labels.index("SAFE")
    assert all(s.belief[safe] == 1.0 for s in r.steps[first + 1:back])


def test_the_searcher_predicts_the_aeb_exactly() -> None:
    """A noise-free driver taken over at 1.5 s: the kernel's AEB branch from that scene earns
    per planner step exactly the rewards the episode realised in SUMO."""
    sc = load_scenario(CCRB, {"dangerous.d_gap": 8.0})
    cfg = load_config(overrides={"driver.action_noise_sigma": 0.0, "sensors.preset": "ideal",
                                 "planner.predictor": "oracle"})  # the exact scene, the script
    seen = {}

    class Probe(Schedule):
        def reset(self, ctx: EpisodeContext) -> None:
            seen["ctx"] = ctx
            super().reset(ctx)

        def decide(self, obs, belief):  # type: ignore[no-untyped-def]
            if abs(obs.t - 1.5) < 1e-9:
                seen["scene"] = obs.scene
            return super().decide(obs, belief)

    r = run_episode(sc, cfg, Probe([(1.5, WarningLevel.takeover)]), seed=1)
    method = make_method("mdp")
    method.reset(seen["ctx"])
    search = method.search
    scene = seen["scene"]
    pred = make_predictor("oracle", sc).predict(scene, 1.5, search.n_steps, 0.1)
    aeb = len(search.space)  # the AEB pseudo-mode of the searcher's model
    _, (spine_rew, spine_coll, _, _), _ = search.simulate(scene.ego_s, scene.ego_v, pred,
                                                           [aeb], scene.ego_a)
    assert spine_coll[0] == -1
    steps = r.steps[15:]
    reward = resolve_config(cfg, sc).reward
    realised = [sum(float(trajectory_reward(s.ego_v, s.ego_a, reward))
                    for s in steps[5 * t:5 * t + 5]) for t in range(len(steps) // 5)]
    n = min(len(realised), search.horizon)
    np.testing.assert_allclose(spine_rew[0, :n], realised[:n], rtol=1e-9, atol=1e-9)
