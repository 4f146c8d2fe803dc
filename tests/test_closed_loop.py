"""Closed loop in real SUMO (libsumo): physics, collisions, reproducibility, the CLI."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from warnsim import dynamics
from warnsim.cli import main
from warnsim.config import Config, ConfigError, load_config
from warnsim.driver import DriverModel, GroundTruthDriver
from warnsim.episode import run_episode
from warnsim.methods import MethodError, make_method
from warnsim.methods.base import WarningMethod
from warnsim.scenario import Scenario, load_scenario
from warnsim.sumo.world import SumoWorld
from warnsim.warning import WarningLevel

ALONE = {"aeb.independent": False}
"""The warning system alone: no independent AEB layer (``aeb.independent``) to save the
unwarned driver."""


ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = {name: ROOT / "sumo_scenarios" / name / "scenario.yaml"
             for name in ("hard_brake", "cut_in")}
GAPS = (8.5, 13.5, 18.5)
CELLS = [(name, gap) for name in SCENARIOS for gap in GAPS]


@pytest.fixture(scope="module")
def scenarios() -> dict[str, Scenario]:
    return {name: load_scenario(p) for name, p in SCENARIOS.items()}


@pytest.mark.parametrize(("name", "gap"), CELLS)
def test_blind_unwarned_driver_collides_and_sumo_reports_it(scenarios, name, gap) -> None:
    sc = scenarios[name]
    for seed in range(3):
        r = run_episode(sc, load_config(None, ALONE), make_method("none"), seed=seed, d_gap=gap)
        assert r.summary.collided == 1, (name, gap, seed)
        assert 0.0 < r.summary.collision_time < sc.duration
        assert r.summary.min_gap < 0.0  # contact: SUMO's report, and our gap agrees


@pytest.mark.parametrize(("name", "gap"), CELLS)
def test_safe_driver_never_collides(scenarios, name, gap) -> None:
    cfg = load_config(None, {"driver.initial_mode": "safe"})
    for seed in range(5):
        r = run_episode(scenarios[name], cfg, make_method("none"), seed=seed, d_gap=gap)
        assert r.summary.collided == 0, (name, gap, seed)
        assert r.summary.min_gap > 0.0
        assert len(r.steps) == scenarios[name].n_steps


@pytest.mark.parametrize("gap", GAPS)
def test_takeover_at_t0_avoids_the_hard_brake_collision(scenarios, gap) -> None:
    for seed in range(5):
        method = make_method("schedule", schedule="0:takeover")
        r = run_episode(scenarios["hard_brake"], load_config(), method, seed=seed, d_gap=gap)
        assert r.summary.collided == 0, (gap, seed)
        assert r.summary.n_takeover == 1 and r.summary.first_warning_time == 0.0
        assert r.summary.warning_cost == -1e8


@pytest.mark.parametrize(("name", "gap"), CELLS)
def test_gap_at_t0_equals_d_gap(scenarios, name, gap) -> None:
    r = run_episode(scenarios[name], load_config(None, ALONE), make_method("none"), seed=0,
                    d_gap=gap)
    first = r.steps[0]
    assert first.t == 0.0
    if name == "hard_brake":
        assert first.leader_id == "dangerous"
        assert first.gap == pytest.approx(gap, abs=0.01)
    # the cut-in vehicle is not yet in the path at t = 0; its bumper gap is d_gap all the same
    with SumoWorld(scenarios[name].with_gap(gap), seed=0) as world:
        scene = world.reset()
        i = scene.ids.index("dangerous")
        assert scene.s[i] - scene.length[i] - scene.ego_s == pytest.approx(gap, abs=0.01)
        assert scene.v[i] == scenarios[name].dangerous.speed
        assert scene.ego_v == scenarios[name].ego.speed


@pytest.mark.parametrize("name", SCENARIOS)
def test_sumo_follows_the_driver_model_integration_exactly(scenarios, name) -> None:
    """Every step: SUMO's ego speed is v + a dt floored at 0, and its position is ballistic."""
    sc = scenarios[name].with_gap(8.5)
    cfg = load_config(None, {"driver.initial_mode": "safe"})
    r = run_episode(sc, cfg, make_method("schedule", schedule="0:alarm,1:takeover"), seed=4)
    steps = pd.DataFrame(r.steps)
    v_pred = np.maximum(steps.ego_v + steps.ego_a * sc.step_length, 0.0).to_numpy()[:-1]
    np.testing.assert_allclose(steps.ego_v.to_numpy()[1:], v_pred, atol=1e-6, rtol=0)
    # and directly against SUMO, with the planner's integrator
    model = DriverModel.from_config(cfg, 11.0, sc.step_length)
    driver = GroundTruthDriver.from_config(
        dataclasses.replace(cfg), model, np.random.default_rng(9))
    with SumoWorld(sc, seed=9) as world:
        scene = world.reset()
        for k in range(sc.n_steps):
            if k == 10:
                driver.warn(WarningLevel.takeover)
            _, gap, v_lead = scene.leader()
            a = driver.act(scene.ego_v, gap, v_lead)
            x_next, v_next, _ = dynamics.step(scene.ego_s, scene.ego_v, a, sc.step_length)
            scene = world.advance(float(v_next), world.scripts.step(world.t, scene))
            driver.advance()
            assert scene.ego_v == pytest.approx(float(v_next), abs=1e-6)
            assert scene.ego_s == pytest.approx(float(x_next), abs=1e-6)
        assert not world.ego_collided


