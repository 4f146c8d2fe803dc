"""Output directories that cannot be written, the GUI without a display, and a SUMO process
that dies in the middle of an episode: each is one line and an exit status, checked before
any work where it is bad input.

A read-only directory is made read-only for real: with ``chattr +i`` (immutable: root
cannot write into it either; the tests run as root), else by its permission bits (enough
for anyone else); where neither stops a write the test is skipped, never passed.
"""

from __future__ import annotations

import importlib.util
import shutil
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pandas as pd
import pytest

from warnsim.cli import main

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = str(ROOT / "sumo_scenarios" / "hard_brake" / "scenario.yaml")
KILL = f"{ROOT / 'tests' / 'plugins' / 'kill_sumo.py'}:KillSumo"


def _writable(d: Path) -> bool:
    try:
        (d / "probe").write_text("x")
    except OSError:
        return False
    (d / "probe").unlink()
    return True


@pytest.fixture
def make_read_only() -> Iterator:
    """``make_read_only(path)``: the directory cannot be written until the test ends."""
    done: list[tuple[Path, str]] = []

    def make(d: Path) -> Path:
        chattr = shutil.which("chattr")
        if chattr and subprocess.run([chattr, "+i", str(d)], capture_output=True).returncode == 0:
            done.append((d, "chattr"))
        else:
            d.chmod(0o555)
            done.append((d, "chmod"))
        if _writable(d):
            pytest.skip("no way to make a directory read-only here")
        return d

    yield make
    for d, how in reversed(done):
        if how == "chattr":
            subprocess.run([shutil.which("chattr") or "chattr", "-i", str(d)], check=True)
        else:
            d.chmod(0o755)


def _one_line(capsys: pytest.CaptureFixture[str], prefix: str = "warnsim: error: ") -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(prefix) and "Traceback" not in err, err
    return err


def _experiment(tmp_path: Path, methods: str = "[none]", seeds: int = 1) -> Path:
    path = tmp_path / "exp.yaml"
    path.write_text(f"name: tiny\nseed: 7\nseeds: {seeds}\nscenarios: [{SCENARIO}]\n"
                    f"gaps: [13.5]\nmethods: {methods}\n")
    return path


def test_run_into_a_read_only_directory_is_refused_before_anything_loads(
        tmp_path: Path, make_read_only, capsys) -> None:
    (tmp_path / "ro").mkdir()
    ro = make_read_only(tmp_path / "ro")
    # the scenario does not even exist: the output directory is checked first
    for out in (ro, ro / "new" / "deeper"):
        assert main(["run", str(tmp_path / "missing.yaml"), "--method", "none",
                     "--out", str(out)]) == 2
        err = _one_line(capsys)
        assert f"--out {out}: not writable" in err
        assert "missing.yaml" not in err
    assert not (ro / "new").exists()


def test_sweep_and_resume_into_read_only_directories_are_refused(
        tmp_path: Path, make_read_only, capsys) -> None:
    exp = _experiment(tmp_path)
    done = tmp_path / "done"
    assert main(["sweep", str(exp), "--out", str(done), "--workers", "1"]) == 0
    before = {p: p.read_bytes() for p in done.rglob("*") if p.is_file()}
    capsys.readouterr()
    make_read_only(done / "parts")  # the directory itself is writable, its parts are not
    assert main(["sweep", str(exp), "--out", str(done), "--workers", "1", "--resume"]) == 2
    assert f"not writable: cannot create a file in {done / 'parts'}" in _one_line(capsys)
    ro = make_read_only(done)
    assert main(["sweep", str(exp), "--out", str(ro), "--workers", "1", "--resume"]) == 2
    assert f"--out {ro}: not writable" in _one_line(capsys)
    assert main(["sweep", str(exp), "--out", str(ro / "next"), "--workers", "1"]) == 2
    assert f"cannot create directory {ro / 'next'}" in _one_line(capsys)
    assert {p: p.read_bytes() for p in done.rglob("*") if p.is_file()} == before
    # a report writes into the sweep's directory: refused there too, before it reads
    assert main(["report", str(ro), "--no-figures"]) == 2
    assert f"report DIR {ro}: not writable" in _one_line(capsys)
    assert not (ro / "summary.csv").exists()


