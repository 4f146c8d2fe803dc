"""The protocol library: every family loads, its hazards are hazards and its nuisance cases
harmless (real SUMO); pass criteria and avoidability as the report computes them."""

from __future__ import annotations

import io
import math
from pathlib import Path

import pandas as pd
import pytest

from warnsim.cli import main
from warnsim.config import load_config
from warnsim.episode import run_episode
from warnsim.experiment import load_experiment
from warnsim.methods import METHODS, make_method
from warnsim.report.protocols import failure_reasons
from warnsim.scenario import Criteria, family_cases, load_scenario
from warnsim.sweep import sweep

ALONE = {"aeb.independent": False}
"""The warning system alone: no independent AEB layer (``aeb.independent``) to save the
unwarned driver."""


ROOT = Path(__file__).resolve().parents[1]
PROTOCOLS = ROOT / "sumo_scenarios" / "protocols"
FAMILIES = sorted(PROTOCOLS.glob("*.yaml"))
CASES = [f"{f}#{c}" for f in FAMILIES for c in family_cases(f)]


def test_the_library_has_the_families_the_issue_names() -> None:
    names = {f.stem for f in FAMILIES}
    assert names == {"euro_ncap_ccr", "nhtsa_fcw", "un_r157", "nuisance", "tight"}
    for f in FAMILIES:
        text = f.read_text()
        assert text.startswith("#") and "source:" in text  # each cites its source


@pytest.mark.parametrize("path", CASES, ids=[c.split("/")[-1] for c in CASES])
def test_hazards_collide_unwarned_and_nuisance_cases_are_harmless(path: str) -> None:
    """The paper's population: a driver who starts BLIND, never warned."""
    sc = load_scenario(path)
    assert sc.name == f"{sc.protocol.family}.{sc.protocol.case}"
    r = run_episode(sc, load_config(None, ALONE), make_method("none"), seed=0, record_steps=False)
    if sc.protocol.kind == "hazard":
        assert r.summary.collided == 1
    else:
        assert r.summary.collided == 0 and r.summary.min_ttc > 6.0


def _row(**kw: float) -> dict:
    row = {"collided": 0, "n_text": 0, "n_voice": 0, "n_alarm": 0, "n_takeover": 0,
           "first_warning_ttc": math.nan, "max_decel": 3.0}
    row.update(kw)
    return row


def test_failure_reasons_per_criterion() -> None:
    hazard = Criteria(no_collision=True, first_warning_ttc_min=2.1, max_decel=6.0)
    assert failure_reasons(_row(n_alarm=1, first_warning_ttc=2.5), hazard) == []
    assert failure_reasons(_row(), hazard) == ["no warning"]
    assert failure_reasons(_row(n_text=1, first_warning_ttc=1.9), hazard) == [
        "first warning below TTC 2.1 s"]
    assert failure_reasons(_row(collided=1, n_alarm=1, first_warning_ttc=3.0,
                                max_decel=8.0), hazard) == [
        "collision", "deceleration above 6 m/s^2"]
    nuisance = Criteria(no_warning=True)
    assert failure_reasons(_row(), nuisance) == []
    assert failure_reasons(_row(n_text=1, first_warning_ttc=math.inf), nuisance) == [
        "warned in a nuisance case"]
    # phantom braking by the independent AEB layer fails a nuisance case too
    assert failure_reasons(_row(aeb_activations=1), nuisance) == [
        "AEB layer braked in a nuisance case"]
    assert failure_reasons(_row(aeb_activations=1), hazard) == ["no warning"]


FAMILY = """\
family: test_family
source: a test
base:
  sumocfg: {cfg}
  duration: 6.0
  vehicle_types:
    ego: {{length: 5.0}}
    car: {{length: 5.0}}
  ego: {{speed: 20.0, lane: 0, position: 150.0, vtype: ego}}
  dangerous: {{speed: 0.0, lane: 0, d_gap: 60.0, vtype: car, manoeuvres: []}}
cases:
  avoidable:
    kind: hazard
    pass: {{no_collision: true, first_warning_ttc_min: 2.0}}
  unavoidable:
    kind: hazard
    set: {{dangerous.d_gap: 4.0}}
    pass: {{no_collision: true}}
  quiet:
    kind: nuisance
    set: {{dangerous.speed: 20.0, dangerous.d_gap: 40.0}}
    pass: {{no_warning: true}}
"""


