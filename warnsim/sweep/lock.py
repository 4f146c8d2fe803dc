"""One sweep at a time writes a directory: an exclusive ``flock`` on ``OUT/.sweep.lock``
(:class:`SweepLock`), released by the kernel when its process dies."""

from __future__ import annotations

import contextlib
import os
import time
from pathlib import Path

from warnsim.config import ConfigError

LOCK = ".sweep.lock"
LOCK_FDS: set[int] = set()
"""The descriptors of the locks this process holds. A forked pool worker closes its
copies (:func:`init_worker`): an ``flock`` is held as long as any copy is open, and a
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
        LOCK_FDS.add(fd)

    def release(self) -> None:
        if self.fd is None:
            return
        with contextlib.suppress(FileNotFoundError):
            self.path.unlink()  # before the unlock: a later sweep makes a new file
        LOCK_FDS.discard(self.fd)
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
