"""SUMO's own outputs of an episode, and the TraCI backend (the sumo binary of the
eclipse-sumo package, headless) against libsumo: the same bytes for every method."""

from __future__ import annotations

import io
from pathlib import Path

import pandas as pd
import pytest
import sumolib

from warnsim.cli import main
from warnsim.experiment import load_experiment
from warnsim.methods import METHODS
from warnsim.sweep import sweep

pytestmark = pytest.mark.slow  # left out of `make test-fast`

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = {n: str(ROOT / "sumo_scenarios" / n / "scenario.yaml")
             for n in ("hard_brake", "cut_in")}
SMOKE = ROOT / "runners" / "smoke.yaml"


def _fcd(path: Path) -> pd.DataFrame:
    """The ego's FCD rows, read with SUMO's own sumolib (attributes in the file's order)."""
    rows = [(float(ts.time), float(v.x), float(v.pos), float(v.speed))
            for ts, v in sumolib.xml.parse_fast_nested(str(path), "timestep", ["time"],
                                                       "vehicle", ["id", "x", "speed", "pos"])
            if v.id == "ego"]
    return pd.DataFrame(rows, columns=["t", "x", "pos", "speed"])


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_the_fcd_output_matches_steps_csv(tmp_path: Path, name: str) -> None:
    out = tmp_path / "run"
    assert main(["run", SCENARIOS[name], "--method", "pomdp", "--out", str(out),
                 "--sumo-output", "fcd,ssm,collision"]) == 0
    steps = pd.read_csv(out / "steps.csv")
    fcd = _fcd(out / "fcd.xml")
    # steps.csv holds the state at each step's start; FCD the state at each instant
    merged = steps.merge(fcd, on="t", how="inner")
    assert len(merged) == len(steps)
    assert (merged.ego_s - merged.x).abs().max() < 2e-6  # FCD written to the micrometre
    assert (merged.ego_s - merged.pos).abs().max() < 2e-6  # the straight road starts at x 0
    assert (merged.ego_v - merged.speed).abs().max() < 2e-6
    assert (out / "ssm.xml").is_file() and (out / "collision.xml").is_file()


def test_the_collision_and_ssm_outputs_record_the_crash(tmp_path: Path) -> None:
    out = tmp_path / "crash"
    assert main(["run", SCENARIOS["hard_brake"], "--method", "none", "--gap", "8.5",
                 "--out", str(out), "--sumo-output", "ssm,collision",
                 "--set", "aeb.independent=false"]) == 0  # nothing brakes for the driver
    ep = pd.read_csv(out / "episodes.csv")
    assert ep.collided.tolist() == [1]
    collisions = list(sumolib.xml.parse(str(out / "collision.xml"), "collision"))
    assert [(c.collider, c.victim) for c in collisions][:1] == [("ego", "dangerous")]
    assert float(collisions[0].time) == pytest.approx(ep.collision_time[0], abs=1e-6)
    conflicts = list(sumolib.xml.parse(str(out / "ssm.xml"), "conflict"))
    assert conflicts and conflicts[0].foe == "dangerous"
    min_ttc = [float(c.minTTC[0].value) for c in conflicts if c.minTTC]
    assert min_ttc and min(min_ttc) < 3.0


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_traci_and_libsumo_give_the_same_bytes_for_every_method(tmp_path: Path,
                                                                name: str) -> None:
    for method in METHODS:
        extra = ["--schedule", "0.5:voice,1.5:alarm"] if method == "schedule" else []
        files = []
        for backend in ("libsumo", "traci"):
            out = tmp_path / f"{method}_{backend}"
            assert main(["run", SCENARIOS[name], "--method", method, "--gap", "13.5",
                         "--seed", "4", "--out", str(out), "--backend", backend,
                         *extra]) == 0
            files.append({f: (out / f).read_bytes()
                          for f in ("steps.csv", "episodes.csv", "decisions.csv")
                          if (out / f).exists()})
        assert files[0] == files[1], (name, method)
        assert "steps.csv" in files[0] and "episodes.csv" in files[0]