def test_schema_into_a_read_only_place_is_refused(tmp_path: Path, make_read_only,
                                                  capsys) -> None:
    d = tmp_path / "d"
    d.mkdir()
    (d / "old.json").write_text("{}\n")
    ro = make_read_only(d)
    for name in ("new.json", "old.json"):
        assert main(["schema", "config", "--out", str(ro / name)]) == 2
        assert f"--out {ro / name}: not writable" in _one_line(capsys)
    assert (ro / "old.json").read_text() == "{}\n" and not (ro / "new.json").exists()


def test_the_check_leaves_nothing_behind(tmp_path: Path, capsys) -> None:
    """Checking a missing --out creates it and removes it again: a run refused later (an
    unknown method) leaves no directory behind."""
    out = tmp_path / "a" / "b"
    assert main(["run", SCENARIO, "--method", "magic", "--out", str(out)]) == 2
    assert "--method" in _one_line(capsys)
    assert list(tmp_path.iterdir()) == []


def test_gui_without_a_display_is_refused_before_launching(tmp_path: Path, monkeypatch,
                                                           capsys) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    out = tmp_path / "o"
    assert main(["run", SCENARIO, "--method", "none", "--backend", "traci", "--gui",
                 "--out", str(out)]) == 2
    assert "--gui: no display to open (DISPLAY is not set)" in _one_line(capsys)
    assert not out.exists()


def test_gui_whose_display_does_not_open_is_sumo_guis_own_error(tmp_path: Path, monkeypatch,
                                                                capsys) -> None:
    """A DISPLAY that names no X server: sumo-gui itself starts and fails; its own message
    is the SUMO error's (exit 1), not a TraCI traceback."""
    if Path("/tmp/.X11-unix/X97").exists():
        pytest.skip("an X server runs on display :97 here")
    monkeypatch.setenv("DISPLAY", ":97")
    assert main(["run", SCENARIO, "--method", "none", "--backend", "traci", "--gui",
                 "--out", str(tmp_path / "o")]) == 1
    err = _one_line(capsys, "warnsim: SUMO error: ")
    assert "sumo-gui ended before TraCI could connect (exit status 1)" in err
    assert "unable to open display :97" in err  # sumo-gui's own words


def _sumo_children() -> list[int]:
    """The plug-in's own search for this process's ``sumo`` children."""
    spec = importlib.util.spec_from_file_location("kill_sumo_for_test", KILL.rsplit(":", 1)[0])
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.sumo_children()


@pytest.mark.parametrize("extra", [[], ["--sumo-output", "fcd"]],
                         ids=["shared simulation", "SUMO of its own"])
def test_a_sumo_process_killed_mid_episode_is_one_sumo_error(tmp_path: Path, capsys,
                                                             extra: list[str]) -> None:
    assert main(["run", SCENARIO, "--method", KILL, "--backend", "traci",
                 "--out", str(tmp_path / "o"), *extra]) == 1
    err = _one_line(capsys, "warnsim: SUMO error: ")
    assert "hard_brake: the sumo process ended at t = 1.00 s (killed by signal SIGKILL)" in err
    assert _sumo_children() == []  # reaped, not left a zombie


def test_a_sumo_process_killed_in_a_sweep_is_a_failure_row(tmp_path: Path, capsys) -> None:
    exp = _experiment(tmp_path, f"[none, {KILL}]")
    out = tmp_path / "out"
    assert main(["sweep", str(exp), "--out", str(out), "--workers", "2", "--backend",
                 "traci"]) == 1
    assert "1 of 2 episodes" in capsys.readouterr().out
    failures = pd.read_csv(out / "failures.csv")
    assert failures.method.tolist() == [KILL]
    assert failures.error[0] == ("SumoError: hard_brake: the sumo process ended at t = 1.00 s "
                                 "(killed by signal SIGKILL)")
    assert pd.read_csv(out / "episodes.csv").method.tolist() == ["none"]


