"""Batch sweeps: every episode of an experiment, on a process pool or a Dask cluster.

Reliability: workers return finished chunks of episodes; the parent alone writes them, each
chunk as its own part file (written to a temporary name, fsynced, renamed), so an interrupt
or a killed process never leaves a half-written result. ``--resume`` reads the parts and
runs only the episodes that are missing (failed ones are tried again). ``episodes.csv`` is
rebuilt from the parts in the experiment's canonical order at the end of every run, so the
same experiment gives the same bytes whatever the number of workers, the executor, or how
often it was interrupted.

An episode that raises (a SUMO error, a bad grid value) becomes a row of ``failures.csv``
with its message; the sweep goes on, and the exit status says that something failed. So
does an episode that runs longer than ``episode_timeout`` (:func:`episode_deadline`).

One sweep at a time writes a directory: a sweep holds an exclusive ``flock`` on
``OUT/.sweep.lock`` from before it reads the directory to after its last write, and a second
sweep into it is refused at once (:class:`SweepLock`). The kernel releases the lock of a
process that dies, so a killed sweep leaves no stale lock. Worker processes die with the
sweep (:func:`_die_with_parent`).
"""

from __future__ import annotations

import collections
import contextlib
import csv
import hashlib
import io
import math
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, CancelledError, ProcessPoolExecutor, wait
from concurrent.futures import TimeoutError as FutureTimeoutError
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

import yaml

from warnsim.config import ConfigError, dump_yaml, load_config, split_overrides
from warnsim.deadline import (
    EpisodeTimeout,
    check_timeout,
    episode_deadline,
    timeout_message,
)
from warnsim.experiment import EpisodeSpec, Experiment, load_experiment
from warnsim.outputs import fmt

PARTS = "parts"
FAILURE_COLUMNS = ("scenario", "d_gap", "method", "replicate", "seed", "error")


class SweepInterruptedError(Exception):
    """Raised by the SIGTERM handler so that a terminated sweep stops like Ctrl-C."""


def episode_columns(exp: Experiment) -> list[str]:
    from warnsim.episode import EPISODE_COLUMNS

    return [*EPISODE_COLUMNS, *exp.grid_keys, "replicate"]


# --------------------------------------------------------------------------- worker side


_LOADED: dict[str, tuple[Any, Any]] = {}


def _load(exp_config: str | None, scenario_path: str, overrides: dict[str, Any]
          ) -> tuple[Any, Any]:
    """The scenario and configuration of an episode, cached per worker process (the key is
    the overrides' YAML text: grid values may be mappings, which do not hash)."""
    from warnsim.scenario import load_scenario

    key = f"{exp_config}|{scenario_path}|{yaml.safe_dump(overrides, sort_keys=True)}"
    if key not in _LOADED:
        if len(_LOADED) > 256:
            _LOADED.clear()
        cfg_over, sc_over = split_overrides(overrides)
        _LOADED[key] = (load_scenario(scenario_path, sc_over), load_config(exp_config, cfg_over))
    return _LOADED[key]


@dataclass(frozen=True)
class EpisodeOutputs:
    """What a sweep's episodes write besides their row, and how they run: ``steps.csv`` into
    ``steps_dir``; SUMO's own outputs (kinds of :data:`~warnsim.sumo_world.SUMO_OUTPUTS`) for
    the first ``sumo_replicates`` replicates of every cell into ``sumo_dir``, as
    ``FILE_STEM.KIND.xml``; the SUMO ``backend``. None of it changes an episode's row.

    The directories are made absolute where this is made (in the sweep's process): SUMO
    reads some output paths relative to the SUMO configuration's folder rather than the
    working directory (the SSM device's file), and a worker may run elsewhere."""

    steps_dir: str | None = None
    sumo_dir: str | None = None
    sumo_kinds: tuple[str, ...] = ()
    sumo_replicates: int = 1
    backend: str = "libsumo"
    timeout: float | None = None
    """Seconds an episode may take (:func:`episode_deadline`); None: no limit."""

    def __post_init__(self) -> None:
        for name in ("steps_dir", "sumo_dir"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, os.path.abspath(value))

    def sumo_files(self, spec: EpisodeSpec) -> dict[str, str]:
        if self.sumo_dir is None or spec.replicate not in range(self.sumo_replicates):
            return {}
        return {k: str(Path(self.sumo_dir) / f"{spec.file_stem}.{k}.xml")
                for k in self.sumo_kinds}


