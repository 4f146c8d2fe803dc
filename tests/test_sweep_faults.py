"""Faults of a sweep, with real processes: two sweeps into one directory, an episode that
never returns (``--episode-timeout``), the sweep's process killed (its workers must die
with it), a Dask worker killed mid-sweep."""

from __future__ import annotations

import contextlib
import io
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pandas as pd
import psutil
import pytest

from warnsim.cli import main
from warnsim.config import ConfigError, dump_yaml
from warnsim.deadline import EpisodeTimeout, episode_deadline
from warnsim.experiment import load_experiment
from warnsim.methods import METHODS
from warnsim.sweep import LOCK, sweep

pytestmark = pytest.mark.slow  # left out of `make test-fast`

ROOT = Path(__file__).resolve().parents[1]
PLUG = ROOT / "tests" / "plugins" / "hang.py"
SCENARIO = ROOT / "sumo_scenarios" / "hard_brake" / "scenario.yaml"
BIN = Path(sys.executable).parent


def _experiment(tmp_path: Path, name: str, methods: str, seeds: int = 6,
                extra: str = "") -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(f"name: {name}\nseed: 7\nseeds: {seeds}\nscenarios: [{SCENARIO}]\n"
                    f"gaps: [8.5, 13.5]\nmethods: [{methods}]\n{extra}")
    return path


def _env(**extra: str) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT), **extra}


def _sweep_cmd(exp: Path, out: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "warnsim.cli", "sweep", str(exp), "--out", str(out), *args]


