"""Sweeps: identical results whatever the workers or executor, resumable after SIGKILL,
failures recorded without stopping the rest."""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from warnsim.cli import main
from warnsim.config import ConfigError
from warnsim.experiment import Experiment, load_experiment
from warnsim.methods import METHODS
from warnsim.sweep import sweep

ROOT = Path(__file__).resolve().parents[1]
SMOKE = ROOT / "runners" / "smoke.yaml"


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> bytes:
    out = tmp_path_factory.mktemp("sweep") / "one"
    res = sweep(load_experiment(SMOKE, known_methods=METHODS), out, workers=1,
                progress=io.StringIO())
    assert res == {"episodes": 64, "written": 64, "failed": 0, "interrupted": False}
    return (out / "episodes.csv").read_bytes()


def test_two_workers_give_the_same_bytes(tmp_path: Path, reference: bytes) -> None:
    sweep(load_experiment(SMOKE), tmp_path / "two", workers=2, progress=io.StringIO())
    assert (tmp_path / "two" / "episodes.csv").read_bytes() == reference


def test_dask_local_cluster_gives_the_same_bytes(tmp_path: Path, reference: bytes) -> None:
    sweep(load_experiment(SMOKE), tmp_path / "dask", workers=2, executor="dask",
          progress=io.StringIO())
    assert (tmp_path / "dask" / "episodes.csv").read_bytes() == reference


def test_rows_are_canonical_and_paired_by_seed(reference: bytes) -> None:
    df = pd.read_csv(io.BytesIO(reference))
    assert len(df) == 64 and list(df.columns[-2:]) == ["driver.T_D", "replicate"]
    # every method and every grid value meet the same driver (grid_drivers: same)
    seeds = df.groupby(["scenario", "d_gap", "replicate"]).seed.nunique()
    assert (seeds == 1).all()
    assert df.seed.nunique() == 16
    assert list(df.method[:8]) == ["pomdp"] * 4 + ["rule_reissue"] * 4


def test_sigkill_mid_way_then_resume_gives_the_same_file(tmp_path: Path,
                                                         reference: bytes) -> None:
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "warnsim.cli", "sweep", str(SMOKE), "--out", str(out),
           "--workers", "2"]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    parts = out / "parts"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if parts.is_dir() and len(list(parts.glob("*.done.csv"))) >= 2:
            break
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    n_parts = len(list(parts.glob("*.done.csv")))
    assert n_parts >= 2
    assert not (out / "episodes.csv").exists() or \
        (out / "episodes.csv").read_bytes() != reference
    # without --resume the directory is refused, with it only the missing episodes run
    with pytest.raises(ConfigError, match="--resume"):
        sweep(load_experiment(SMOKE), out, workers=2, progress=io.StringIO())
    res = sweep(load_experiment(SMOKE), out, workers=2, resume=True, progress=io.StringIO())
    assert res["written"] == 64
    assert (out / "episodes.csv").read_bytes() == reference
    # resuming with a changed experiment would mix results: refused
    with pytest.raises(ConfigError, match="different experiment"):
        sweep(load_experiment(SMOKE, seeds=5), out, resume=True, progress=io.StringIO())


def test_a_failing_episode_is_recorded_and_the_rest_complete(tmp_path: Path,
                                                             capsys) -> None:
    exp = tmp_path / "bad.yaml"
    exp.write_text(SMOKE.read_text().replace("driver.T_D: [0.8, 1.2]",
                                             "planner.horizon: [4, -1]").replace(
        "../sumo_scenarios", str(ROOT / "sumo_scenarios")))
    status = main(["sweep", str(exp), "--out", str(tmp_path / "o"), "--workers", "2"])
    assert status == 1
    fails = pd.read_csv(tmp_path / "o" / "failures.csv")
    done = pd.read_csv(tmp_path / "o" / "episodes.csv")
    assert len(done) == 32 and (done["planner.horizon"] == 4).all()
    assert len(fails) == 32 and (fails["planner.horizon"] == -1).all()
    assert fails.error.str.contains("planner.horizon: must be in").all()
    assert "32 failed" in capsys.readouterr().out


def test_bad_experiments_are_one_clear_error(tmp_path: Path) -> None:
    bad = tmp_path / "e.yaml"
    base = SMOKE.read_text().replace("../sumo_scenarios", str(ROOT / "sumo_scenarios"))
    cases = {
        base.replace("rule_reissue", "magic"): "methods.1: unknown method 'magic'",
        base.replace("seeds: 4", "seedz: 4"): "seedz: unknown key",
        base.replace("gaps: [8.5, 18.5]", "gaps: [8.5, -1]"): "gaps.1: must be a number >= 0",
        base.replace("hard_brake/scenario.yaml", "nowhere/scenario.yaml"): "not found",
    }
    for text, needle in cases.items():
        bad.write_text(text)
        with pytest.raises(ConfigError, match=r"e\.yaml") as info:
            load_experiment(bad, known_methods=METHODS)
        assert needle in str(info.value)


def test_paper_experiment_names_every_method() -> None:
    exp = load_experiment(ROOT / "runners" / "paper.yaml", known_methods=METHODS)
    assert exp.methods == ("mdp", "pomdp", "pomdp_delay", "mdp_true", "ttc", "rule",
                           "ttc_reissue", "rule_reissue")
    assert len(exp.episodes()) == 2 * 3 * 200 * 8


def test_grid_drivers_same_or_independent(tmp_path: Path) -> None:
    text = SMOKE.read_text().replace("../sumo_scenarios", str(ROOT / "sumo_scenarios"))
    same = load_experiment(_write(tmp_path / "same.yaml", text))
    indep = load_experiment(_write(tmp_path / "indep.yaml", text + "grid_drivers: independent\n"))
    plain = load_experiment(_write(tmp_path / "plain.yaml", text.split("grid:")[0]))

    def seeds(exp: Experiment) -> dict[tuple, int]:
        return {(e.scenario, e.d_gap, e.grid, e.replicate): e.seed for e in exp.episodes()}

    s, i, p = seeds(same), seeds(indep), seeds(plain)
    # same: every grid value gets the seed of the experiment without a grid
    assert s == {k: p[(k[0], k[1], (), k[3])] for k in s}
    by_point = {}
    for (sc, gap, _grid, rep), seed in i.items():
        by_point.setdefault((sc, gap, rep), set()).add(seed)
    assert all(len(v) == 2 for v in by_point.values())
    with pytest.raises(ConfigError, match="grid_drivers: must be one of same, independent"):
        load_experiment(_write(tmp_path / "bad.yaml", text + "grid_drivers: paired\n"))


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path
