"""An episode's time limit (``--episode-timeout``): the exception, the deadline that raises
it in the running code, its failure message and the check of the option. Used by the sweep,
``warnsim run`` and the plug-in loader (importing none of them)."""

from __future__ import annotations

import contextlib
import math
import signal
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from warnsim.config import ConfigError


class EpisodeTimeout(BaseException):
    """An episode ran longer than its ``--episode-timeout``. A BaseException, so that a
    plug-in's ``except Exception`` does not swallow it."""


@contextlib.contextmanager
def episode_deadline(seconds: float | None) -> Iterator[None]:
    """Raise :class:`EpisodeTimeout` in the code running in this block once ``seconds`` have
    passed (``None``: never).

    In a process's main thread (a pool worker, ``--workers 1``, ``warnsim run``) a
    ``SIGALRM`` timer; in any other thread (a Dask worker runs its tasks in threads) a timer
    thread that raises it in this one asynchronously (CPython's
    ``PyThreadState_SetAsyncExc``). Either way the exception is raised when the thread next
    runs Python bytecode: a Python loop that never returns is interrupted; a blocking call
    (``time.sleep``) is interrupted in the main thread, in another thread only once it
    returns; code that never comes back to the interpreter (a loop inside a C extension or
    a compiled kernel) is not. It is raised once at most, and never after the block has
    ended."""
    if seconds is None:
        yield
    elif threading.current_thread() is threading.main_thread() and hasattr(signal,
                                                                           "setitimer"):
        with _alarm(seconds):
            yield
    else:
        with _async_raise(seconds):
            yield


@contextlib.contextmanager
def _alarm(seconds: float) -> Iterator[None]:
    armed = [True]

    def on_alarm(signum: int, frame: Any) -> None:
        if armed[0]:
            armed[0] = False
            raise EpisodeTimeout()

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        armed[0] = False
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


@contextlib.contextmanager
def _async_raise(seconds: float) -> Iterator[None]:
    import ctypes

    ident = ctypes.c_ulong(threading.get_ident())
    lock = threading.Lock()
    state = {"armed": True, "fired": False}

    def fire() -> None:
        with lock:
            if state["armed"]:
                state["armed"], state["fired"] = False, True
                ctypes.pythonapi.PyThreadState_SetAsyncExc(ident,
                                                           ctypes.py_object(EpisodeTimeout))

    timer = threading.Timer(seconds, fire)
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        with lock:
            state["armed"] = False
        timer.cancel()
        if state["fired"]:  # fired as the block ended, not raised yet: taken back
            ctypes.pythonapi.PyThreadState_SetAsyncExc(ident, None)


def timeout_message(seconds: float | None, exc: BaseException) -> str:
    """The failure message of an episode stopped by :func:`episode_deadline`: the limit and
    the innermost function it stopped in (e.g. a plug-in's ``decide``)."""
    where = ""
    tb = exc.__traceback__
    frames = []
    while tb is not None:
        frames.append(tb.tb_frame)
        tb = tb.tb_next
    frames = [f for f in frames if f.f_code.co_name not in ("on_alarm", "__exit__")
              and f.f_code.co_filename != contextlib.__file__]
    if frames:
        f = frames[-1]
        where = f" (stopped in {f.f_code.co_name}, {Path(f.f_code.co_filename).name}:" \
                f"{f.f_lineno})"
    limit = f"{seconds:g} s" if seconds is not None else "its time"
    return f"EpisodeTimeout: the episode ran longer than --episode-timeout {limit}{where}"


def check_timeout(seconds: float | None, option: str = "--episode-timeout") -> None:
    """A timeout must be a finite number of seconds > 0 (``None``: no timeout)."""
    if seconds is not None and not (isinstance(seconds, (int, float))
                                    and math.isfinite(seconds) and seconds > 0):
        raise ConfigError(option, "", f"must be a finite number of seconds > 0, got "
                          f"{seconds!r} (leave it out for no timeout)")
