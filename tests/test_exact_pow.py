"""warnsim.exact_pow.pow4 against the C library's pow: the same bits on every argument, its
shortcut taken and its fall-back taken."""

from __future__ import annotations

import math

import numpy as np
import pytest

from warnsim import _jit
from warnsim.exact_pow import pow4

pytestmark = pytest.mark.skipif(not _jit.JIT_ENABLED, reason="pow4 is plain ** uncompiled")


def _compiled_pairs() -> object:
    from numba import njit

    @njit(cache=False)
    def pairs(xs: np.ndarray, y: float) -> int:
        """How many of pow4(x, y) differ from x ** y (numba's: the C library's pow)."""
        bad = 0
        for x in xs:
            a = pow4(x, y)
            b = x ** y
            if not (a == b or (math.isnan(a) and math.isnan(b))):
                bad += 1
        return bad

    return pairs


def test_pow4_is_the_c_librarys_pow_bit_for_bit() -> None:
    pairs = _compiled_pairs()
    rng = np.random.default_rng(7)
    for lo, hi in ((0.0, 1.5), (0.0, 1e-3), (0.95, 1.05), (1.0, 1e5), (1e-59, 1e-55)):
        assert pairs(rng.uniform(lo, hi, 2_000_000), 4.0) == 0, (lo, hi)
    # few mantissa bits (exact powers, and their neighbours: halfway cases of x^4 sit there)
    few = np.array([k / 2.0 ** m for m in range(1, 40) for k in range(1, 600)])
    for xs in (few, np.nextafter(few, 2.0), np.nextafter(few, -1.0)):
        assert pairs(xs, 4.0) == 0
    specials = np.array([0.0, -0.0, -1.5, 1e-70, 1e70, math.inf, -math.inf, math.nan, 1.0])
    assert pairs(specials, 4.0) == 0
    for y in (2.0, 3.5, 4.000000000000001, -4.0):  # other exponents: pow itself
        assert pairs(rng.uniform(0.0, 2.0, 10_000), y) == 0


def test_both_of_pow4s_ways_are_taken() -> None:
    """The shortcut (the exact x^4 certain to be pow's) and the call of pow (the rest), as
    pow4 takes them (its helper, ``shortcut``): a test of equality above that only ever took
    one of them would test half."""
    from numba import njit

    from warnsim.exact_pow import _GLIBC, shortcut

    if not _GLIBC:
        pytest.skip("pow4 is plain ** on another C library")

    @njit(cache=False)
    def shortcut_share(xs: np.ndarray) -> float:
        n = 0
        for x in xs:
            n += shortcut(x)[1]
        return n / xs.shape[0]

    rng = np.random.default_rng(3)
    share = shortcut_share(rng.uniform(0.0, 1.5, 200_000))
    assert 0.85 < share < 0.97, share  # 0.94 expected: |d| is about uniform in 0.5 ULP
    outside = shortcut_share(rng.uniform(20.0, 1e4, 200_000))
    assert 0.7 < outside < 0.9, outside
    powers = np.array([2.0 ** -k for k in range(1, 30)])  # x^4 a power of two: pow
    assert shortcut_share(powers) == 0.0
