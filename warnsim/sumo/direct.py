"""The scene read straight from libsumo's C++ API: one call a step, no subscriptions.

Reading an episode's six vehicles through subscriptions cost more than SUMO's own step
(measured in one process, hard_brake's six vehicles, 80 steps: a step 8.0 us alone,
13.9 us with the seven variables subscribed for each vehicle, and 9 us more to convert the
results into Python dictionaries). The subscriptions' values come from libsumo's getters
(``libsumo::Vehicle::getSpeed`` and its kind), which Python's libsumo wraps with SWIG in the
``_libsumo.so`` it imports. ``_direct.cpp`` calls those same getters of that same loaded
library: one C call sets the ego's speed, steps SUMO and writes every vehicle into arrays,
for 12.3 us a step against 10.7 us for the ego's ``setSpeed`` and the step alone.

The values are the subscriptions' own: the same functions of the same simulation (tested,
step by step against a subscription read, and by the committed runs, byte for byte). The
route frame's sums (``offsets[edge] + lane position``, ``centre + lateral position``) are
the Python read's single IEEE additions, compiled with ``-ffp-contract=off``.

The library is compiled on first use with the machine's C++ compiler (``$CXX``, ``c++`` or
``g++``) into a cache (``$WARNSIM_CACHE_DIR``, else the package's ``__pycache__``, else
``~/.cache/warnsim``), keyed by the source, the libsumo build and the compiler. Without a
compiler, or with a libsumo whose functions are not found, the episode reads the scene
through subscriptions as before (the same values, slower): :func:`status` says which, and
``WARNSIM_SCENE_READ=subscriptions`` asks for them.
"""

from __future__ import annotations

import contextlib
import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np

SOURCE = Path(__file__).with_name("_direct.cpp")
FLAGS = ("-O2", "-std=c++17", "-shared", "-fPIC", "-ffp-contract=off")
"""The compiler's flags (part of the cache key)."""
READS = ("direct", "subscriptions")
"""What ``WARNSIM_SCENE_READ`` may ask for (unset: ``direct`` where it is available)."""
_P = ctypes.c_void_p

_lib: ctypes.CDLL | None = None
_status: str | None = None


def _libsumo_path() -> str:
    import libsumo._libsumo as native

    return str(native.__file__)


def _cache_dirs() -> list[Path]:
    env = os.environ.get("WARNSIM_CACHE_DIR")
    if env:
        return [Path(env)]
    home = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "warnsim"
    return [SOURCE.parent / "__pycache__", home]


def _compiler() -> str | None:
    for name in (os.environ.get("CXX"), "c++", "g++"):
        found = shutil.which(name) if name else None
        if found:
            return found
    return None


def _build(cxx: str, native: str) -> Path:
    """The compiled library for this source, libsumo, compiler and flags: from the cache,
    else compiled into it (atomically: parallel workers may build it at once; builds of
    other sources are left, since another checkout or environment may use them)."""
    st = os.stat(native)
    key = hashlib.sha256(b"\0".join([SOURCE.read_bytes(), native.encode(),
                                     str((st.st_size, st.st_mtime_ns)).encode(),
                                     cxx.encode(), " ".join(FLAGS).encode()])
                         ).hexdigest()[:16]
    name = f"warnsim_direct_{key}.so"
    errors = []
    for folder in _cache_dirs():
        target = folder / name
        if target.is_file():
            return target
        try:
            folder.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(suffix=".so", dir=folder)
            os.close(fd)
        except OSError as exc:
            errors.append(f"{folder}: {exc}")
            continue
        try:
            done = subprocess.run([cxx, *FLAGS, str(SOURCE), "-o", tmp, "-ldl"],
                                  capture_output=True, text=True, timeout=120)
            if done.returncode != 0:
                raise RuntimeError(f"{cxx} failed: {done.stderr.strip()[-400:]}")
            os.chmod(tmp, 0o755)  # mkstemp's 0600 would keep other users out of a shared cache
            os.replace(tmp, target)
            return target
        finally:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
    raise RuntimeError("no cache folder to build into: " + "; ".join(errors))


def _load() -> ctypes.CDLL | None:
    global _lib, _status
    if _status is not None:
        return _lib
    asked = os.environ.get("WARNSIM_SCENE_READ", "")
    if asked not in ("", *READS):
        from warnsim.config import ConfigError

        raise ConfigError("the environment", "WARNSIM_SCENE_READ",
                          f"is {asked!r}; allowed: {', '.join(READS)} (or unset)")
    if asked == "subscriptions":
        _status = "subscriptions (WARNSIM_SCENE_READ=subscriptions)"
        return None
    cxx = _compiler()
    if cxx is None:
        _status = "subscriptions (no C++ compiler: set CXX, or install g++)"
        return None
    try:
        native = _libsumo_path()
        lib = ctypes.PyDLL(str(_build(cxx, native)))  # the GIL held, as SWIG's calls do
        code = lib.ws_init(native.encode())
        if code != 0:
            raise RuntimeError("libsumo is not loaded" if code == 1 else
                               "this libsumo lacks a getter of Vehicle.h (another ABI)")
    except (OSError, RuntimeError, subprocess.SubprocessError) as exc:
        _status = f"subscriptions ({exc})"
        return None
    lib.ws_bind.argtypes = [_P, ctypes.c_int64, _P, ctypes.c_int64, _P, _P, _P]
    lib.ws_read.argtypes = [_P, _P, _P, ctypes.c_int64]
    lib.ws_read.restype = ctypes.c_int64
    lib.ws_advance.argtypes = [ctypes.c_double, _P, _P, _P, ctypes.c_int64]
    lib.ws_advance.restype = ctypes.c_int64
    lib.ws_error.restype = ctypes.c_char_p
    lib.ws_buffers.argtypes = [_P, _P, _P, ctypes.c_int64]
    lib.ws_call.argtypes = [ctypes.c_int64, ctypes.c_int64, ctypes.c_double, ctypes.c_double]
    lib.ws_call.restype = ctypes.c_int64
    _lib, _status = lib, "direct"
    return lib


