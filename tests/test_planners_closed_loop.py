"""The searchers in closed loop with real SUMO."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from warnsim.cli import main
from warnsim.config import load_config
from warnsim.episode import run_episode
from warnsim.methods import WarningMethod, make_method
from warnsim.modes import BLIND, Mode
from warnsim.scenario import load_scenario
from warnsim.warning import WarningLevel

pytestmark = pytest.mark.slow  # left out of `make test-fast`

ROOT = Path(__file__).resolve().parents[1]
SCEN = {n: load_scenario(ROOT / "sumo_scenarios" / n / "scenario.yaml")
        for n in ("hard_brake", "cut_in")}
CELLS = [(n, g) for n in SCEN for g in (8.5, 13.5, 18.5)]
PAPER = {"planner.predictor": "oracle", "sensors.preset": "ideal"}
"""The paper's assumptions (the script-reading oracle, exact perception), pinned where a test
holds a property of them that warnsim's defaults (causal, production) do not have."""


@pytest.mark.parametrize("method", ["pomdp", "pomdp_delay"])
@pytest.mark.parametrize(("name", "gap"), CELLS)
def test_pomdp_variants_never_collide_over_50_seeds(method, name, gap) -> None:
    # with the paper's assumptions: with the production sensors (the default) pomdp collides
    # in 2-3 and pomdp_delay in 5-10 of these 50 cut_in 8.5 m drivers (the 0.5/0.5 prior)
    cfg = load_config(None, PAPER)
    collided = [run_episode(SCEN[name], cfg, make_method(method), seed=s, d_gap=gap,
                            record_steps=False).summary.collided for s in range(50)]
    assert sum(collided) == 0


def test_decisions_are_logged_and_consistent(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert main(["run", str(ROOT / "sumo_scenarios/hard_brake/scenario.yaml"), "--method",
                 "pomdp", "--gap", "8.5", "--seed", "2", "--out", str(out)]) == 0
    dec = pd.read_csv(out / "decisions.csv")
    steps = pd.read_csv(out / "steps.csv", keep_default_na=False)
    assert list(dec.columns[:2]) == ["t", "roots"]
    q = dec[[f"q_{w}" for w in ("none", "text", "voice", "alarm", "takeover")]].to_numpy()
    assert np.all(np.isfinite(q))
    names = np.array(["none", "text", "voice", "alarm", "takeover"])
    assert list(names[q.argmax(axis=1)]) == list(dec.chosen)
    issued = steps[steps.warning != ""].warning.tolist()
    assert issued == list(dec.chosen)
    assert len(dec) == len(issued) and "wall_ms" not in dec.columns
    timing = pd.read_csv(out / "timing.csv")  # wall times apart: decisions.csv is reproducible
    assert list(timing.t) == list(dec.t) and (timing.wall_ms > 0).all()
    first = dec.roots[0]
    assert "BLIND:0.5" in first and "SAFE:0.5" in first


class Spy(WarningMethod):
    """Records what the episode loop hands it."""

    name = "spy"

    def __init__(self, oracle: bool) -> None:
        self.oracle = oracle  # type: ignore[misc]
        self.seen: list = []

    def decide(self, obs, belief):  # type: ignore[no-untyped-def]
        self.seen.append(obs.true_mode)
        return WarningLevel.alarm if obs.t == 0.0 else WarningLevel.none


def test_only_an_oracle_method_is_handed_the_true_mode() -> None:
    for oracle in (False, True):
        spy = Spy(oracle)
        run_episode(SCEN["hard_brake"], load_config(), spy, seed=3, d_gap=13.5)
        assert len(spy.seen) > 3
        if oracle:
            assert all(isinstance(m, Mode) for m in spy.seen) and spy.seen[0] == BLIND
        else:
            assert spy.seen == [None] * len(spy.seen)


def test_mdp_true_is_an_oracle_and_mdp_is_not() -> None:
    assert make_method("mdp_true").oracle and not make_method("mdp").oracle
    r = run_episode(SCEN["hard_brake"], load_config(None, PAPER), make_method("mdp_true"),
                    seed=0, d_gap=8.5)
    assert r.summary.collided == 0 and r.summary.n_alarm >= 1
    roots = [d["roots"] for d in r.decisions]
    assert roots[0] == "BLIND:1"  # the truth, not the 0.5/0.5 prior


def test_pomdp_does_not_alarm_drivers_whose_reaction_is_just_beginning() -> None:
    """The belief-floor finding (README, "What was wrong with pomdp"): at cut_in 8.5 m with
    the paper experiment's prior, pomdp alarms at t = 0 and may re-alarm at 0.5 s (the drivers
    who noticed are still in their 1 s delay), but not at 1.0 s, when the drivers who noticed
    the first alarm have just become attentive and an alarm would startle 40 % of them into a
    reflex brake. With the design's floor of 1e-3 it did, in every episode."""
    prior = {"estimator.initial_belief": {"blind": 0.99, "safe": 0.01}, **PAPER}
    cfg = load_config(overrides=prior)
    at_1s = []
    for s in range(10):
        r = run_episode(SCEN["cut_in"], cfg, make_method("pomdp"), seed=s, d_gap=8.5)
        assert r.summary.collided == 0
        at_1s += [st.warning for st in r.steps if abs(st.t - 1.0) < 1e-9]
    assert len(at_1s) == 10 and "alarm" not in at_1s
    old = load_config(overrides={**prior, "planner.belief_floor": 1e-3})
    r = run_episode(SCEN["cut_in"], old, make_method("pomdp"), seed=0, d_gap=8.5)
    assert [st.warning for st in r.steps if abs(st.t - 1.0) < 1e-9] == ["alarm"]
