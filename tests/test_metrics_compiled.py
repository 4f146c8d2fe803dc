"""warnsim.metrics.episode_measures (one compiled pass) against its numpy reference, on random
arrays with infinities, NaN and signed zeros: the same six floats, bit for bit."""

from __future__ import annotations

import math

import numpy as np

from warnsim import metrics


def _same(x: float, y: float) -> bool:
    return (math.isnan(x) and math.isnan(y)) or (x == y and math.copysign(1, x)
                                                  == math.copysign(1, y))


def test_episode_measures_are_the_references_bit_for_bit() -> None:
    rng = np.random.default_rng(11)
    specials = np.array([np.inf, -np.inf, np.nan, 0.0, -0.0])
    checked = 0
    for _ in range(4000):
        n = int(rng.integers(0, 200))
        gap, v, v_lead = rng.normal(5, 6, n), rng.normal(5, 4, n), rng.normal(5, 4, n)
        a = rng.normal(0, 3, int(rng.integers(0, 200)))
        for arr in (gap, v, v_lead, a):
            if len(arr) and rng.random() < 0.4:  # several specials, signed zeros mixed
                at = rng.integers(len(arr), size=int(rng.integers(1, 12)))
                arr[at] = specials[rng.integers(len(specials), size=len(at))]
        if rng.random() < 0.3:
            v = np.abs(v)
        if rng.random() < 0.25 and n:  # no gap below zero, zeros of both signs: the minimum
            gap = np.abs(gap)  # is a zero, which numpy's reduction picks
            gap[rng.integers(n, size=int(rng.integers(1, 12)))] = 0.0
            gap[rng.integers(n, size=int(rng.integers(1, 12)))] = -0.0
        with np.errstate(all="ignore"):
            ref = metrics.episode_measures_reference(gap, v, v_lead, a, 0.1)
        got = metrics.episode_measures(gap, v, v_lead, a, 0.1)
        assert list(got) == list(ref)
        for k in ref:
            assert _same(got[k], ref[k]), (k, got[k], ref[k], gap, v, v_lead, a)
            checked += 1
    assert checked == 4000 * 6


def test_episode_measures_refuse_arrays_of_different_lengths() -> None:
    try:
        metrics.episode_measures(np.ones(3), np.ones(2), np.ones(3), np.ones(3), 0.1)
    except ValueError as exc:
        assert "one length" in str(exc)
    else:
        raise AssertionError("no error")