def status() -> str:
    """``"direct"`` when episodes read the scene through ``_direct.cpp``, else
    ``"subscriptions (why)"``."""
    _load()
    assert _status is not None
    return _status


class DirectReader:
    """The scene's vehicles read in one C call: :attr:`out` (5 rows: s on the route frame,
    y, v, a, lateral speed; a column per vehicle, the ego first), :attr:`lane` and
    :attr:`edge` (an index into :attr:`edges`; negative: not read, see ``ws_read``).
    The buffers are overwritten by every read."""

    def __init__(self, lib: ctypes.CDLL, vids: Sequence[str], edges: Sequence[str],
                 offsets: Sequence[float], centres: Sequence[Sequence[float]]) -> None:
        n = len(vids)
        self._lib = lib
        self.edges = tuple(edges)
        self.out = np.zeros((5, n))
        self.lane = np.zeros(n, dtype=np.int64)
        self.edge = np.zeros(n, dtype=np.int64)
        self._bufs = (self.out.ctypes.data, self.lane.ctypes.data, self.edge.ctypes.data, n)
        ids = (ctypes.c_char_p * n)(*[v.encode() for v in vids])
        names = (ctypes.c_char_p * len(edges))(*[e.encode() for e in edges])
        off = np.array(offsets, dtype=float)
        flat = np.array([c for cs in centres for c in cs], dtype=float)
        starts = np.cumsum([0, *(len(cs) for cs in centres)], dtype=np.int64)
        lib.ws_bind(ids, n, names, len(edges), off.ctypes.data, flat.ctypes.data,
                    starts.ctypes.data)
        lib.ws_buffers(*self._bufs)
        self.centres = flat
        """Every edge's lane centres (m), edge ``e``'s from ``starts[e]`` (the route frame's)."""
        self.starts = starts
        self.call = int(ctypes.cast(lib.ws_call, ctypes.c_void_p).value or 0)
        """The address of ``ws_call`` (``_direct.cpp``): what the compiled loop between two
        decisions calls SUMO through (:mod:`warnsim.sumo.segment`)."""
        self._advance = lib.ws_advance
        self._read = lib.ws_read

    def read(self) -> int:
        """Read every vehicle; how many were not read."""
        return self._checked(self._read(*self._bufs))

    def advance(self, ego_speed: float) -> int:
        """Set the ego's speed, step SUMO, read: how many were not read. A speed or step SUMO
        refused raises ``libsumo.TraCIException`` with SUMO's message (SWIG would raise the
        error's own class; warnsim handles both alike: the episode fails). libsumo's Python
        step listeners and trace file are not run (warnsim uses neither)."""
        return self._checked(self._advance(ego_speed, *self._bufs))

    def error(self) -> str:
        """Why the last call SUMO refused failed (SUMO's message)."""
        return str(self._lib.ws_error().decode())

    def _checked(self, bad: int) -> int:
        if bad == -1:  # another reader was bound since: this one's buffers are too small
            raise RuntimeError("a direct read through a reader that is no longer bound: "
                               + self._lib.ws_error().decode())
        if bad < 0:
            import libsumo

            raise libsumo.TraCIException(self._lib.ws_error().decode())
        return int(bad)


_bound: tuple[tuple[object, ...], DirectReader] | None = None
"""The reader last bound (the library holds one binding at a time): the next episode of the
same vehicles on the same route frame reads through it again."""


def bound_reader() -> DirectReader | None:
    """The reader the library is bound to now (whose buffers its reads fill)."""
    return None if _bound is None else _bound[1]


def reader(vids: Sequence[str], edges: Sequence[str], offsets: Sequence[float],
           centres: Sequence[Sequence[float]]) -> DirectReader | None:
    """A :class:`DirectReader` of these vehicles on this route frame, or ``None`` when the
    direct read is not available here (:func:`status`)."""
    global _bound
    lib = _load()
    if lib is None:
        return None
    key = (lib, tuple(vids), tuple(edges), tuple(offsets), tuple(map(tuple, centres)))
    if _bound is None or _bound[0] != key:
        _bound = (key, DirectReader(lib, vids, edges, offsets, centres))
    return _bound[1]