def test_a_sumo_binary_that_cannot_start_is_a_sumo_error(tmp_path: Path, monkeypatch,
                                                         capsys) -> None:
    """Not executable (no execute bit: root cannot run it either): ``cannot start`` naming
    it, exit 1 (a SUMO of its own, ``--sumo-output``: never a shared one already running)."""
    fake = tmp_path / "sumo"
    fake.write_text("not a program\n")
    monkeypatch.setattr("warnsim.sumo.launch.sumo_binary", lambda gui=False: str(fake))
    assert main(["run", SCENARIO, "--method", "none", "--backend", "traci",
                 "--sumo-output", "fcd", "--out", str(tmp_path / "o")]) == 1
    err = _one_line(capsys, "warnsim: SUMO error: ")
    assert f"cannot start {fake}: Permission denied" in err


def test_an_out_through_a_broken_symbolic_link_is_refused(tmp_path: Path, capsys) -> None:
    link = tmp_path / "link"
    link.symlink_to(tmp_path / "gone")
    for out in (link, link / "sub"):
        assert main(["run", SCENARIO, "--method", "none", "--out", str(out)]) == 2
        assert f"--out {out}: {link} is a broken symbolic link" in _one_line(capsys)
    assert not (tmp_path / "gone").exists()


# --- issue 24: review, outputs and reports


def _no_episode(monkeypatch: pytest.MonkeyPatch) -> None:
    """An episode started fails the test: what is refused is refused before it runs."""
    def boom(*args, **kwargs):
        raise AssertionError("an episode ran")

    monkeypatch.setattr("warnsim.episode.run_episode", boom)


def test_run_into_a_sweeps_directory_is_refused_before_anything_runs(
        tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch) -> None:
    """`run --out` a sweep's directory would replace the sweep's episodes.csv with its one
    episode (and `report` then summarized that): refused, the sweep's files as they were;
    a directory holding only a sweep's parts/ is a sweep's too."""
    exp = _experiment(tmp_path, seeds=2)
    done = tmp_path / "done"
    assert main(["sweep", str(exp), "--out", str(done), "--workers", "1"]) == 0
    before = {p: p.read_bytes() for p in done.rglob("*") if p.is_file()}
    capsys.readouterr()
    _no_episode(monkeypatch)
    assert main(["run", SCENARIO, "--method", "none", "--out", str(done)]) == 2
    assert _one_line(capsys) == (f"warnsim: error: --out {done}: holds a sweep's results "
                                 "(experiment.yaml, parts/); `warnsim run` would overwrite its "
                                 "episodes.csv: choose another --out\n")
    assert {p: p.read_bytes() for p in done.rglob("*") if p.is_file()} == before
    (done / "experiment.yaml").unlink()
    assert main(["run", SCENARIO, "--method", "none", "--out", str(done)]) == 2
    assert "holds a sweep's results (parts/)" in _one_line(capsys)


@pytest.mark.parametrize(("command", "taken"), [
    ("run", "episodes.csv"), ("run", "steps.csv"), ("run", "timing.csv"),
    ("run", "scenario.yaml"), ("run --sumo-output fcd", "fcd.xml"),
    ("sweep", "episodes.csv"), ("sweep", "failures.csv"), ("sweep", "experiment.yaml")])
def test_an_output_name_taken_by_a_directory_is_refused_up_front(
        tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch, command: str, taken: str
        ) -> None:
    """A directory where run or sweep writes a file: one line naming it, before any episode
    (run wrote its files only after the whole episode, then failed with a traceback)."""
    out = tmp_path / "o"
    (out / taken).mkdir(parents=True)
    _no_episode(monkeypatch)
    what, *extra = command.split()
    args = ([what, SCENARIO, "--method", "none"] if what == "run"
            else [what, str(_experiment(tmp_path)), "--workers", "1"])
    assert main([*args, *extra, "--out", str(out)]) == 2
    assert _one_line(capsys) == (f"warnsim: error: --out {out}: {out / taken} is a directory; "
                                 "the command writes a file there (remove it or choose another "
                                 "directory)\n")
    assert sorted(p.name for p in out.iterdir()) == [taken]