def run_one(exp: Experiment, spec: EpisodeSpec, outputs: EpisodeOutputs | None = None
            ) -> dict[str, Any]:
    """One episode of the sweep, as its ``episodes.csv`` row (formatted cells)."""
    from warnsim.episode import run_episode
    from warnsim.methods import make_method
    from warnsim.outputs import write_steps
    from warnsim.scenario import load_scenario  # noqa: F401 - imported before the deadline

    outputs = outputs or EpisodeOutputs()
    steps_dir = outputs.steps_dir
    with episode_deadline(outputs.timeout):
        scenario, cfg = _load(exp.config, spec.scenario_path,
                              exp.overrides(spec.method, spec.grid))
        result = run_episode(scenario, cfg, make_method(spec.method, Path(exp.path).parent),
                             seed=spec.seed, d_gap=spec.d_gap,
                             record_steps=steps_dir is not None,
                             sumo_outputs=outputs.sumo_files(spec), backend=outputs.backend)
    if steps_dir is not None:
        write_steps(Path(steps_dir) / f"{spec.file_stem}.csv", result)
    row = dict(result.summary)
    row.update(dict(spec.grid))
    row["replicate"] = spec.replicate
    return row


def run_chunk(exp: Experiment, specs: Sequence[EpisodeSpec], outputs: EpisodeOutputs | None
              ) -> tuple[list[tuple[str, list[str]]], list[tuple[str, list[str]]]]:
    """Run episodes; returns ``(done, failed)`` as (episode key, formatted cells) lists."""
    columns = episode_columns(exp)
    done, failed = [], []
    for spec in specs:
        try:
            row = run_one(exp, spec, outputs)
        except EpisodeTimeout as exc:
            failed.append(failure(spec, timeout_message(outputs and outputs.timeout, exc)))
            continue
        except Exception as exc:
            failed.append(failure(spec, f"{type(exc).__name__}: {exc}"))
            continue
        done.append((spec.key, [fmt(row.get(c, "")) for c in columns]))
    return done, failed


def failure(spec: EpisodeSpec, message: str) -> tuple[str, list[str]]:
    """A ``failures.csv`` row (episode key, formatted cells); the message on one line."""
    cells = [fmt(v) for v in (spec.scenario, spec.d_gap, spec.method, spec.replicate,
                              spec.seed, " ".join(message.split()))]
    return spec.key, [*(fmt(v) for _, v in spec.grid), *cells]


WORKER_DIED = ("the worker process died twice while running this episode alone (killed by a "
               "signal, e.g. SIGKILL from the out-of-memory killer, or a crash inside SUMO)")


def _init_worker(parent: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides what an interrupt does
    for fd in _LOCK_FDS:  # a forked worker's copies: the lock is the parent's alone
        with contextlib.suppress(OSError):
            os.close(fd)
    _LOCK_FDS.clear()
    _die_with_parent(parent)


def _die_with_parent(parent: int) -> None:
    """End this worker process (by SIGKILL) when the sweep's process ``parent`` dies, even
    by SIGKILL (no handler of the parent's runs then). On Linux the kernel sends it
    (``prctl(PR_SET_PDEATHSIG)``): it fires when the *thread* that started this process
    ends, which is the thread that runs :func:`sweep` (its pools are started, used and shut
    down there). Everywhere, a daemon thread checks every 0.5 s that ``parent`` is still
    this process's parent (it covers a parent that died before the ``prctl``, too)."""
    if sys.platform.startswith("linux"):
        import ctypes

        with contextlib.suppress(OSError, AttributeError):  # a libc without prctl
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0)  # PDEATHSIG

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(0.5)
        os.kill(os.getpid(), signal.SIGKILL)

    threading.Thread(target=watch, name="warnsim-parent-watch", daemon=True).start()


# --------------------------------------------------------------------------- the lock


LOCK = ".sweep.lock"
_LOCK_FDS: set[int] = set()
"""The descriptors of the locks this process holds. A forked pool worker closes its
copies (:func:`_init_worker`): an ``flock`` is held as long as any copy is open, and a
worker that outlived its sweep would otherwise keep the directory locked."""


class SweepLock:
    """The exclusive ``flock`` on ``OUT/.sweep.lock`` that a sweep holds while it reads and
    writes ``OUT``. The file holds the holder's pid (for the message of a refused sweep);
    it is removed when the lock is released, and left by a killed sweep, whose lock the
    kernel released (a stale file locks nothing). An ``flock`` belongs to an open file,
    not a process: two sweeps in one process exclude each other too."""

    def __init__(self, out: Path) -> None:
        self.out = out
        self.path = out / LOCK
        self.fd: int | None = None

    def acquire(self) -> None:
        """Take the lock, or raise :class:`ConfigError` naming the holder's pid."""
        import fcntl

        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = _lock_holder(fd)
                os.close(fd)
                raise ConfigError(f"--out {self.out}", "", f"another sweep ({holder}) is "
                                  "writing this directory; wait for it to end, or choose "
                                  "another --out") from None
            try:  # the previous holder may have removed the file between open and flock
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self.fd = fd
        _LOCK_FDS.add(fd)

    def release(self) -> None:
        if self.fd is None:
            return
        with contextlib.suppress(FileNotFoundError):
            self.path.unlink()  # before the unlock: a later sweep makes a new file
        _LOCK_FDS.discard(self.fd)
        os.close(self.fd)
        self.fd = None