def _wait_for(cond, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


def _done_parts(out: Path) -> list[Path]:
    return sorted((out / "parts").glob("*.done.csv")) if (out / "parts").is_dir() else []


@contextlib.contextmanager
def _killed_at_exit(procs: list[subprocess.Popen]) -> Iterator[list[subprocess.Popen]]:
    """Every process started (each in a session of its own) is killed with its group."""
    try:
        yield procs
    finally:
        for p in procs:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(p.pid, signal.SIGKILL)
            p.wait()


@pytest.fixture(scope="module")
def slow_reference(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, bytes]:
    """An experiment of 12 episodes of the Slow plug-in and its episodes.csv, run without
    the sleep (its rows do not depend on it)."""
    tmp = tmp_path_factory.mktemp("slow")
    exp = _experiment(tmp, "slow", f"{PLUG}:Slow")
    res = sweep(load_experiment(exp, known_methods=METHODS), tmp / "ref", workers=1,
                progress=io.StringIO())
    assert res == {"episodes": 12, "written": 12, "failed": 0, "interrupted": False}
    return exp, (tmp / "ref" / "episodes.csv").read_bytes()


# --------------------------------------------------------------------------- the lock


def test_a_second_sweep_into_a_running_sweeps_directory_is_refused(
        tmp_path: Path, slow_reference: tuple[Path, bytes], capsys) -> None:
    """The audit's case: the experiment and a copy with another take-over model into one
    --out. The second is refused at once (with or without --resume), naming the first's
    pid; the report waits; the first completes with its own experiment.yaml and rows."""
    exp, reference = slow_reference
    other = _experiment(tmp_path, "other", f"{PLUG}:Slow",
                        extra="set: {takeover.model: reflex}\n")
    out = tmp_path / "o"
    with _killed_at_exit([]) as procs:
        first = subprocess.Popen(_sweep_cmd(exp, out, "--workers", "1"), start_new_session=True,
                                 env=_env(WARNSIM_TEST_SLOW="0.05"),
                                 stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        procs.append(first)
        _wait_for(lambda: _done_parts(out), 60, "the first sweep's first part")
        for argv in (["sweep", str(other), "--out", str(out), "--workers", "1"],
                     ["sweep", str(exp), "--out", str(out), "--resume"],
                     ["report", str(out), "--no-figures"]):
            assert main(argv) == 2
            err = capsys.readouterr().err
            assert err.count("\n") == 1 and "Traceback" not in err, err
            assert f"(pid {first.pid})" in err, err
            assert (f"--out {out}: another sweep" in err) if argv[0] == "sweep" else \
                "still writing it; run the report when that sweep has ended" in err, err
        assert first.poll() is None, "the first sweep ended before the others were refused"
        _, err = first.communicate(timeout=120)
        assert first.returncode == 0, err
    assert "FileNotFoundError" not in err
    assert (out / "episodes.csv").read_bytes() == reference
    assert (out / "experiment.yaml").read_text() == dump_yaml(
        load_experiment(exp).to_yaml(relative_to=out))
    assert not (out / LOCK).exists()  # released: the next sweep may come
    assert main(["sweep", str(exp), "--out", str(out), "--resume"]) == 0


def test_a_killed_sweep_leaves_no_stale_lock(tmp_path: Path,
                                             slow_reference: tuple[Path, bytes]) -> None:
    exp, reference = slow_reference
    out = tmp_path / "o"
    proc = subprocess.Popen(_sweep_cmd(exp, out, "--workers", "1"), start_new_session=True,
                            env=_env(WARNSIM_TEST_SLOW="0.05"), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    with _killed_at_exit([proc]):
        _wait_for(lambda: _done_parts(out), 60, "the sweep's first part")
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert (out / LOCK).read_text().strip() == str(proc.pid)  # its file stays, locking nothing
    res = sweep(load_experiment(exp), out, resume=True, workers=1, progress=io.StringIO())
    assert res["written"] == 12 and (out / "episodes.csv").read_bytes() == reference


def test_two_sweeps_in_one_process_exclude_each_other(tmp_path: Path) -> None:
    """flock belongs to an open file, not to a process: a second lock from this process is
    refused too, and a refused sweep removes nothing of the holder's."""
    from warnsim.sweep import SweepLock

    out = tmp_path / "o"
    out.mkdir()
    holder = SweepLock(out)
    holder.acquire()
    try:
        with pytest.raises(ConfigError, match=rf"another sweep \(pid {os.getpid()}\)"):
            SweepLock(out).acquire()
        assert (out / LOCK).exists()
    finally:
        holder.release()
    again = SweepLock(out)
    again.acquire()
    again.release()


def test_pool_workers_do_not_hold_the_lock(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                           slow_reference: tuple[Path, bytes]) -> None:
    """A forked worker inherits the sweep's open files; it must close its copy of the lock
    (an flock lasts while any copy is open: a worker that outlived a killed sweep would keep
    the directory locked). Each episode checks its worker's open files."""
    import warnsim.sweep

    real = warnsim.sweep.worker.run_one

    def run_one(exp, spec, outputs=None) -> dict:
        for fd in os.listdir("/proc/self/fd"):
            with contextlib.suppress(OSError):
                if os.readlink(f"/proc/self/fd/{fd}").endswith(LOCK):
                    raise RuntimeError(f"the worker holds {LOCK}")
        return real(exp, spec, outputs)

    monkeypatch.setattr(warnsim.sweep.worker, "run_one", run_one)  # forked workers inherit it
    exp, reference = slow_reference
    res = sweep(load_experiment(exp), tmp_path / "o", workers=2, progress=io.StringIO())
    assert res["failed"] == 0, (tmp_path / "o" / "failures.csv").read_text()
    assert (tmp_path / "o" / "episodes.csv").read_bytes() == reference


# --------------------------------------------------------------------------- orphans


@pytest.mark.parametrize("executor", ["process", "dask"])
def test_the_workers_die_with_a_killed_sweep(executor: str, tmp_path: Path,
                                             slow_reference: tuple[Path, bytes]) -> None:
    """SIGKILL of the sweep's own process (not its group): no handler of it runs, and its
    pool workers (or its LocalCluster's) must still be gone within a few seconds."""
    exp, _ = slow_reference
    out = tmp_path / "o"
    proc = subprocess.Popen(_sweep_cmd(exp, out, "--workers", "2", "--executor", executor),
                            start_new_session=True,
                            env=_env(WARNSIM_TEST_SLOW="0.05"), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    with _killed_at_exit([proc]):
        parent = psutil.Process(proc.pid)
        _wait_for(lambda: len(parent.children()) >= 2 and _done_parts(out), 60,
                  "two workers and a part")
        workers = parent.children(recursive=True)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()

        def gone() -> bool:
            for w in workers:
                with contextlib.suppress(psutil.NoSuchProcess):
                    if w.is_running() and w.status() != psutil.STATUS_ZOMBIE:
                        return False
            return True

        try:
            _wait_for(gone, 5, "the orphaned workers to die")
        finally:
            for w in workers:
                with contextlib.suppress(psutil.NoSuchProcess):
                    w.kill()


# --------------------------------------------------------------------------- timeouts


@pytest.mark.parametrize("in_thread", [False, True], ids=["main thread", "other thread"])
def test_the_deadline_stops_a_python_loop_and_never_fires_late(in_thread: bool) -> None:
    """The deadline interrupts a busy loop, not before its time (how long after depends on
    the machine's load: only bounded here), and a deadline that ended raises nothing
    later."""
    caught: list[object] = []

    def body() -> None:
        t0 = time.monotonic()
        try:
            with episode_deadline(0.2):
                while True:
                    pass
        except EpisodeTimeout:
            caught.append(time.monotonic() - t0)
        with episode_deadline(0.05):  # ends before its time: nothing raised later
            pass
        time.sleep(0.2)
        caught.append("quiet")

    if in_thread:
        t = threading.Thread(target=body)
        t.start()
        t.join(10)
    else:
        body()
    assert len(caught) == 2 and caught[1] == "quiet", caught
    assert isinstance(caught[0], float) and 0.15 <= caught[0] < 5.0, caught  # 0.2 s, + load


def _hang_experiment(tmp_path: Path) -> Path:
    return _experiment(tmp_path, "hang", f"none, {PLUG}:Hang", seeds=2, extra="")


@pytest.mark.parametrize("executor", ["process", "dask"])
def test_an_episode_that_never_returns_is_a_failure_and_resume_retries_it(
        executor: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    """Hang's decide loops forever (on a pool worker's main thread, on a Dask worker's
    thread): those episodes become failures naming the timeout and where they stopped; the
    others complete; once the cause is gone, --resume runs them."""
    flag = tmp_path / "hang"
    flag.touch()
    monkeypatch.setenv("WARNSIM_TEST_HANG", str(flag))
    exp, out = _hang_experiment(tmp_path), tmp_path / "o"
    argv = ["sweep", str(exp), "--out", str(out), "--workers", "2", "--executor", executor,
            "--episode-timeout", "2"]
    t0 = time.monotonic()
    assert main(argv) == 1
    assert time.monotonic() - t0 < 60
    printed = capsys.readouterr().out
    assert "4 of 8 episodes" in printed and "4 failed" in printed, printed
    fails = pd.read_csv(out / "failures.csv")
    assert len(fails) == 4 and fails.method.str.endswith(":Hang").all()
    assert fails.error.str.fullmatch(
        r"EpisodeTimeout: the episode ran longer than --episode-timeout 2 s "
        r"\(stopped in decide, hang\.py:\d+\)").all(), fails.error[0]
    assert (pd.read_csv(out / "episodes.csv").method == "none").all()
    flag.unlink()
    assert main([*argv[:-4], "--resume", "--episode-timeout", "30"]) == 0
    assert len(pd.read_csv(out / "episodes.csv")) == 8
    assert len(pd.read_csv(out / "failures.csv")) == 0


def test_a_worker_stuck_outside_python_is_killed_and_its_episode_a_failure(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Stuck's decide loops inside C, where the timeout's exception never arrives: the
    sweep kills the stuck workers from outside (at the timeout plus the grace), runs the
    episodes that were in flight alone, records the stuck ones, and completes the rest."""
    import warnsim.sweep

    monkeypatch.setattr(warnsim.sweep.pool, "STUCK_GRACE_S", 1.0)
    flag = tmp_path / "hang"
    flag.touch()
    monkeypatch.setenv("WARNSIM_TEST_HANG", str(flag))
    exp = _experiment(tmp_path, "stuck", f"none, {PLUG}:Stuck", seeds=1)
    out = tmp_path / "o"
    t0 = time.monotonic()
    res = sweep(load_experiment(exp), out, workers=2, episode_timeout=1.0,
                progress=io.StringIO())
    assert time.monotonic() - t0 < 30
    assert res == {"episodes": 4, "written": 2, "failed": 2, "interrupted": False}
    fails = pd.read_csv(out / "failures.csv")
    assert fails.method.str.endswith(":Stuck").all()
    assert fails.error.str.fullmatch(
        r"EpisodeTimeout: the episode ran longer than --episode-timeout 1 s and did not "
        r"return to Python to be stopped \(.*\): its worker process was killed").all()
    flag.unlink()
    res = sweep(load_experiment(exp), out, workers=2, resume=True, episode_timeout=30.0,
                progress=io.StringIO())
    assert res["written"] == 4 and res["failed"] == 0


def test_run_stops_at_its_timeout(tmp_path: Path, capsys) -> None:
    code = main(["run", str(SCENARIO), "--method", f"{PLUG}:Hang", "--out", str(tmp_path / "o"),
                 "--episode-timeout", "0.5"])
    err = capsys.readouterr().err
    assert code == 1, err
    assert err.startswith("warnsim: episode failed: EpisodeTimeout: the episode ran longer "
                          "than --episode-timeout 0.5 s (stopped in decide, hang.py:")
    assert err.count("\n") == 1


# --------------------------------------------------------------------------- Dask


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def dask_cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict]:
    """A real ``dask scheduler`` and one ``dask worker`` (one thread, with its nanny, which
    restarts a worker process that dies) on loopback. The scheduler gives up on a task at
    the first death of a worker running it (allowed-failures 0: ``KilledWorker`` at once).
    The worker sleeps 0.05 s a decision in the Slow plug-in and crashes in the Crash
    plug-in while the file ``crash`` exists."""
    tmp = tmp_path_factory.mktemp("dask")
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = _env(WARNSIM_TEST_SLOW="0.05", WARNSIM_TEST_CRASH=str(tmp / "crash"),
               DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES="0")
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    with _killed_at_exit([]) as procs:
        procs.append(subprocess.Popen(
            [str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
             "--no-dashboard"], env=env, start_new_session=True, **quiet))
        worker = subprocess.Popen(
            [str(BIN / "dask"), "worker", addr, "--host", "127.0.0.1", "--nthreads", "1",
             "--nworkers", "1", "--no-dashboard", "--death-timeout", "60"], env=env,
            start_new_session=True, **quiet)
        procs.append(worker)
        yield {"addr": addr, "worker": worker, "env": env, "crash": tmp / "crash",
               "procs": procs}


def _dask_sweep(cluster: dict, exp: Path, out: Path, *args: str) -> subprocess.Popen:
    run = subprocess.Popen(_sweep_cmd(exp, out, "--workers", "1", "--executor", "dask",
                                      "--scheduler", cluster["addr"], "--connect-timeout",
                                      "60", *args),
                           env=cluster["env"], start_new_session=True,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    cluster["procs"].append(run)
    return run


def test_a_killed_dask_worker_loses_nothing(tmp_path: Path, dask_cluster: dict,
                                            slow_reference: tuple[Path, bytes]) -> None:
    """The worker process is SIGKILLed mid-sweep from outside. The scheduler gives up on
    the tasks it was running (KilledWorker), so _run_dask splits them into single
    episodes, which the restarted worker runs: every episode once, the parts written before
    the kill kept, the same bytes as an undisturbed run, nothing failed."""
    exp, reference = slow_reference
    out = tmp_path / "o"
    run = _dask_sweep(dask_cluster, exp, out)
    _wait_for(lambda: _done_parts(out), 90, "the first part")
    kept = {p.name: p.read_bytes() for p in _done_parts(out)}
    victims = [c for c in psutil.Process(dask_cluster["worker"].pid).children(recursive=True)
               if "spawn_main" in " ".join(c.cmdline())]
    assert len(victims) == 1, victims
    victims[0].kill()
    _, stderr = run.communicate(timeout=120)
    assert run.returncode == 0, stderr
    assert len(kept) < 6  # killed mid-sweep: 6 chunks of 2 episodes
    assert {p.name: p.read_bytes() for p in _done_parts(out) if p.name in kept} == kept
    sizes = [len(p.read_text().splitlines()) - 1 for p in _done_parts(out)]
    assert 1 in sizes, sizes  # a chunk was split into single episodes after KilledWorker
    assert sum(sizes) == 12
    assert (out / "episodes.csv").read_bytes() == reference
    assert len(pd.read_csv(out / "failures.csv")) == 0


def test_an_episode_that_kills_its_dask_worker_is_a_failure_row(
        tmp_path: Path, dask_cluster: dict) -> None:
    """One episode of four kills its worker every time. It becomes a failure row
    (KilledWorker, also when run alone); an episode that shared the dying worker with it
    is run again, alone, and completes; once the cause is gone, --resume completes the
    file, byte for byte as an undisturbed run."""
    exp = _experiment(tmp_path, "crash", f"{PLUG}:Crash", seeds=1,
                      extra="grid:\n  driver.T_D: [0.8, 1.2]\n")
    res = sweep(load_experiment(exp, known_methods=METHODS), tmp_path / "ref", workers=1,
                progress=io.StringIO())  # no crash here: $WARNSIM_TEST_CRASH is not set
    assert res["written"] == 4
    reference = (tmp_path / "ref" / "episodes.csv").read_bytes()
    out = tmp_path / "o"
    dask_cluster["crash"].touch()
    try:
        run = _dask_sweep(dask_cluster, exp, out)
        _, stderr = run.communicate(timeout=120)
    finally:
        dask_cluster["crash"].unlink()
    assert run.returncode == 1, stderr
    fails = pd.read_csv(out / "failures.csv")
    assert fails[["d_gap", "driver.T_D"]].values.tolist() == [[13.5, 1.2]], fails
    assert fails.error[0].startswith("the Dask task failed, run alone too: KilledWorker")
    assert len(pd.read_csv(out / "episodes.csv")) == 3
    run = _dask_sweep(dask_cluster, exp, out, "--resume")
    _, stderr = run.communicate(timeout=120)
    assert run.returncode == 0, stderr
    assert (out / "episodes.csv").read_bytes() == reference