def test_cut_in_vehicle_leads_from_the_moment_it_overlaps_the_lane(scenarios) -> None:
    sc = scenarios["cut_in"].with_gap(13.5)
    with SumoWorld(sc, seed=0) as world:
        scene = world.reset()
        seen = None
        for _ in range(30):
            i = scene.ids.index("dangerous")
            li, _, _ = scene.leader()
            overlaps = abs(scene.y[i] - scene.ego_lane_y) < 0.5 * (sc.lane_width + scene.width[i])
            assert (li == i) == overlaps
            if overlaps and seen is None:
                seen = scene
            scene = world.advance(11.0, world.scripts.step(world.t, scene))
        assert seen is not None
        # in the path before SUMO switches the lane index half-way through the change
        assert seen.lane[seen.ids.index("dangerous")] != sc.ego.lane


def run_cli(tmp_path: Path, name: str, *args: str) -> Path:
    out = tmp_path / name
    assert main(["run", str(SCENARIOS["hard_brake"]), "--out", str(out), *args]) == 0
    return out


def test_every_output_but_timing_is_byte_identical_for_a_seed(tmp_path: Path) -> None:
    """The README's promise, file by file, with a searcher (decisions.csv and its plan);
    the written scenario.yaml and config.yaml reload into the same episode."""
    common = ("--method", "pomdp_delay", "--gap", "8.5", "--seed", "5")
    a = run_cli(tmp_path, "a", *common)
    b = run_cli(tmp_path, "b", *common)
    files = ("steps.csv", "episodes.csv", "decisions.csv", "config.yaml", "scenario.yaml")
    for f in files:
        assert (a / f).read_bytes() == (b / f).read_bytes(), f
    timing = pd.read_csv(a / "timing.csv")
    dec = pd.read_csv(a / "decisions.csv", keep_default_na=False)
    assert list(timing.t) == list(dec.t) and (timing.wall_ms > 0).all()
    assert (dec.plan != "").all()  # pomdp_delay's plan: the spine's optimal sequence
    assert [p.split()[0] for p in dec.plan] == list(dec.chosen)
    again = tmp_path / "again"
    assert main(["run", str(a / "scenario.yaml"), "--config", str(a / "config.yaml"),
                 "--out", str(again), *common]) == 0
    for f in files:
        assert (again / f).read_bytes() == (a / f).read_bytes(), f


def test_same_seed_gives_byte_identical_csvs(tmp_path: Path) -> None:
    common = ("--method", "schedule", "--schedule", "0.5:voice,1.0:alarm", "--gap", "13.5")
    a = run_cli(tmp_path, "a", *common, "--seed", "11")
    b = run_cli(tmp_path, "b", *common, "--seed", "11")
    c = run_cli(tmp_path, "c", *common, "--seed", "12")
    for f in ("steps.csv", "episodes.csv", "config.yaml"):
        assert (a / f).read_bytes() == (b / f).read_bytes(), f
    assert (a / "steps.csv").read_bytes() != (c / "steps.csv").read_bytes()
    steps = pd.read_csv(a / "steps.csv")
    # this driver (seed 11) brakes in time: the episode runs its whole 8 s, step by step
    assert pd.read_csv(a / "episodes.csv").collided[0] == 0
    np.testing.assert_allclose(steps.t, np.arange(80) * 0.1, atol=1e-9)
    belief = steps.filter(like="belief_")
    assert belief.shape[1] == 42
    np.testing.assert_allclose(belief.sum(axis=1), 1.0, atol=1e-9)
    assert list(steps.warning.fillna("")[:11:5]) == ["none", "voice", "alarm"]
    cfg = load_config(a / "config.yaml")
    assert cfg.reward.v_desire == 11.0 and cfg.idm.v0 == 11.0