def test_a_protocol_sweep_reports_pass_rates_and_excuses_the_unavoidable(
        tmp_path: Path) -> None:
    fam = tmp_path / "family.yaml"
    fam.write_text(FAMILY.format(cfg=PROTOCOLS / "protocols.sumocfg"))
    exp = tmp_path / "exp.yaml"
    exp.write_text(f"name: p\nseeds: 3\nscenarios: [{fam}]\nmethods: [none, ttc_reissue]\n"
                   "set: {aeb.independent: false}\n")  # the warning systems alone
    e = load_experiment(exp, known_methods=METHODS)
    assert [s.split("#")[1] for s in e.scenarios] == ["avoidable", "unavoidable", "quiet"]
    sweep(e, tmp_path / "o", workers=1, progress=io.StringIO())
    eps = pd.read_csv(tmp_path / "o" / "episodes.csv")
    assert sorted(set(eps.d_gap)) == [4.0, 40.0, 60.0]  # no gaps: each case at its own
    assert main(["report", str(tmp_path / "o"), "--no-figures"]) == 0
    table = pd.read_csv(tmp_path / "o" / "protocols.csv").set_index(["case", "method"])
    # the unwarned driver collides: in the avoidable case that is a failure ...
    assert table.loc[("avoidable", "none"), "pass_rate"] == 0.0
    assert "collision: 3" in table.loc[("avoidable", "none"), "failures"]
    assert "no warning: 3" in table.loc[("avoidable", "none"), "failures"]
    # ... 4 m before a stopped car at 20 m/s even a take-over at t = 0 collides: excused
    assert table.loc[("unavoidable", "none"), "excused"] == 3
    assert math.isnan(table.loc[("unavoidable", "none"), "pass_rate"])
    # TTC re-issued warns from 4 s, in time (no late-warning failure); a driver who ignores
    # every warning still collides; nobody warns when following at the same speed
    ttc = table.loc[("avoidable", "ttc_reissue")]
    assert ttc.pass_rate > 0.0 and "first warning below" not in str(ttc.failures)
    assert table.loc[("quiet", "none"), "pass_rate"] == 1.0
    assert table.loc[("quiet", "ttc_reissue"), "pass_rate"] == 1.0
    per = pd.read_csv(tmp_path / "o" / "protocol_episodes.csv", keep_default_na=False)
    assert len(per) == len(eps) == 18
    md = (tmp_path / "o" / "protocols.md").read_text()
    assert "## test_family" in md and "| avoidable | hazard | 0 % |" in md
    assert "| unavoidable | hazard | - (3 exc.) | - (3 exc.) |" in md


def test_a_boolean_grid_key_reports(tmp_path: Path) -> None:
    """A boolean grid value is written 0 / 1 in episodes.csv; the report maps it back to the
    experiment's grid point (it re-ran the avoidability check with ``=0``, refused)."""
    fam = tmp_path / "family.yaml"
    fam.write_text(FAMILY.format(cfg=PROTOCOLS / "protocols.sumocfg"))
    exp = tmp_path / "exp.yaml"
    exp.write_text(f"name: p\nseeds: 1\nscenarios: ['{fam}#avoidable']\nmethods: [none]\n"
                   "grid: {driver_monitoring.enabled: [false, true]}\n")
    sweep(load_experiment(exp, known_methods=METHODS), tmp_path / "o", workers=1,
          progress=io.StringIO())
    assert main(["report", str(tmp_path / "o"), "--no-figures"]) == 0
    per = pd.read_csv(tmp_path / "o" / "protocol_episodes.csv")
    assert sorted(per["driver_monitoring.enabled"]) == [False, True]
    assert list(per.excused) == [0, 0]  # the collision was avoidable in both grid points


def test_one_case_of_a_family_by_name(tmp_path: Path) -> None:
    exp = tmp_path / "exp.yaml"
    exp.write_text(f"name: p\nscenarios: ['{PROTOCOLS / 'nhtsa_fcw.yaml'}#lvd']\n"
                   "methods: [none]\n")
    e = load_experiment(exp)
    assert len(e.scenarios) == 1 and e.episodes()[0].scenario == "nhtsa_fcw.lvd"


@pytest.mark.parametrize("path", CASES, ids=[c.split("/")[-1] for c in CASES])
def test_every_case_dumps_to_yaml(path: str) -> None:
    """What a sweep's fingerprint and ``warnsim run``'s ``scenario.yaml`` write: every case's
    resolved scenario dumps (scripted vehicles and manoeuvres included) and names its parts."""
    from warnsim.config import dump_yaml

    sc = load_scenario(path)
    text = dump_yaml(sc)
    assert sc.name in text
    if sc.scripted.vehicles:
        assert "scripted:" in text and sc.scripted.vehicles[0].id in text
