"""Optional compilation of the searcher's kernels with numba.

Set ``WARNSIM_NO_JIT=1`` to run the very same kernels as plain Python (slow, for debugging
and for checking that compilation changes nothing). Compiled kernels are cached on disk
(``cache=True``), so worker processes of a sweep load them instead of compiling again.

Every function decorated with :func:`njit` is recorded in :data:`COMPILED` (compiled or
not), so that a test can hold every compiled boundary to its interface rules
(``tests/test_kernel_interfaces.py``).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

_numba_njit: Any  # numba.njit, typed loosely: ``_nrt`` is an option numba's signature leaves out
try:  # pragma: no cover - exercised by whichever environment runs
    from numba import njit as _numba_njit
except ImportError:  # pragma: no cover
    _numba_njit = None

JIT_ENABLED = _numba_njit is not None and os.environ.get("WARNSIM_NO_JIT", "") != "1"

COMPILED: dict[str, Callable[..., Any]] = {}
"""Every :func:`njit` function by ``module.qualname``: its plain Python function (the
dispatcher's ``py_func`` when compiled), whose signature is the compiled one's."""


def njit(fn: Callable[..., Any] | None = None, *, helper: bool = False) -> Any:
    """``numba.njit(cache=True)`` when available and enabled, else the function itself.

    ``helper=True`` (as ``@njit(helper=True)``) compiles a function that takes arrays but
    allocates none without numba's reference counting (``_nrt=False``): otherwise every call
    increments and decrements a count per array argument, atomic operations that cost
    several times the arithmetic of a search step (measured: a simulation step of a branch
    65 ns with them, 16 ns without). A helper must not create arrays (numba refuses to
    compile one that does). No floating-point result changes."""
    def wrap(f: Callable[..., Any]) -> Callable[..., Any]:
        COMPILED[f"{f.__module__}.{f.__qualname__}"] = f
        if JIT_ENABLED:
            return _numba_njit(cache=True, _nrt=not helper)(f)
        return f

    return wrap if fn is None else wrap(fn)