def test_a_sweep_keeps_sumo_outputs_for_chosen_replicates_and_traci_matches(
        tmp_path: Path) -> None:
    exp = load_experiment(SMOKE, seeds=2, known_methods=METHODS)
    lib, tra = tmp_path / "lib", tmp_path / "traci"
    sweep(exp, lib, workers=2, progress=io.StringIO(), sumo_output=("fcd", "collision"),
          sumo_output_replicates=1)
    sweep(exp, tra, workers=2, progress=io.StringIO(), backend="traci")
    assert (lib / "episodes.csv").read_bytes() == (tra / "episodes.csv").read_bytes()
    kept = sorted(p.name for p in (lib / "sumo").iterdir())
    # replicate 0 of every cell: 2 scenarios x 2 gaps x 2 grid values x 2 methods, 2 files
    assert len(kept) == 2 * 2 * 2 * 2 * 2
    assert all("_0000_" in k for k in kept)
    assert not (tra / "sumo").exists()


def test_the_gui_runs_sumo_gui_over_traci(tmp_path: Path, monkeypatch) -> None:
    """``--gui``: sumo-gui of the eclipse-sumo package, started running and closed at the
    end, with the step delay; a unit test of the command (CI has no display), the binary
    itself is checked to exist."""
    import subprocess

    from warnsim.scenario import load_scenario
    from warnsim.sumo.launch import SumoError, sumo_binary
    from warnsim.sumo.world import SumoWorld

    assert Path(sumo_binary(gui=True)).name == "sumo-gui"
    assert Path(sumo_binary(gui=True)).is_file()
    seen: list[list[str]] = []

    def fake_popen(cmd, **kwargs):
        seen.append(cmd)
        raise OSError(8, "Exec format error")

    monkeypatch.setattr(subprocess, "Popen", fake_popen)
    world = SumoWorld(load_scenario(SCENARIOS["cut_in"]), 0, backend="traci", gui=True,
                      gui_delay_ms=150)
    with pytest.raises(SumoError, match=r"cannot start .*sumo-gui: Exec format error"):
        world.reset()
    world.close()
    cmd = seen[0]
    assert Path(cmd[0]).name == "sumo-gui"
    assert cmd[cmd.index("--delay") + 1] == "150.0"
    assert "--start" in cmd and "--quit-on-end" in cmd and "--remote-port" in cmd
    with pytest.raises(ValueError, match="backend traci"):
        SumoWorld(load_scenario(SCENARIOS["cut_in"]), 0, gui=True)


def test_a_relative_out_keeps_every_sumo_output_of_a_sweep(tmp_path: Path, monkeypatch,
                                                           capsys) -> None:
    """``--out out/x`` from the working directory: SUMO would read the SSM device's relative
    file from the scenario's folder; every kind is written under ``out/x/sumo``, both
    backends."""
    monkeypatch.chdir(tmp_path)
    exp = tmp_path / "exp.yaml"
    exp.write_text(f"name: rel\nseed: 7\nseeds: 1\nscenarios: [{SCENARIOS['hard_brake']}]\n"
                   "gaps: [8.5]\nmethods: [none]\nset: {aeb.independent: false}\n")
    for backend in ("libsumo", "traci"):
        out = f"out/{backend}"
        assert main(["sweep", "exp.yaml", "--out", out, "--workers", "1", "--backend", backend,
                     "--sumo-output", "fcd,ssm,collision"]) == 0, capsys.readouterr().err
        assert pd.read_csv(tmp_path / out / "failures.csv").empty
        kept = sorted(".".join(p.name.split(".")[-2:]) for p in (tmp_path / out / "sumo").iterdir())
        assert kept == ["collision.xml", "fcd.xml", "ssm.xml"]
        ssm = next((tmp_path / out / "sumo").glob("*.ssm.xml"))
        assert list(sumolib.xml.parse(str(ssm), "conflict"))  # the crash at 8.5 m
    assert not (ROOT / "sumo_scenarios" / "hard_brake" / "out").exists()


def test_sumo_refusing_its_start_over_traci_is_a_sumo_error(tmp_path: Path) -> None:
    """SUMO's own error (an output file it cannot open) over TraCI as over libsumo: a
    :class:`SumoError` with SUMO's words, not TraCI's traceback."""
    from warnsim.config import load_config
    from warnsim.episode import run_episode
    from warnsim.methods import make_method
    from warnsim.scenario import load_scenario
    from warnsim.sumo.launch import SumoError

    missing = tmp_path / "no" / "fcd.xml"
    for backend in ("libsumo", "traci"):
        with pytest.raises(SumoError, match=r"SUMO refused .*hard_brake.sumocfg: .*Could not "
                                            r"build output file '.*no/fcd.xml'"):
            run_episode(load_scenario(SCENARIOS["hard_brake"]), load_config(),
                        make_method("none"), seed=0, sumo_outputs={"fcd": str(missing)},
                        backend=backend)
