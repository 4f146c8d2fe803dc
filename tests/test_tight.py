"""The tight family (sumo_scenarios/protocols/tight.yaml): tight-but-avoidable hazards. Every
case collides unwarned, a take-over at its onset avoids the collision (the report's
avoidability check agrees), and one 1.5 s later does not (real SUMO, a few drivers)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from warnsim.config import load_config
from warnsim.episode import run_episode
from warnsim.experiment import load_experiment
from warnsim.methods import METHODS, make_method
from warnsim.methods.simple import Schedule
from warnsim.report.protocols import avoidable
from warnsim.scenario import family_cases, load_scenario
from warnsim.warning import WarningLevel

ROOT = Path(__file__).resolve().parents[1]
TIGHT = ROOT / "sumo_scenarios" / "protocols" / "tight.yaml"
CASES = family_cases(TIGHT)
SEEDS = (0, 1)
LATE = 1.5
"""A take-over this much after the onset collides in every case."""
ALONE = {"aeb.independent": False}
"""The warning system alone: no independent AEB layer to save the driver."""

# the onset (s) and the gap there (m) the file's comments state, for every driver
ONSETS = {"cut_in_18": (2.0, 18.0), "cut_in_22": (2.0, 22.0), "cut_in_8ms": (2.0, 17.4),
          "lead_accelerates_then_stops": (4.0, 33.4), "lead_brakes_close": (1.5, 13.0),
          "cut_out_reveal": (4.0, 65.0)}


def test_the_family_loads() -> None:
    assert list(CASES) == list(ONSETS)
    for case in CASES:
        sc = load_scenario(f"{TIGHT}#{case}")
        assert sc.name == f"tight.{case}" and sc.protocol.family == "tight"
        assert sc.protocol.kind == "hazard" and sc.protocol.criteria.no_collision
        assert sc.duration == 10.0
        assert sc.sumocfg_path.resolve() == (TIGHT.parent / "protocols.sumocfg").resolve()


def _onset(steps: list[dict]) -> dict | None:
    """The report's onset: the first decision at which the ego closes on the vehicle in its
    path (``warnsim.report.protocols.avoidable``)."""
    return next((s for s in steps if s.warning != "" and math.isfinite(s.ttc)), None)


def _takeover(sc, t: float, seed: int) -> int:
    r = run_episode(sc, load_config(None, ALONE), Schedule([(t, WarningLevel.takeover)]),
                    seed=seed,
                    record_steps=False)
    return int(r.summary.collided)


@pytest.mark.parametrize("case", CASES)
def test_collides_unwarned_avoided_at_the_onset_not_later(case: str) -> None:
    sc = load_scenario(f"{TIGHT}#{case}")
    t_on, gap_on = ONSETS[case]
    for seed in SEEDS:
        r = run_episode(sc, load_config(None, ALONE), make_method("none"), seed=seed)
        assert r.summary.collided == 1
        onset = _onset(r.steps)
        # the hazard's onset, not the ego's noise: a finite TTC of a few seconds at most
        assert onset is not None and onset.t == pytest.approx(t_on)
        assert onset.gap == pytest.approx(gap_on, abs=0.3) and onset.ttc < 20.0
        assert _takeover(sc, t_on, seed) == 0
        assert _takeover(sc, t_on + LATE, seed) == 1


def test_the_reports_avoidability_check_finds_every_case_avoidable(tmp_path: Path) -> None:
    """With the literature population the issue names (brake decelerations drawn)."""
    exp = tmp_path / "exp.yaml"
    exp.write_text(f"name: t\nseeds: 1\nscenarios: ['{TIGHT}']\nmethods: [none]\n"
                   "set: {driver.preset: literature, aeb.independent: false}\n"
                   "grid: {driver.non_responder_share: [0.0, 0.3]}\n")
    e = load_experiment(exp, known_methods=METHODS)
    cache: dict[str, bool] = {}
    for path in e.scenarios:
        for point in e.grid_points():
            assert avoidable(e, path, point, 0, cache), (path, point)
