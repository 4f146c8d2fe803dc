"""Issue 24's review, what the table of bad inputs cannot hold: the resume fingerprint of a
configuration's additional files, and a pool sweep interrupted twice (a real process and
two SIGINTs)."""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import psutil
import pytest

from warnsim.config import ConfigError
from warnsim.experiment import load_experiment
from warnsim.sweep import sweep

pytestmark = pytest.mark.slow  # left out of `make test-fast`

ROOT = Path(__file__).resolve().parents[1]
SCENARIO_DIR = ROOT / "sumo_scenarios" / "hard_brake"
DATA = ROOT / "tests" / "data" / "review2"
SLOW = ROOT / "tests" / "plugins" / "hang.py"


def test_resume_is_refused_when_an_additional_file_changed(tmp_path: Path) -> None:
    """The configuration's additional files are SUMO files of the episodes: editing one
    between a sweep and its --resume is a different experiment, named so."""
    sc_dir = tmp_path / "hard_brake"
    shutil.copytree(SCENARIO_DIR, sc_dir)
    add = sc_dir / "ok.add.xml"
    shutil.copy(DATA / "ok.add.xml", add)
    cfg = sc_dir / "hard_brake.sumocfg"
    cfg.write_text(cfg.read_text().replace(
        '<route-files value="road.rou.xml"/>',
        '<route-files value="road.rou.xml"/><additional-files value="ok.add.xml"/>'))
    exp = tmp_path / "e.yaml"
    exp.write_text(f"name: e\nseeds: 1\nscenarios: [{sc_dir / 'scenario.yaml'}]\n"
                   "gaps: [13.5]\nmethods: [none]\n")
    out = tmp_path / "o"
    assert sweep(load_experiment(exp), out, workers=1, progress=io.StringIO())["written"] == 1
    add.write_text(add.read_text().replace('id="zz"', 'id="zz" accel="2.0"'))
    with pytest.raises(ConfigError, match="different experiment") as info:
        sweep(load_experiment(exp), out, resume=True, progress=io.StringIO())
    assert "scenario hard_brake" in str(info.value) and "with its SUMO files" in str(info.value)
    shutil.copy(DATA / "ok.add.xml", add)  # as it was: resumed (nothing left to run)
    assert sweep(load_experiment(exp), out, resume=True, progress=io.StringIO())["written"] == 1


def _rows(path: Path) -> int:
    return len(pd.read_csv(path)) if path.is_file() and path.stat().st_size else 0


def test_two_interrupts_end_a_pool_sweep_at_once(tmp_path: Path) -> None:
    """The first SIGINT lets the chunks in flight finish, the second kills the workers: the
    sweep ends within seconds, exit 130 with its one summary line and no traceback, its
    workers gone, and every part written before it is in episodes.csv."""
    exp = tmp_path / "slow.yaml"
    exp.write_text(f"name: slow\nseed: 7\nseeds: 40\nscenarios: [{SCENARIO_DIR / 'scenario.yaml'}]"
                   f"\ngaps: [8.5, 13.5]\nmethods: ['{SLOW}:Slow']\n")
    out = tmp_path / "o"
    proc = subprocess.Popen(
        [sys.executable, "-m", "warnsim.cli", "sweep", str(exp), "--out", str(out),
         "--workers", "2"], env={**os.environ, "PYTHONPATH": str(ROOT),
                                 "WARNSIM_TEST_SLOW": "0.05"},
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        parent = psutil.Process(proc.pid)
        deadline = time.monotonic() + 120
        while not list((out / "parts").glob("*.done.csv")) if (out / "parts").is_dir() \
                else True:
            assert time.monotonic() < deadline and proc.poll() is None, "no part written"
            time.sleep(0.05)
        workers = parent.children(recursive=True)
        assert len(workers) >= 2
        before = sum(_rows(p) for p in (out / "parts").glob("*.done.csv"))
        os.killpg(proc.pid, signal.SIGINT)
        time.sleep(0.3)
        os.killpg(proc.pid, signal.SIGINT)
        t = time.monotonic()
        stdout, stderr = proc.communicate(timeout=30)
        assert time.monotonic() - t < 15
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "Error" not in stderr, stderr
    assert stdout.count("\n") == 1 and "(interrupted: run again with --resume)" in stdout
    _, alive = psutil.wait_procs(workers, timeout=5)
    assert not alive
    written = _rows(out / "episodes.csv")
    assert before <= written == sum(_rows(p) for p in (out / "parts").glob("*.done.csv"))
    assert written < 80