def _lock_holder(fd: int) -> str:
    """``pid N`` of the lock file's holder (it writes it just after taking the lock)."""
    for _ in range(50):
        text = os.pread(fd, 32, 0).decode(errors="replace").strip()
        if text.isdigit():
            return f"pid {text}"
        time.sleep(0.01)
    return "pid unknown"


def refuse_if_running(out: Path, what: str) -> None:
    """Raise :class:`ConfigError` if a sweep holds ``out``'s lock (``what``: the command
    that must wait, e.g. ``report``)."""
    import fcntl

    try:
        fd = os.open(out / LOCK, os.O_RDONLY)
    except OSError:
        return  # no lock file: no sweep (a running one always has it)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ConfigError(str(out), "", f"a sweep ({_lock_holder(fd)}) is still writing "
                              f"it; run {what} when that sweep has ended") from None
        fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)


# --------------------------------------------------------------------------- parent side


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("w", newline="") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    fd = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _csv_text(header: Sequence[str], rows: Iterator[Sequence[str]] | list) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    return buf.getvalue()


def _read_parts(parts: Path, suffix: str) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for f in sorted(parts.glob(f"*{suffix}")):
        with f.open(newline="") as fh:
            reader = csv.reader(fh)
            next(reader, None)
            for row in reader:
                out[row[0]] = row[1:]
    return out


class Progress:
    """A progress bar on a terminal; plain periodic lines otherwise."""

    def __init__(self, total: int, done: int, stream: TextIO, every_s: float = 10.0) -> None:
        self.total, self.start_done, self.stream = total, done, stream
        self.t0 = time.monotonic()
        self.last = 0.0
        self.every_s = every_s
        self.tty = stream.isatty()

    def update(self, done: int, failed: int, final: bool = False) -> None:
        now = time.monotonic()
        if not final and not self.tty and now - self.last < self.every_s:
            return
        if not final and self.tty and now - self.last < 0.2:
            return
        self.last = now
        ran = done - self.start_done
        rate = ran / (now - self.t0) if now > self.t0 else 0.0
        eta = (self.total - done) / rate if rate > 0 else math.inf
        eta_s = "--" if not math.isfinite(eta) else f"{int(eta // 60)}m{int(eta % 60):02d}s"
        text = (f"{done}/{self.total} episodes, {rate:.1f}/s, ETA {eta_s}, "
                f"failures {failed}")
        if self.tty:
            width = 30
            filled = int(width * done / max(self.total, 1))
            self.stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {text}")
            if final:
                self.stream.write("\n")
        else:
            self.stream.write(f"sweep: {text}\n")
        self.stream.flush()


def _chunks(specs: list[EpisodeSpec], workers: int) -> list[list[EpisodeSpec]]:
    size = max(1, min(25, math.ceil(len(specs) / max(1, workers * 8))))
    return [specs[i:i + size] for i in range(0, len(specs), size)]


def _default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _bounded(timeout: float | None, exp: Experiment, method: str, hook: str,
             call: Callable[[], Any]) -> Any:
    """``call()`` within ``timeout`` seconds (:func:`episode_deadline`; ``None``: unbounded);
    one that does not return in time is a :class:`ConfigError` naming the method and the
    hook (its constructor, its ``check``)."""
    try:
        with episode_deadline(timeout):
            return call()
    except EpisodeTimeout:
        i = list(exp.methods).index(method)
        raise ConfigError(exp.path, f"methods.{i}", f"method {method!r}: {hook} did not return "
                          f"within --episode-timeout {timeout:g} s (at load time, before any "
                          "episode)") from None


def check_experiment(exp: Experiment, timeout: float | None = None) -> None:
    """Load every scenario, configuration and method of the experiment (each grid point,
    each gap) and run each method's own checks, so that a bad combination is one
    :class:`ConfigError` naming the experiment file and key at load time, before any
    episode runs. With ``timeout`` (``--episode-timeout``) building a method (import and
    constructor) and its ``check`` are each bounded by it, in the main thread by
    ``SIGALRM`` (:func:`episode_deadline`: a loop inside compiled code is not reached);
    without it nothing here is bounded. A plug-in's own :class:`ConfigError` from ``check``
    is named after the experiment, the method and the grid point."""
    from warnsim.episode import check_sensors, decision_steps, resolve_config
    from warnsim.methods import check_method, make_method
    from warnsim.scenario import load_scenario

    scenarios: dict[str, Any] = {}
    configs: dict[str, Any] = {}
    for sc_path in exp.scenarios:
        for grid in exp.grid_points():
            worlds: dict[str, Any] = {}
            for method in exp.methods:
                cfg_over, sc_over = split_overrides(exp.overrides(method, grid))
                cfg_origins, sc_origins = exp.origins(method, grid)
                key = f"{sc_path}|{yaml.safe_dump(sc_over, sort_keys=True)}"
                if key not in scenarios:
                    base = load_scenario(sc_path, sc_over, sc_origins)
                    scenarios[key] = [base if g is None else
                                      base.with_gap(g, source=f"{exp.path}: gaps.{i}")
                                      for i, g in enumerate(exp.gaps)]
                ckey = yaml.safe_dump(cfg_over, sort_keys=True)
                if ckey not in configs:
                    configs[ckey] = load_config(exp.config, cfg_over, cfg_origins)
                for sc in scenarios[key]:
                    cfg = resolve_config(configs[ckey], sc)
                    worlds[method] = _drivers_of(cfg)
                    at = ", ".join(f"{k}={v!r}" for k, v in grid)
                    where = (f"{exp.path} (method {method}, scenario {sc.name}"
                             + (f", {at}" if at else "") + ")")
                    try:
                        decision_steps(cfg, sc)
                        check_sensors(cfg, sc)
                    except ConfigError as exc:
                        if exc.source not in ("config", "--schedule"):
                            raise
                        raise ConfigError(where, exc.path, exc.reason) from None
                    m = _bounded(timeout, exp, method, "building it (import and constructor)",
                                 lambda method=method: make_method(method,
                                                                   Path(exp.path).parent))
                    try:
                        _bounded(timeout, exp, method, "its check()",
                                 lambda m=m, cfg=cfg, sc=sc: check_method(m, cfg, sc))
                    except ConfigError as exc:
                        if exc.source == exp.path:  # the timeout's own, named already
                            raise
                        source = where if exc.source in ("config", "--schedule") else (
                            f"{where}: {exc.source}")  # a plug-in's check names its own
                        raise ConfigError(source, exc.path, exc.reason) from None
            _check_same_drivers(exp, worlds)


