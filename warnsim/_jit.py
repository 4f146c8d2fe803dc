"""Optional compilation of the searcher's kernels with numba.

Set ``WARNSIM_NO_JIT=1`` to run the very same kernels as plain Python (slow, for debugging
and for checking that compilation changes nothing). Compiled kernels are cached on disk
(``cache=True``), so worker processes of a sweep load them instead of compiling again.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

try:  # pragma: no cover - exercised by whichever environment runs
    import numba as _numba
except ImportError:  # pragma: no cover
    _numba = None

JIT_ENABLED = _numba is not None and os.environ.get("WARNSIM_NO_JIT", "") != "1"


def njit(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``numba.njit(cache=True)`` when available and enabled, else the function itself."""
    if JIT_ENABLED:
        return _numba.njit(cache=True)(fn)  # type: ignore[union-attr]
    return fn