def test_bad_scenario_fields_are_named(tmp_path: Path) -> None:
    text = SCENARIOS["hard_brake"].read_text()
    cases = {
        "ego: {speed: 11.0, lane: 0, position: 150.0, vtype: ego}": ("", "ego: required"),
        "target_speed: 8.0, ": ("", "dangerous.manoeuvre.target_speed: required"),
        "decel: 8.0}": ("decel: fast}", "dangerous.manoeuvre.decel: must be a finite number"),
        "vtype: leader\n": ("vtype: truck\n", "dangerous.vtype: unknown vehicle type 'truck'"),
        "sumocfg: hard_brake.sumocfg": ("sumocfg: missing.sumocfg", "sumocfg: SUMO configuration"),
        "duration: 8.0 ": ("duraton: 8.0 ", "duraton: unknown key"),
    }
    for old, (new, needle) in cases.items():
        assert old in text, old
        bad = tmp_path / "hard_brake" / "scenario.yaml"
        bad.parent.mkdir(exist_ok=True)
        for f in SCENARIOS["hard_brake"].parent.iterdir():
            if f.suffix != ".yaml":
                (bad.parent / f.name).write_bytes(f.read_bytes())
        bad.write_text(text.replace(old, new))
        with pytest.raises(ConfigError) as info:
            load_scenario(bad)
        msg = str(info.value).replace("required field is missing", "required")
        assert str(bad) in msg and needle in msg, (needle, msg)


class Exploding(WarningMethod):
    name = "exploding"

    def decide(self, obs, belief):  # type: ignore[no-untyped-def]
        if obs.t >= 1.0:
            raise RuntimeError("boom")
        return WarningLevel.none


def test_simulation_is_closed_on_every_path(scenarios) -> None:
    with pytest.raises(MethodError, match="decide raised RuntimeError: boom"):
        run_episode(scenarios["hard_brake"], Config(), Exploding(), seed=0)
    # a fresh simulation starts at once: the failed one was closed
    r = run_episode(scenarios["hard_brake"], load_config(None, ALONE), make_method("none"),
                    seed=0)
    assert r.summary.collided == 1


def test_belief_fallbacks_are_counted_in_episodes_csv(scenarios) -> None:
    """A likelihood so sharp that every mode's underflows, with no outlier density: every
    correction falls back to the initial belief, and episodes.csv says how often (the
    cost-only rule: with the risk bound the blind-looking belief takes over, and while the AEB
    brakes there is no correction to count)."""
    cfg = load_config(overrides={"driver.likelihood_sigma": 1e-200,
                                 "estimator.outlier_weight": 0.0,
                                 "planner.max_collision_risk": None})
    r = run_episode(scenarios["hard_brake"], cfg, make_method("pomdp"), seed=0, d_gap=13.5)
    steps = len(r.steps)
    assert r.summary.belief_fallbacks == steps > 0
    ok = run_episode(scenarios["hard_brake"], load_config(), make_method("pomdp"), seed=0,
                     d_gap=13.5)
    assert ok.summary.belief_fallbacks == 0



def test_the_compiled_leader_search_is_the_in_path_masks() -> None:
    """``Scene.leader`` (one compiled loop) names the vehicle ``Scene.in_path`` and the
    gaps give: the nearest in the path, the first of equal gaps, none when it is free."""
    from scenes import random_scene

    rng = np.random.default_rng(8)
    for _ in range(300):
        scene, _, _ = random_scene(rng)
        if rng.random() < 0.3:  # ties and a free path
            scene = dataclasses.replace(scene, s=np.full(3, scene.s[0]))
        if rng.random() < 0.1:
            scene = dataclasses.replace(scene, y=scene.y + 10.0)
        mask = scene.in_path()
        i, gap, v_lead = scene.leader()
        if not mask.any():
            assert (i, gap) == (-1, math.inf) and math.isnan(v_lead)
            continue
        gaps = np.where(mask, scene.s - scene.length - scene.ego_s, np.inf)
        assert i == int(np.argmin(gaps)) and gap == gaps[i] and v_lead == scene.v[i]