def _drivers_of(cfg: Any) -> tuple[Any, ...]:
    """What the simulated drivers and the ego's car of an episode are made of: the ``truth``
    configuration's driver, IDM and transition, the desired speed the drivers' IDM aims at
    and the vehicle's limits (the same for every method of a cell, or the cell pairs episodes
    of different drivers)."""
    truth = cfg.truth_config
    return (truth.driver, truth.idm, truth.transition, cfg.reward.v_desire, cfg.vehicle)


def _check_same_drivers(exp: Experiment, worlds: dict[str, Any]) -> None:
    """The methods of a cell meet the same drivers: a ``method_set`` value under ``driver``,
    ``idm``, ``transition`` (without a ``truth`` section these are the drivers' as well as
    the method's belief), ``reward.v_desire`` or ``vehicle`` that changes them is refused,
    naming the key."""
    parts = {"driver": 0, "idm": 1, "transition": 2, "reward.v_desire": 3, "vehicle": 4}

    def part(key: str) -> int | None:
        return parts.get(key) if key == "reward.v_desire" else parts.get(key.split(".")[0])

    first = exp.methods[0]
    for method in exp.methods[1:]:
        if worlds[method] == worlds[first]:
            continue
        differ = {i for i, (a, b) in enumerate(zip(worlds[method], worlds[first], strict=True))
                  if a != b}
        culprits = [(m, k) for m in (method, first) for k, _ in dict(exp.method_set).get(m, ())
                    if part(k) in differ]
        m, key = culprits[0] if culprits else (method, None)
        where = f"method_set.{m}" + (f".{key}" if key else "")
        raise ConfigError(exp.path, where, f"changes the simulated drivers (or the car) of {m}'s "
                          "episodes, not only its belief: without a truth section a "
                          "configuration's driver, idm and transition are the drivers' too, and "
                          "the methods of a cell are paired on the same drivers; pin the drivers "
                          "with truth.* in set or the configuration (then this key is the "
                          "method's belief alone), or put it in set or grid")