def test_an_empty_out_writes_nothing_into_the_working_directory(
        tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    _no_episode(monkeypatch)
    for args in (["run", SCENARIO, "--method", "none", "--out", ""],
                 ["sweep", str(ROOT / "runners" / "smoke.yaml"), "--out", ""],
                 ["report", ""], ["schema", "config", "--out", ""]):
        assert main(args) == 2, args
        assert "is empty; give a " in _one_line(capsys)
    assert list(tmp_path.iterdir()) == []


def test_paths_the_system_refuses_are_one_line(tmp_path: Path, capsys,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    """No permission to look at a path (EACCES: root may look anywhere, so the system's
    answer is simulated here), a name too long (ENAMETOOLONG, for real): each path, for
    --out, the report's directory, a scenario, a configuration or a plug-in file, is one
    line naming it, exit 2."""
    import errno
    import pathlib

    long = tmp_path / ("a" * 300)
    for args, needle in (
            (["run", SCENARIO, "--method", "none", "--out", str(long / "x")], "--out "),
            (["run", str(long), "--method", "none", "--out", str(tmp_path / "o")], str(long)),
            (["run", SCENARIO, "--method", "none", "--config", str(long), "--out",
              str(tmp_path / "o")], str(long)),
            (["run", SCENARIO, "--method", f"{long}.py:X", "--out", str(tmp_path / "o")],
             "--method "),
            (["report", str(long)], "report DIR ")):
        assert main(args) == 2, args
        err = _one_line(capsys)
        assert needle in err and "File name too long" in err, err
    hidden = tmp_path / "hidden"
    stat = pathlib.Path.stat

    def no_access(self, *args, **kwargs):
        if str(self).startswith(str(hidden)):
            raise PermissionError(errno.EACCES, "Permission denied", str(self))
        return stat(self, *args, **kwargs)

    monkeypatch.setattr(pathlib.Path, "stat", no_access)
    _no_episode(monkeypatch)
    for args, line in (
            (["run", SCENARIO, "--method", "none", "--out", str(hidden / "o")],
             f"--out {hidden / 'o'}: cannot be used: Permission denied"),
            (["report", str(hidden)],
             f"report DIR {hidden}: cannot be used: Permission denied"),
            (["schema", "config", "--out", str(hidden / "s.json")],
             f"--out {hidden / 's.json'}: cannot be used: Permission denied"),
            (["run", str(hidden / "s.yaml"), "--method", "none", "--out",
              str(tmp_path / "o")], f"{hidden / 's.yaml'}: Permission denied")):
        assert main(args) == 2, args
        assert _one_line(capsys) == f"warnsim: error: {line}\n"


def test_ctrl_c_during_run_is_one_line_and_exit_130(tmp_path: Path) -> None:
    """SIGINT in the middle of an episode (a real process; the plug-in sleeps in every
    decision and says when it has started): ``warnsim: interrupted``, exit 130, as a sweep
    does, and no traceback."""
    import os
    import signal
    import sys
    import time

    started = tmp_path / "started"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "WARNSIM_TEST_STARTED": str(started)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "warnsim.cli", "run", SCENARIO, "--method",
         f"{ROOT / 'tests' / 'plugins' / 'sleepy.py'}:Sleepy", "--out", str(tmp_path / "o")],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while not started.exists() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert started.exists(), proc.communicate(timeout=10)
        proc.send_signal(signal.SIGINT)
        _out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert (proc.returncode, err) == (130, "warnsim: interrupted\n"), err
    assert not (tmp_path / "o" / "episodes.csv").exists()
