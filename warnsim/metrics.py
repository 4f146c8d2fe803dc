"""Surrogate safety and comfort measures over a trajectory. Pure numpy.

All take per-step arrays of the same length: the ego's speed ``v`` (m/s), the bumper gap to
the vehicle in its path ``gap`` (m, ``inf`` when free) and that vehicle's speed ``v_lead``
(m/s, ignored when free); accelerations ``a`` are those applied over each step (m/s^2).
"""

from __future__ import annotations

import math

import numpy as np

from warnsim._jit import njit


def ttc(gap: np.ndarray, v: np.ndarray, v_lead: np.ndarray) -> np.ndarray:
    """Time to collision (s): gap over closing speed; ``inf`` when not closing or free."""
    gap, v, v_lead = (np.asarray(x, dtype=float) for x in (gap, v, v_lead))
    closing = v - np.where(np.isfinite(gap), v_lead, v)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where((closing > 0) & np.isfinite(gap), np.maximum(gap, 0.0) / closing, np.inf)
    return out


def time_headway(gap: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Time headway (s): gap over the ego's speed; ``inf`` when free or standing."""
    gap, v = np.asarray(gap, dtype=float), np.asarray(v, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where((v > 0) & np.isfinite(gap), np.maximum(gap, 0.0) / v, np.inf)


def drac(gap: np.ndarray, v: np.ndarray, v_lead: np.ndarray) -> np.ndarray:
    """Deceleration rate to avoid a crash (m/s^2): ``(v - v_lead)^2 / (2 gap)`` when closing,
    0 otherwise; ``inf`` at contact while closing."""
    gap, v, v_lead = (np.asarray(x, dtype=float) for x in (gap, v, v_lead))
    closing = v - np.where(np.isfinite(gap), v_lead, v)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(gap > 0, closing**2 / (2.0 * gap), np.inf)
    return np.where((closing > 0) & np.isfinite(gap), out, 0.0)


def jerk(a: np.ndarray, dt: float) -> np.ndarray:
    """Jerk (m/s^3) between consecutive steps; one element fewer than ``a``."""
    return np.diff(np.asarray(a, dtype=float)) / dt


def episode_measures(gap: np.ndarray, v: np.ndarray, v_lead: np.ndarray, a: np.ndarray,
                     dt: float) -> dict[str, float]:
    """The per-episode columns: ``min_gap``, ``min_ttc``, ``min_thw``, ``max_drac``,
    ``max_decel`` (magnitude, 0 if it never brakes) and ``max_jerk`` (magnitude).

    In one compiled pass (:func:`_measures`: every episode ends with it) but ``min_gap``
    (``np.min``: the others' ties are all ``0.0``, a gap's may be signed zeros), the same
    floats as :func:`episode_measures_reference`, this module's numpy (tested)."""
    gap, v, v_lead, a = (np.ascontiguousarray(x, dtype=float) for x in (gap, v, v_lead, a))
    if len(v) != len(gap) or len(v_lead) != len(gap):
        raise ValueError("gap, v and v_lead must have one length")
    out = dict(zip(MEASURES, _measures(gap, v, v_lead, a, float(dt)), strict=True))
    if len(gap):  # numpy's own minimum: its unrolled reduction picks its own of -0.0 and 0.0
        out["min_gap"] = float(np.min(gap))
    return out


MEASURES = ("min_gap", "min_ttc", "min_thw", "max_drac", "max_decel", "max_jerk")
"""The columns of :func:`episode_measures`, in order."""


def episode_measures_reference(gap: np.ndarray, v: np.ndarray, v_lead: np.ndarray,
                               a: np.ndarray, dt: float) -> dict[str, float]:
    """:func:`episode_measures` in numpy (its reference)."""
    j = jerk(a, dt)
    return {
        "min_gap": float(np.min(gap)) if len(gap) else np.inf,
        "min_ttc": float(np.min(ttc(gap, v, v_lead))) if len(gap) else np.inf,
        "min_thw": float(np.min(time_headway(gap, v))) if len(gap) else np.inf,
        "max_drac": float(np.max(drac(gap, v, v_lead))) if len(gap) else 0.0,
        "max_decel": float(max(0.0, -np.min(a))) if len(a) else 0.0,
        "max_jerk": float(np.max(np.abs(j))) if len(j) else 0.0,
    }


@njit
def _lowest(x: float, y: float) -> float:
    """``np.minimum(x, y)``: a NaN wins, ``y`` on a tie (``-0.0`` against ``0.0``)."""
    if math.isnan(x) or math.isnan(y):
        return math.nan
    return x if x < y else y


@njit
def _highest(x: float, y: float) -> float:
    """``np.maximum(x, y)``: a NaN wins, ``y`` on a tie."""
    if math.isnan(x) or math.isnan(y):
        return math.nan
    return x if x > y else y


@njit
def _measures(gap: np.ndarray, v: np.ndarray, v_lead: np.ndarray, a: np.ndarray, dt: float
              ) -> tuple[float, float, float, float, float, float]:
    """:func:`episode_measures_reference`'s six numbers: :func:`ttc`, :func:`time_headway`,
    :func:`drac` and :func:`jerk` element by element, with numpy's reductions (a NaN
    propagates through ``min`` and ``max``)."""
    n = gap.shape[0]
    min_gap, min_ttc, min_thw, max_drac = math.inf, math.inf, math.inf, 0.0
    for i in range(n):
        g, vi = gap[i], v[i]
        finite = math.isfinite(g)
        closing = vi - (v_lead[i] if finite else vi)
        pos = _highest(g, 0.0)
        t = pos / closing if closing > 0 and finite else math.inf
        h = pos / vi if vi > 0 and finite else math.inf
        d = (closing * closing / (2.0 * g) if g > 0 else math.inf) \
            if closing > 0 and finite else 0.0
        if i == 0:
            min_gap, min_ttc, min_thw, max_drac = g, t, h, d
        else:
            min_gap = _lowest(min_gap, g)
            min_ttc = _lowest(min_ttc, t)
            min_thw = _lowest(min_thw, h)
            max_drac = _highest(max_drac, d)
    max_decel = 0.0
    if a.shape[0]:
        lo = a[0]
        for i in range(1, a.shape[0]):
            lo = _lowest(lo, a[i])
        neg = -lo
        max_decel = neg if neg > 0.0 else 0.0  # Python's max(0.0, -min): 0.0 unless greater
    max_jerk = 0.0
    for i in range(a.shape[0] - 1):
        j = abs((a[i + 1] - a[i]) / dt)
        max_jerk = j if i == 0 else _highest(max_jerk, j)
    return min_gap, min_ttc, min_thw, max_drac, max_decel, max_jerk