def _source_digest() -> str:
    """The installed warnsim's own code and data, hashed (part of a sweep's fingerprint)."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for f in sorted([*root.rglob("*.py"), *root.rglob("*.yaml")]):
        if "__pycache__" not in f.parts:
            h.update(str(f.relative_to(root)).encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def fingerprint(exp: Experiment, out: Path) -> dict[str, str]:
    """Everything that changes an episode, as ``component -> sha256``: the resolved
    experiment; per scenario its resolved YAML and the bytes of its SUMO files (the
    ``.sumocfg``, network, route and additional files, ``traffic.route_files``); per method
    its resolved configuration (transition table included), and for a plug-in the bytes of
    its code (:func:`~warnsim.methods.source_files`: the file of its class and its bases',
    a package's files); warnsim's version and code."""
    from importlib.metadata import PackageNotFoundError, version

    from warnsim.methods import method_name, source_files
    from warnsim.network import read_road
    from warnsim.scenario import load_scenario

    def sha(*chunks: bytes) -> str:
        h = hashlib.sha256()
        for c in chunks:
            h.update(c + b"\0")
        return h.hexdigest()

    out_fp = {"experiment": sha(dump_yaml(exp.to_yaml(relative_to=out)).encode())}
    for path in exp.scenarios:
        sc = load_scenario(path)
        files = [sc.sumocfg_path, *map(Path, read_road(sc.sumocfg_path, path, sc.route).files),
                 *map(Path, sc.traffic_files)]
        out_fp[f"scenario {sc.name} ({path}, with its SUMO files)"] = sha(
            dump_yaml(sc).encode(), *(f.read_bytes() for f in files))
    for method in exp.methods:
        over = dict(exp.fixed)
        over.update(dict(dict(exp.method_set).get(method, ())))
        cfg_over, _ = split_overrides(over)
        out_fp[f"configuration of {method}"] = sha(dump_yaml(load_config(exp.config,
                                                                         cfg_over)).encode())
        base = Path(exp.path).parent
        code = source_files(method, base)
        if code:  # keyed by the name, not the spec: the same whether named relative or not
            out_fp[f"code of method {method_name(method, base)} (its source files)"] = sha(
                *(f.name.encode() + b"\0" + f.read_bytes() for f in code))
    try:
        ver = version("warnsim")
    except PackageNotFoundError:  # pragma: no cover - run from a source tree
        ver = "unknown"
    out_fp["warnsim (version and code)"] = sha(ver.encode(), _source_digest().encode())
    return out_fp


FINGERPRINT = "fingerprint.yaml"


def sweep(exp: Experiment, out: str | os.PathLike, *, workers: int | None = None,
          executor: str = "process", scheduler: str | None = None, resume: bool = False,
          steps: bool = False, progress: TextIO | None = None,
          connect_timeout: float = 10.0, sumo_output: Sequence[str] = (),
          sumo_output_replicates: int = 1, backend: str = "libsumo",
          episode_timeout: float | None = None) -> dict[str, Any]:
    """Run (or resume) a sweep into ``out``; returns counts. See the module doc.

    ``sumo_output`` kinds are written by the first ``sumo_output_replicates`` replicates of
    every cell into ``out/sumo/``; ``backend`` runs every episode with libsumo or TraCI (the
    same rows either way); an episode that runs longer than ``episode_timeout`` seconds is
    a failure (:func:`episode_deadline`). Another sweep writing ``out`` is refused
    (:class:`SweepLock`)."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ConfigError(str(out), "", "exists and is not a directory (--out)")
    if executor not in ("process", "dask"):
        raise ConfigError("--executor", "", f"must be process or dask, got {executor!r}")
    check_timeout(episode_timeout)
    check_experiment(exp, episode_timeout)
    made = [d for d in (out, *out.parents) if not d.exists()]  # deepest first
    out.mkdir(parents=True, exist_ok=True)
    lock = SweepLock(out)
    try:
        lock.acquire()
    except ConfigError:
        _remove_dirs(made)
        raise
    wrote = [False]
    try:
        return _sweep_locked(exp, out, wrote, workers=workers, executor=executor,
                             scheduler=scheduler, resume=resume, steps=steps,
                             progress=progress, connect_timeout=connect_timeout,
                             sumo_output=sumo_output,
                             sumo_output_replicates=sumo_output_replicates, backend=backend,
                             episode_timeout=episode_timeout)
    finally:
        lock.release()
        if not wrote[0]:  # refused before anything was written: as it was
            _remove_dirs(made)


def _remove_dirs(dirs: list[Path]) -> None:
    """Remove the directories a refused sweep made (deepest first; empty ones only)."""
    for d in dirs:
        try:
            d.rmdir()
        except OSError:
            return


def _sweep_locked(exp: Experiment, out: Path, wrote: list[bool], *, workers: int | None,
                  executor: str, scheduler: str | None, resume: bool, steps: bool,
                  progress: TextIO | None, connect_timeout: float,
                  sumo_output: Sequence[str], sumo_output_replicates: int, backend: str,
                  episode_timeout: float | None) -> dict[str, Any]:
    """:func:`sweep`'s work, with ``out``'s lock held; ``wrote[0]`` set once it writes."""
    parts = out / PARTS
    has_parts = parts.exists() and any(parts.glob("*.done.csv"))
    if has_parts and not resume:
        raise ConfigError(str(out), "", "holds results of a sweep already: pass --resume to "
                          "complete it, or choose another --out")
    resolved = dump_yaml(exp.to_yaml(relative_to=out))
    fp = fingerprint(exp, out)
    fp_file = parts / FINGERPRINT
    if has_parts or fp_file.exists():
        old = _read_fingerprint(fp_file)
        changed = [k for k in sorted({*fp, *old}) if fp.get(k) != old.get(k)]
        if changed:
            raise ConfigError(str(out), "", "holds parts of a different experiment; changed "
                              f"since they were written: {'; '.join(changed)}. Choose another "
                              f"--out, or delete {parts} to start again")
    specs = exp.episodes()
    done_keys = set(_read_parts(parts, ".done.csv")) if parts.is_dir() else set()
    todo = [s for s in specs if s.key not in done_keys]
    workers = workers or _default_workers()
    client = cluster = None
    if executor == "dask" and todo:  # connect before anything is written
        client, cluster = _dask_client(scheduler, workers, connect_timeout)
    wrote[0] = True
    parts.mkdir(parents=True, exist_ok=True)
    _write_atomic(fp_file, yaml.safe_dump(fp, sort_keys=True))
    outputs = EpisodeOutputs(
        steps_dir=str(out / "steps") if steps else None,
        sumo_dir=str(out / "sumo") if sumo_output else None, sumo_kinds=tuple(sumo_output),
        sumo_replicates=sumo_output_replicates, backend=backend, timeout=episode_timeout)
    for d in (outputs.steps_dir, outputs.sumo_dir):
        if d:
            Path(d).mkdir(exist_ok=True)
    _write_atomic(out / "experiment.yaml", resolved)
    _write_method_configs(exp, out)
    for f in parts.glob("*.failures.csv"):  # failed episodes are tried again
        f.unlink()
    stream = progress if progress is not None else sys.stderr
    _say_fresh_starts(exp, stream)
    bar = Progress(len(specs), len(specs) - len(todo), stream)
    columns = episode_columns(exp)
    state = {"done": len(specs) - len(todo), "failed": 0, "chunk": 0}

    def store(result: tuple[list, list]) -> None:
        done, failed = result
        state["chunk"] += 1
        stem = f"{os.getpid()}_{time.time_ns()}_{state['chunk']:06d}"
        if done:
            _write_atomic(parts / f"{stem}.done.csv",
                          _csv_text(["episode_key", *columns], ([k, *c] for k, c in done)))
        if failed:
            _write_atomic(parts / f"{stem}.failures.csv",
                          _csv_text(["episode_key", *exp.grid_keys, *FAILURE_COLUMNS],
                                    ([k, *c] for k, c in failed)))
        state["done"] += len(done) + len(failed)
        state["failed"] += len(failed)
        bar.update(state["done"], state["failed"])

    interrupted = False
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        if todo:
            chunks = _chunks(todo, workers)
            if client is not None:
                _run_dask(exp, chunks, outputs, client, store)
            else:
                _run_pool(exp, chunks, outputs, workers, store)
    except (KeyboardInterrupt, SweepInterruptedError):
        interrupted = True
    finally:
        signal.signal(signal.SIGTERM, previous)
        if client is not None:
            client.close()
            if cluster is not None:
                cluster.close()
        n_rows, n_failed = merge(exp, out)
        bar.update(state["done"], n_failed, final=True)
    return {"episodes": len(specs), "written": n_rows, "failed": n_failed,
            "interrupted": interrupted}


def _say_fresh_starts(exp: Experiment, stream: TextIO) -> None:
    """One line per scenario whose episodes each start a SUMO of their own (slower: the
    reason, from :func:`~warnsim.sumo_world.fresh_reason`)."""
    from warnsim.experiment import scenario_name
    from warnsim.scenario import load_scenario
    from warnsim.sumo_world import fresh_reason

    for path in dict.fromkeys(exp.scenarios):
        reason = fresh_reason(load_scenario(path))
        if reason is not None:
            stream.write(f"sweep: {scenario_name(path)}: SUMO is started for every episode "
                         f"({reason})\n")


def _read_fingerprint(path: Path) -> dict[str, str]:
    """A stored fingerprint; parts without a readable one came from an older warnsim."""
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError):
        data = None
    if not isinstance(data, dict):
        return {"warnsim (version and code)": "an older warnsim without a fingerprint"}
    return {str(k): str(v) for k, v in data.items()}


