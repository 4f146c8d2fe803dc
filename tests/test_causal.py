"""The causal predictor: its filter, its hypotheses and their weights against real SUMO
tracks, and that it cannot read the script."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from scenes import scenario_copy

from warnsim.config import load_config
from warnsim.episode import run_episode
from warnsim.methods import make_method
from warnsim.planner.causal import HYPOTHESES, CausalPredictor, kf_step
from warnsim.scenario import Scenario, load_scenario
from warnsim.scene import Scene
from warnsim.sumo.world import SumoWorld

ROOT = Path(__file__).resolve().parents[1]
HARD_BRAKE = ROOT / "sumo_scenarios" / "hard_brake" / "scenario.yaml"
WORK = scenario_copy(HARD_BRAKE.parent, "warnsim-causal-")
DT = 0.1
CFG = load_config(overrides={"planner.predictor": "causal"})


def lead(manoeuvres: list[dict[str, Any]], speed: float = 12.0, gap: float = 40.0
         ) -> Scenario:
    data = yaml.safe_load(HARD_BRAKE.read_text())
    del data["dangerous"]["manoeuvre"]
    data["dangerous"].update(manoeuvres=manoeuvres, speed=speed, d_gap=gap)
    data["background"] = []
    path = WORK / "s.yaml"
    path.write_text(yaml.safe_dump(data))
    return load_scenario(path)


def scenes(sc: Scenario, seconds: float = 6.0) -> list[Scene]:
    out = []
    with SumoWorld(sc, seed=0) as world:
        scene = world.reset()
        for _ in range(round(seconds / DT)):
            out.append(scene)
            scene = world.advance(sc.ego.speed, world.scripts.step(world.t, scene))
    return out


def test_the_filter_recovers_a_known_acceleration_from_noisy_speeds() -> None:
    """The lead brakes at 3 m/s^2 from t = 1 s; its SUMO speeds with 0.1 m/s noise."""
    sc = lead([{"type": "brake", "start": 1.0, "target_speed": 0.0, "decel": 3.0}])
    rng = np.random.default_rng(0)
    d = scenes(sc)[0].ids.index("dangerous")
    x, P = np.array([12.0, 0.0]), np.diag([0.01, 4.0])
    est = []
    for s in scenes(sc):
        x, P = kf_step(x, P, float(s.v[d]) + rng.normal(0, 0.1), DT, 10.0, 0.1)
        est.append(x[1])
    est = np.array(est)
    assert abs(est[5:10].mean()) < 0.5  # cruising: about 0
    assert est[25:38].mean() == pytest.approx(-3.0, abs=0.3)  # braking, after 1 s to settle


@pytest.mark.parametrize(("manoeuvres", "truth"), [
    ([], "constant_speed"),
    ([{"type": "stop", "start": 1.0, "decel": 6.0}], "emergency_brake"),
])
def test_the_weights_move_to_the_true_hypothesis(manoeuvres, truth) -> None:
    sc = lead(manoeuvres)
    pred = CausalPredictor(CFG.causal, DT, CFG.planner.belief_floor)
    for s in scenes(sc, seconds=2.0):
        pred.update(s)
    w = dict(zip(HYPOTHESES, pred.weights("dangerous"), strict=True))
    if truth == "emergency_brake":
        assert w["emergency_brake"] > 0.8, w
    else:  # cruising: decay, constant speed and constant acceleration all predict it
        assert w["emergency_brake"] < CFG.planner.belief_floor, w
        assert w["decay"] + w["constant_speed"] + w["constant_accel"] > 0.99


@pytest.mark.parametrize(("manoeuvres", "hypothesis", "tol"), [
    ([], "constant_speed", 1e-6),
    ([{"type": "stop", "start": 0.0, "decel": 3.0}], "constant_accel", 0.2),
    ([{"type": "stop", "start": 0.0, "decel": 6.0}], "emergency_brake", 0.4),
    ([{"type": "brake", "start": 0.0, "target_speed": 9.0, "decel": 1.0}], "decay", 1.5),
])
def test_each_hypothesis_predicts_the_sumo_trajectory_it_describes(manoeuvres, hypothesis,
                                                                   tol) -> None:
    """From t = 1 s, 3 s ahead: constant speed exactly; a steady 3 m/s^2 brake as constant
    acceleration within 0.2 m; the emergency brake (6 m/s^2, the
    default) within 0.4 m once the filter has seen 1 s of it; a gentle 1 m/s^2 brake that ends
    at 9 m/s is a decaying deceleration only roughly (within 1.5 m over 3 s)."""
    sc = lead(manoeuvres)
    seen = scenes(sc, seconds=4.5)
    pred = CausalPredictor(CFG.causal, DT, CFG.planner.belief_floor)
    for s in seen[:11]:
        pred.update(s)
    h = HYPOTHESES.index(hypothesis)
    p = pred._predict(seen[10], 30, DT, "dangerous", h)
    j = p.ids.index("dangerous")
    d = seen[0].ids.index("dangerous")
    actual = np.array([s.s[d] for s in seen[10:41]])
    assert np.max(np.abs(p.front[:, j] - actual)) < tol


def test_it_cannot_read_the_script() -> None:
    """Two scenarios that differ only after t give the same prediction at t (here the lead
    brakes at 3 s in one and holds its speed in the other): the causal predictor is built
    from the scene stream alone and is never handed the scenario."""
    a = lead([{"type": "stop", "start": 3.0, "decel": 6.0}])
    b = lead([{"type": "hold", "start": 3.0, "duration": 1.0}])
    preds = []
    for sc in (a, b):
        method = make_method("pomdp")
        from warnsim.driver import DriverModel
        from warnsim.methods import EpisodeContext

        ctx = EpisodeContext(CFG, dataclasses.replace(sc), DriverModel.from_config(
            CFG, 11.0, DT), DT, 5)
        method.reset(ctx)
        for s in scenes(sc, seconds=2.0):
            method.observe(s)
        preds.append(method.predictor.worlds(s, s.t, 50, DT))
    assert len(preds[0]) == len(preds[1])
    for (wa, pa), (wb, pb) in zip(*preds, strict=True):
        assert wa == wb
        np.testing.assert_array_equal(pa.front, pb.front)
    # the oracle, which reads the script, tells them apart
    from warnsim.planner.predictors import make_predictor

    oa = make_predictor("oracle", a).predict(s, s.t, 20, DT)
    ob = make_predictor("oracle", b).predict(s, s.t, 20, DT)
    assert not np.array_equal(oa.v, ob.v)


def test_causal_searchers_log_their_hypotheses_and_avoid_a_hard_brake() -> None:
    """CCRb 6 m/s^2 from 12 m (Euro NCAP): with constant velocity every searcher collides
    (results/protocols, exact perception); the causal predictor sees the brake within 0.5 s
    and takes over, on the exact scene as with warnsim's defaults (the production sensors),
    whose tracker confirms the lead only after the first decision."""
    sc = load_scenario(ROOT / "sumo_scenarios" / "protocols" / "euro_ncap_ccr.yaml#ccrb_6_12")
    prior = {"estimator.initial_belief": {"blind": 0.99, "safe": 0.01},
             "aeb.independent": False}  # the searcher alone
    ideal = {**prior, "sensors.preset": "ideal"}
    cv = load_config(overrides={**ideal, "planner.predictor": "constant_velocity"})
    causal = load_config(overrides={**ideal, "planner.predictor": "causal"})
    assert run_episode(sc, cv, make_method("pomdp"), seed=3).summary.collided == 1
    r = run_episode(sc, causal, make_method("pomdp"), seed=3)
    assert r.summary.collided == 0
    assert all(d["hypotheses"].startswith("dangerous:decay=") for d in r.decisions)
    defaults = load_config(overrides=prior)
    assert defaults.planner.predictor.value == "causal"
    r = run_episode(sc, defaults, make_method("pomdp"), seed=3)
    assert r.summary.collided == 0
    logged = [d.get("hypotheses", "") for d in r.decisions]
    assert logged[0] == ""  # at t = 0 no track is confirmed yet (tracker.confirm: 3 cycles)
    assert len(logged) > 10 and all(h.startswith("dangerous:decay=") for h in logged[1:])


def test_the_compiled_integration_equals_the_array_loop() -> None:
    """The causal prediction's compiled integration is numpy's ``maximum`` / ``clip`` loop
    element by element: the same bytes, stops at 0 and at the lane limits included."""
    from warnsim.planner.causal import _integrate

    rng = np.random.default_rng(5)
    for _ in range(200):
        n, steps, dt = int(rng.integers(1, 5)), 50, 0.1
        front, v, y = (np.empty((steps + 1, n)) for _ in range(3))
        front[0], v[0] = rng.uniform(100, 200, n), rng.choice([0.0, 0.3, 8.0, 14.0], n)
        y[0] = rng.uniform(-6.0, 0.0, n)
        acc = rng.choice([0.0, -6.0, -0.5, 1.0], (n, steps)) * rng.uniform(0.5, 1.5, (n, 1))
        vy = rng.choice([0.0, -1.6, 1.3], n)
        lo, hi = -4.8, -1.6
        ref = [a.copy() for a in (front, v, y)]
        for k in range(steps):
            ref[1][k + 1] = np.maximum(ref[1][k] + acc[:, k] * dt, 0.0)
            ref[0][k + 1] = ref[0][k] + 0.5 * (ref[1][k] + ref[1][k + 1]) * dt
            ref[2][k + 1] = np.clip(ref[2][k] + vy * dt, lo, hi)
        _integrate(front, v, y, acc, vy, dt, lo, hi)
        for a, b in zip((front, v, y), ref, strict=True):
            assert a.tobytes() == b.tobytes()
