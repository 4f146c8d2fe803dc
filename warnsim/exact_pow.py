"""The C library's ``pow(x, 4.0)`` (the IDM's ``(v / v0) ** delta`` at ``delta = 4``), bit for
bit, mostly without calling it.

``pow`` is the dearest operation of the searcher's simulation step (measured: about a third
of a decision's tree). For ``y = 4`` the exact ``x^4`` is cheap: ``x * x`` is exactly
``h + l`` with ``l = fma(x, x, -h)``, and ``(h + l)^2`` likewise, so :func:`pow4` has the
exact value ``T`` of ``x^4`` to about ``2^-100`` relative, and its rounding ``r``.

The C library's ``pow`` is glibc's: since 2.28 Arm's optimized-routines ``pow``
(``math/pow.c``), whose error analysis bounds its result to ``ulperr_exp + |y ln x| *
relerr_log * 2^53`` ULP from the exact power, ``ulperr_exp`` 0.509 ULP (0.511 without FMA)
and ``relerr_log`` 1.3 * 2^-68 (1.5 * 2^-68 without FMA): at most 0.513 ULP where
``|4 ln x| <= 28`` (``2^-10 <= x <= 16``), at most 0.54 everywhere; before 2.28 glibc's
``pow`` was correctly rounded. Whenever ``T`` lies within ``c`` ULP of ``r``, every double
other than ``r`` is more than ``1 - c`` ULP from ``T`` (unless ``r`` is a power of two, whose
neighbour below is half an ULP from it: those call ``pow``), so a ``pow`` within ``1 - c``
ULP returns ``r``: :func:`pow4` returns ``r`` for ``c`` = 0.47 in that range (``pow`` within
0.53 ULP), 0.4 elsewhere (within 0.6), and calls ``pow`` otherwise (about one power in
sixteen, one in five outside the range). ``tests/test_exact_pow.py`` holds the two equal on
millions of arguments, halfway cases' neighbourhoods included.

Arguments outside ``(1e-60, 1e60)`` (zero, subnormal powers, infinities, NaN) and exponents
other than 4 go to ``pow`` as they are. With another C library than glibc, and without
compilation (``WARNSIM_NO_JIT``), the same function is plain ``x ** y``.
"""

from __future__ import annotations

import platform
from typing import Any

from warnsim import _jit
from warnsim._jit import njit


def _fma_intrinsic() -> Any:
    """numba's intrinsic for LLVM's ``llvm.fma.f64``: ``x * y + z`` rounded once (the CPU's
    FMA instruction, or the C library's exact ``fma`` where the CPU has none)."""
    from llvmlite import ir
    from numba.core import types
    from numba.extending import intrinsic

    @intrinsic
    def fma(typingctx: Any, x: Any, y: Any, z: Any) -> Any:
        sig = types.float64(types.float64, types.float64, types.float64)

        def codegen(context: Any, builder: Any, signature: Any, values: Any) -> Any:
            f64 = ir.DoubleType()
            fn = builder.module.declare_intrinsic("llvm.fma", [f64],
                                                  ir.FunctionType(f64, [f64, f64, f64]))
            return builder.call(fn, list(values))

        return sig, codegen

    return fma


def _cast_intrinsic(to_int: bool) -> Any:
    """numba's intrinsic reading a float64's bits as an int64 (``to_int``) or the reverse
    (LLVM's ``bitcast``: no conversion)."""
    from llvmlite import ir
    from numba.core import types
    from numba.extending import intrinsic

    @intrinsic
    def cast(typingctx: Any, x: Any) -> Any:
        sig = types.int64(types.float64) if to_int else types.float64(types.int64)

        def codegen(context: Any, builder: Any, signature: Any, values: Any) -> Any:
            return builder.bitcast(values[0], ir.IntType(64) if to_int else ir.DoubleType())

        return sig, codegen

    return cast


_EXPONENT = 0x7FF0000000000000
"""A float64's exponent bits."""
_MANTISSA = 0x000FFFFFFFFFFFFF
"""Its mantissa's."""


_GLIBC = platform.libc_ver()[0] == "glibc"
"""Whether the C library is glibc, whose ``pow``'s error bound the shortcut rests on."""


if _jit.JIT_ENABLED and _GLIBC:
    _fma = _fma_intrinsic()
    _bits = _cast_intrinsic(True)
    _float = _cast_intrinsic(False)

    @njit(helper=True)
    def shortcut(x: float) -> tuple[float, bool]:
        """(``x^4`` rounded, whether ``pow(x, 4.0)`` is certain to be it) for ``x`` in
        ``(1e-60, 1e60)`` (the module's docstring)."""
        h = x * x
        lo = _fma(x, x, -h)  # x^2 = h + lo exactly
        p = h * h
        e = _fma(h, h, -p)  # h^2 = p + e exactly
        t = e + (2.0 * h * lo + lo * lo)  # x^4 = p + t, to ~2^-100 relative
        r = p + t
        d = (p - r) + t  # x^4 - r (p - r is exact: r is within a few ULP of p)
        b = _bits(r)
        if not b & _MANTISSA:  # a power of two: a neighbour is half an ULP off
            return r, False
        ulp = _float((b & _EXPONENT) - (52 << 52))  # r is normal here
        # how far from r's rounding boundaries pow's result is certain to be r: 0.47 ULP
        # where |4 ln x| <= 28, 0.4 elsewhere
        return r, abs(d) <= (0.47 if 2.0 ** -10 <= x <= 16.0 else 0.4) * ulp

    @njit(helper=True)
    def pow4(x: float, y: float) -> float:
        """``x ** y`` as the C library's ``pow`` gives it (see the module's docstring)."""
        if y != 4.0 or not (x > 1e-60 and x < 1e60):
            return x ** y
        r, certain = shortcut(x)
        return r if certain else x ** y
elif _jit.JIT_ENABLED:  # pragma: no cover - another C library: its own pow throughout
    @njit(helper=True)
    def pow4(x: float, y: float) -> float:
        """``x ** y`` (the C library's ``pow``: not glibc, whose error bound the shortcut
        needs)."""
        return x ** y
else:  # pragma: no cover - the plain-Python kernels
    def pow4(x: float, y: float) -> float:
        """``x ** y`` (without compilation: Python's, the C library's ``pow``)."""
        return x ** y