def _raise_interrupt(signum: int, frame: Any) -> None:
    raise SweepInterruptedError()


def _run_pool(exp: Experiment, chunks: list, outputs: EpisodeOutputs | None, workers: int,
              store: Callable[[tuple[list, list]], None]) -> None:
    """Run the chunks on a process pool that survives the death of a worker.

    At most ``workers + 1`` chunks are in flight. When a worker dies (SIGKILL, a segfault
    in SUMO), the pool breaks and every chunk in flight is lost; those episodes are then
    run one at a time in a single-worker pool, where a death is the running episode's own:
    an episode that kills its worker twice there becomes a row of ``failures.csv``. Then a
    fresh pool takes the remaining chunks.

    With a timeout, a worker stuck where :func:`episode_deadline` cannot reach it (code that
    never returns to Python) is killed from here: when no chunk has come back for longer
    than the longest chunk may take (its episodes' timeouts plus :data:`STUCK_GRACE_S`),
    the pool's workers are killed as if they had died, and in the single-worker pool an
    episode that has not come back by its timeout plus the grace is a failure. (With
    ``--workers 1`` the episodes run in this process, where nothing can do that.)
    """
    if workers == 1:  # in this process: no pickling, and one SUMO at a time anyway
        for chunk in chunks:
            store(run_chunk(exp, chunk, outputs))
        return
    queue = collections.deque(chunks)
    while queue:
        lost = _pool_pass(exp, queue, outputs, workers, store)
        if lost:
            _run_isolated(exp, [s for chunk in lost for s in chunk], outputs, store)


