"""Surrogate safety and comfort measures over a trajectory. Pure numpy.

All take per-step arrays of the same length: the ego's speed ``v`` (m/s), the bumper gap to
the vehicle in its path ``gap`` (m, ``inf`` when free) and that vehicle's speed ``v_lead``
(m/s, ignored when free); accelerations ``a`` are those applied over each step (m/s^2).
"""

from __future__ import annotations

import numpy as np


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
    ``max_decel`` (magnitude, 0 if it never brakes) and ``max_jerk`` (magnitude)."""
    j = jerk(a, dt)
    return {
        "min_gap": float(np.min(gap)) if len(gap) else np.inf,
        "min_ttc": float(np.min(ttc(gap, v, v_lead))) if len(gap) else np.inf,
        "min_thw": float(np.min(time_headway(gap, v))) if len(gap) else np.inf,
        "max_drac": float(np.max(drac(gap, v, v_lead))) if len(gap) else 0.0,
        "max_decel": float(max(0.0, -np.min(a))) if len(a) else 0.0,
        "max_jerk": float(np.max(np.abs(j))) if len(j) else 0.0,
    }
