"""Methods from outside warnsim: the example plug-in in a sweep and its report, a method found
through an installed entry point, and what a plug-in sees (never the true mode)."""

from __future__ import annotations

import io
import textwrap
from pathlib import Path

import pandas as pd
import pytest

from warnsim.cli import main
from warnsim.config import ConfigError
from warnsim.experiment import load_experiment
from warnsim.methods import (
    ENTRY_POINT_GROUP,
    METHODS,
    UnknownMethodError,
    make_method,
    method_name,
    plugin_names,
)
from warnsim.report import report
from warnsim.sweep import sweep

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "experiment.yaml"


def test_the_example_method_runs_in_a_sweep_beside_the_built_in_ones(tmp_path: Path) -> None:
    exp = load_experiment(EXAMPLE, seeds=2, known_methods=METHODS)
    out = tmp_path / "examples"
    res = sweep(exp, out, workers=2, progress=io.StringIO())
    assert res["failed"] == 0 and res["written"] == 2 * 2 * 4 * 2
    episodes = pd.read_csv(out / "episodes.csv")
    assert list(dict.fromkeys(episodes.method)) == ["none", "ttc", "pomdp", "headway"]
    hw = episodes[episodes.method == "headway"]
    assert (hw.n_text + hw.n_voice + hw.n_alarm).min() >= 1  # it warns in every episode
    assert (out / "configs" / "headway.yaml").is_file()
    report(out, with_figures=False)
    summary = pd.read_csv(out / "summary.csv")
    assert set(summary.method) == {"none", "ttc", "pomdp", "headway"}
    assert "| 13.5 | headway |" in (out / "summary.md").read_text()
    # the results directory's experiment.yaml names the file relative to itself: it reloads
    again = load_experiment(out / "experiment.yaml", known_methods=METHODS)
    assert method_name(again.methods[-1], out) == "headway"
    # and resuming the finished sweep is accepted, the same bytes
    before = (out / "episodes.csv").read_bytes()
    sweep(load_experiment(EXAMPLE, seeds=2, known_methods=METHODS), out, workers=1,
          resume=True, progress=io.StringIO())
    assert (out / "episodes.csv").read_bytes() == before


def test_the_same_plugin_by_file_and_by_module_gives_the_same_episode(tmp_path: Path,
                                                                      monkeypatch) -> None:
    monkeypatch.syspath_prepend(str(ROOT / "examples"))
    sc = str(ROOT / "sumo_scenarios" / "cut_in" / "scenario.yaml")
    outs = []
    for i, spec in enumerate(["headway:HeadwayWarning",
                              str(ROOT / "examples" / "headway.py") + ":HeadwayWarning"]):
        out = tmp_path / f"r{i}"
        assert main(["run", sc, "--method", spec, "--out", str(out)]) == 0
        outs.append((out / "steps.csv").read_bytes())
    assert outs[0] == outs[1]


def _install_entry_point(site: Path, name: str, target: str) -> None:
    """What ``pip install`` of a package declaring the entry point leaves on sys.path."""
    dist = site / "warnsim_test_plugin-0.1.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: warnsim-test-plugin\n"
                                   "Version: 0.1\n")
    (dist / "entry_points.txt").write_text(f"[{ENTRY_POINT_GROUP}]\n{name} = {target}\n")


def test_a_method_installed_through_an_entry_point_is_found_by_name(tmp_path: Path,
                                                                    monkeypatch) -> None:
    site = tmp_path / "site"
    site.mkdir()
    (site / "warnsim_test_plugin.py").write_text(textwrap.dedent('''
        from warnsim.methods import WarningMethod
        from warnsim.warning import WarningLevel


        class AlarmAtOnce(WarningMethod):
            name = "alarm_at_once"

            def decide(self, obs, belief):
                assert obs.true_mode is None  # a plug-in never sees the driver's mode
                return WarningLevel.alarm if obs.t == 0.0 else WarningLevel.none
        '''))
    _install_entry_point(site, "alarm_at_once", "warnsim_test_plugin:AlarmAtOnce")
    monkeypatch.syspath_prepend(str(site))
    assert "alarm_at_once" in plugin_names()
    method = make_method("alarm_at_once")
    assert method.name == "alarm_at_once"
    out = tmp_path / "run"
    sc = str(ROOT / "sumo_scenarios" / "hard_brake" / "scenario.yaml")
    assert main(["run", sc, "--method", "alarm_at_once", "--out", str(out)]) == 0
    ep = pd.read_csv(out / "episodes.csv")
    assert ep.method.tolist() == ["alarm_at_once"] and ep.n_alarm.tolist() == [1]
    # an experiment names it like a built-in
    exp_file = tmp_path / "exp.yaml"
    exp_file.write_text(f"name: ep\nseeds: 1\nscenarios: [{sc}]\nmethods: [none, "
                        "alarm_at_once]\n")
    exp = load_experiment(exp_file, known_methods=METHODS)
    res = sweep(exp, tmp_path / "sweep", workers=1, progress=io.StringIO())
    assert res["failed"] == 0
    assert pd.read_csv(tmp_path / "sweep" / "episodes.csv").method.tolist() == [
        "none", "alarm_at_once"]


def test_an_entry_point_that_is_not_a_method_is_refused(tmp_path: Path, monkeypatch) -> None:
    site = tmp_path / "site"
    site.mkdir()
    (site / "warnsim_bad_plugin.py").write_text("VALUE = 3\n")
    _install_entry_point(site, "bad_plugin", "warnsim_bad_plugin:VALUE")
    monkeypatch.syspath_prepend(str(site))
    with pytest.raises(UnknownMethodError, match="not a subclass"):
        make_method("bad_plugin")
    exp_file = tmp_path / "exp.yaml"
    sc = str(ROOT / "sumo_scenarios" / "hard_brake" / "scenario.yaml")
    exp_file.write_text(f"name: ep\nseeds: 1\nscenarios: [{sc}]\nmethods: [bad_plugin]\n")
    with pytest.raises(ConfigError, match=r"methods\.0.*not a subclass"):
        load_experiment(exp_file, known_methods=METHODS)