STUCK_GRACE_S = 5.0
"""Seconds past an episode's timeout before its worker counts as stuck and is killed (the
timeout's exception is raised, and the episode closes its SUMO, well within it)."""
STUCK = ("EpisodeTimeout: the episode ran longer than --episode-timeout {timeout:g} s and did "
         "not return to Python to be stopped (e.g. a loop inside a C extension): its worker "
         "process was killed")


def _workers_of(pool: ProcessPoolExecutor) -> list[Any]:
    """The pool's worker processes now (the pool forgets them at its shutdown)."""
    return list((getattr(pool, "_processes", None) or {}).values())


def _kill_workers(workers: list[Any]) -> None:
    """SIGKILL these worker processes (their pool then breaks, as at a worker's death)."""
    for proc in workers:
        with contextlib.suppress(OSError, AttributeError, ValueError):
            proc.kill()


def _new_pool(workers: int) -> ProcessPoolExecutor:
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context(
        method), initializer=_init_worker, initargs=(os.getpid(),))


def _pool_pass(exp: Experiment, queue: collections.deque, outputs: EpisodeOutputs | None,
               workers: int,
               store: Callable[[tuple[list, list]], None]) -> list[list[EpisodeSpec]]:
    """Feed ``queue`` to one pool until it is empty or the pool breaks; returns the chunks
    that were in flight when it broke (none if it did not)."""
    pool = _new_pool(workers)
    pending: dict[Any, list[EpisodeSpec]] = {}
    timeout = outputs.timeout if outputs is not None else None
    stuck_after = None if timeout is None else \
        max(len(c) for c in queue) * timeout + STUCK_GRACE_S
    last = time.monotonic()  # when a chunk last came back (or the pass began)
    try:
        while queue or pending:
            while queue and len(pending) <= workers:
                chunk = queue.popleft()
                pending[pool.submit(run_chunk, exp, chunk, outputs)] = chunk
            finished, _ = wait(pending, return_when=FIRST_COMPLETED, timeout=None if
                               stuck_after is None else max(0.1, last + stuck_after
                                                            - time.monotonic()))
            if not finished:  # a chunk that began when the last came back is overdue
                _kill_workers(_workers_of(pool))
                wait(pending)  # each ends now: broken, or finished just before the kill
                lost = []
                for fut, chunk in pending.items():
                    try:
                        store(fut.result())
                    except BrokenProcessPool:
                        lost.append(chunk)
                return lost
            last = time.monotonic()
            for fut in finished:
                chunk = pending.pop(fut)
                try:
                    result = fut.result()
                except BrokenProcessPool:
                    pending[fut] = chunk  # lost with the others in flight
                    return list(pending.values())
                store(result)
        return []
    except (KeyboardInterrupt, SweepInterruptedError):
        _wind_down(pool, list(pending), store)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _wind_down(pool: ProcessPoolExecutor, futures: list[Any],
               store: Callable[[tuple[list, list]], None]) -> None:
    """After a first interrupt (SIGINT, SIGTERM): no chunk is started any more, those in
    flight are waited for and stored (nothing computed is lost); a second interrupt kills
    the workers at once (their chunks are lost, to be run by ``--resume``), so the sweep
    ends promptly. The second interrupt only sets this going -- it raises nothing here,
    where an exception would leave the pool's threads and locks half-released (a parent
    that then waits for ever at exit)."""
    workers = _workers_of(pool)  # before the shutdown below forgets them

    def again(signum: int, frame: Any) -> None:
        _kill_workers(workers)

    handlers = {sig: signal.signal(sig, again) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        pool.shutdown(wait=False, cancel_futures=True)
        for fut in futures:
            try:
                result = fut.result()
            except (BrokenProcessPool, CancelledError):
                continue
            store(result)
        pool.shutdown(wait=True)
    finally:
        for sig, handler in handlers.items():
            signal.signal(sig, handler)


def _run_isolated(exp: Experiment, specs: list[EpisodeSpec], outputs: EpisodeOutputs | None,
                  store: Callable[[tuple[list, list]], None]) -> None:
    """Each episode alone in a one-worker pool, up to twice if the worker dies; once if
    it is stuck past its timeout (its worker is killed)."""
    timeout = outputs.timeout if outputs is not None else None
    pool = _new_pool(1)
    try:
        for spec in specs:
            for attempt in (1, 2):
                fut = pool.submit(run_chunk, exp, [spec], outputs)
                try:
                    store(fut.result(timeout=None if timeout is None else
                                     timeout + STUCK_GRACE_S))
                    break
                except FutureTimeoutError:
                    _kill_workers(_workers_of(pool))
                    pool.shutdown(wait=True)
                    pool = _new_pool(1)
                    store(([], [failure(spec, STUCK.format(timeout=timeout))]))
                    break
                except BrokenProcessPool:
                    pool.shutdown(wait=True)
                    pool = _new_pool(1)
                    if attempt == 2:
                        store(([], [failure(spec, WORKER_DIED)]))
                except (KeyboardInterrupt, SweepInterruptedError):
                    _wind_down(pool, [fut], store)
                    raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _dask_client(scheduler: str | None, workers: int, connect_timeout: float
                 ) -> tuple[Any, Any]:
    """``(client, cluster or None)``: connected to ``scheduler``, or to a new LocalCluster."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise ConfigError("--executor", "dask", "needs Dask: pip install 'warnsim[dask]'"
                          ) from None
    if scheduler:
        try:
            return Client(scheduler, timeout=connect_timeout), None
        except (OSError, TimeoutError, ValueError) as exc:
            raise ConfigError("--scheduler", scheduler, f"no Dask scheduler answered within "
                              f"{connect_timeout:g} s ({type(exc).__name__}: "
                              f"{' '.join(str(exc).split())[:200]})") from None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    return Client(cluster), cluster


def _run_dask(exp: Experiment, chunks: list, outputs: EpisodeOutputs | None, client: Any,
              store: Callable[[tuple[list, list]], None]) -> None:
    """The chunks through Dask. A chunk whose task fails as a whole (Dask gives up on a task
    whose workers keep dying: ``KilledWorker``) is split into single episodes. A single
    episode whose task fails so may only have shared a dying worker with the culprit (Dask
    counts a death against every task the worker was running), so it is tried again at the
    end, alone: when none of this sweep's other tasks runs. One that fails alone too
    becomes a row of ``failures.csv``."""
    from dask.distributed import as_completed

    todo = {client.submit(run_chunk, exp, chunk, outputs, pure=False): chunk
            for chunk in chunks}
    suspects: list[EpisodeSpec] = []
    queue = as_completed(list(todo))
    for fut in queue:
        chunk = todo.pop(fut)
        try:
            result = fut.result()
        except Exception:
            if len(chunk) == 1:
                suspects.append(chunk[0])
                continue
            for spec in chunk:
                single = client.submit(run_chunk, exp, [spec], outputs, pure=False)
                todo[single] = [spec]
                queue.add(single)
            continue
        store(result)
    for spec in suspects:
        try:
            result = client.submit(run_chunk, exp, [spec], outputs, pure=False).result()
        except Exception as exc:
            store(([], [failure(spec, f"the Dask task failed, run alone too: "
                                      f"{type(exc).__name__}: {exc}")]))
            continue
        store(result)


def merge(exp: Experiment, out: Path) -> tuple[int, int]:
    """Rebuild ``episodes.csv`` and ``failures.csv`` from the parts, in canonical order."""
    parts = out / PARTS
    order = {s.key: s.index for s in exp.episodes()}
    done = _read_parts(parts, ".done.csv")
    failed = _read_parts(parts, ".failures.csv")
    rows = sorted((order[k], cells) for k, cells in done.items() if k in order)
    fails = sorted((order[k], cells) for k, cells in failed.items()
                   if k in order and k not in done)
    _write_atomic(out / "episodes.csv", _csv_text(episode_columns(exp), (c for _, c in rows)))
    _write_atomic(out / "failures.csv", _csv_text([*exp.grid_keys, *FAILURE_COLUMNS],
                                                  (c for _, c in fails)))
    return len(rows), len(fails)


def _write_method_configs(exp: Experiment, out: Path) -> None:
    """Each method's configuration (before the grid and the scenario resolve it)."""
    from warnsim.methods import method_name

    cdir = out / "configs"
    cdir.mkdir(exist_ok=True)
    for method in exp.methods:
        over = dict(exp.fixed)
        over.update(dict(dict(exp.method_set).get(method, ())))
        cfg_over, _ = split_overrides(over)
        try:
            text = dump_yaml(load_config(exp.config, cfg_over))
        except ConfigError as exc:
            text = f"# not loadable: {exc}\n"
        _write_atomic(cdir / f"{method_name(method, Path(exp.path).parent)}.yaml", text)


def run_cli(path: str, out: str, workers: int | None, executor: str, scheduler: str | None,
            seeds: int | None, resume: bool, steps: bool, connect_timeout: float = 10.0,
            sumo_output: Sequence[str] = (), sumo_output_replicates: int = 1,
            backend: str = "libsumo", episode_timeout: float | None = None) -> int:
    from warnsim.methods import METHODS

    exp = load_experiment(path, seeds, METHODS, timeout=episode_timeout)
    res = sweep(exp, out, workers=workers, executor=executor, scheduler=scheduler,
                resume=resume, steps=steps, connect_timeout=connect_timeout,
                sumo_output=sumo_output, sumo_output_replicates=sumo_output_replicates,
                backend=backend, episode_timeout=episode_timeout)
    print(f"sweep {exp.name}: {res['written']} of {res['episodes']} episodes in "
          f"{Path(out) / 'episodes.csv'}, {res['failed']} failed"
          + (" (interrupted: run again with --resume)" if res["interrupted"] else ""))
    if res["interrupted"]:
        return 130
    return 1 if res["failed"] else 0


__all__ = ["EpisodeTimeout", "SweepLock", "episode_deadline", "merge", "run_chunk", "run_cli",
           "sweep"]
