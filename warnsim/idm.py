"""Intelligent Driver Model (Treiber, Hennecke & Helbing 2000), vectorised and SUMO-free."""

from __future__ import annotations

import math

import numpy as np

from warnsim._jit import njit
from warnsim.config import IdmParams
from warnsim.exact_pow import pow4

GAP_EPS_M = 0.01
"""Gaps are floored at this many metres so a contact gives a large finite braking demand."""

IDM_FIELDS = ("v0", "T", "s0", "a", "b", "delta")
"""The IDM's numbers as the compiled forms take them, one plain tuple in this order: desired
speed v0 (m/s), time headway T (s), jam distance s0 (m), maximum acceleration a and
comfortable deceleration b (m/s^2), exponent delta (a plain tuple, not a named one: numba's
dispatcher encodes a named tuple's names on every call from Python)."""

IdmCoeffs = tuple[float, float, float, float, float, float]
"""The type of :data:`IDM_FIELDS`' tuple."""


def idm_coeffs(p: IdmParams, v0: float) -> IdmCoeffs:
    """``p``'s numbers with the desired speed ``v0`` (m/s), in :data:`IDM_FIELDS` order."""
    return (float(v0), p.T, p.s0, p.a, p.b, p.delta)


def idm_accel(v: np.ndarray | float, v_lead: np.ndarray | float, gap: np.ndarray | float,
              p: IdmParams, v0: float | None = None) -> np.ndarray:
    """IDM acceleration (m/s^2) of a follower at speed ``v`` behind a leader.

    ``gap`` is the bumper-to-bumper distance in metres (``np.inf`` for a free road, in which
    case ``v_lead`` is ignored); ``v0`` overrides ``p.v0`` (which may be ``None`` in a
    configuration that defers it to the desired speed). Shapes broadcast; the result is not
    clipped to any vehicle limit.
    """
    v0 = p.v0 if v0 is None else v0
    if v0 is None:
        raise ValueError("IDM v0 is not resolved: pass v0 or set idm.v0")
    v = np.asarray(v, dtype=float)
    gap = np.asarray(gap, dtype=float)
    free = 1.0 - (v / v0) ** p.delta
    dv = v - np.asarray(v_lead, dtype=float)
    with np.errstate(invalid="ignore"):
        s_star = p.s0 + np.maximum(0.0, v * p.T + v * dv / (2.0 * np.sqrt(p.a * p.b)))
        interaction = np.where(np.isinf(gap), 0.0,
                               (s_star / np.maximum(gap, GAP_EPS_M)) ** 2)
    return p.a * (free - interaction)


@njit
def idm_scalar(v: float, v_lead: float, gap: float, c: IdmCoeffs) -> float:
    """:func:`idm_accel` for one vehicle in plain floats (``c``: :data:`IDM_FIELDS`);
    compiled, and shared by the closed loop and the searcher's kernels (an infinite ``gap``
    is a free road)."""
    v0, T, s0, a, b, delta = c
    free = 1.0 - pow4(v / v0, delta)  # (v / v0) ** delta: the C library's pow's bits
    if math.isinf(gap):
        return a * free
    s_star = s0 + max(0.0, v * T + v * (v - v_lead) / (2.0 * math.sqrt(a * b)))
    return a * (free - (s_star / max(gap, GAP_EPS_M)) ** 2)


def idm_accel_scalar(v: float, v_lead: float, gap: float, p: IdmParams, v0: float) -> float:
    """:func:`idm_accel` for one vehicle in plain floats (no numpy overhead per call)."""
    return idm_scalar(float(v), float(v_lead), float(gap), idm_coeffs(p, v0))


@njit
def cah_scalar(v: float, v_lead: float, gap: float, a_lead: float, a: float) -> float:
    """Constant-acceleration heuristic (Kesting, Treiber & Helbing 2010, section 2): the
    acceleration that just avoids a collision if the leader keeps its acceleration
    ``a_lead`` (limited to the follower's ``a``) and neither reacts to the other;
    ``gap`` is the bumper gap (m, > 0; an infinite gap is a free road: ``inf``)."""
    if math.isinf(gap):
        return math.inf
    s = max(gap, GAP_EPS_M)
    al = min(a_lead, a)
    denom = v_lead * v_lead - 2.0 * s * al
    if v_lead * (v - v_lead) <= -2.0 * s * al and denom > 0.0:
        return v * v * al / denom
    dv = max(v - v_lead, 0.0)
    return al - dv * dv / (2.0 * s)


@njit
def idm_cah_scalar(v: float, v_lead: float, gap: float, a_lead: float, c: IdmCoeffs,
                   coolness: float) -> float:
    """The IDM blended with the CAH, the "ACC model" of Kesting, Treiber & Helbing 2010
    (section 2): the IDM where it asks for no more braking than the CAH; otherwise
    ``(1 - c) a_IDM + c (a_CAH + b tanh((a_IDM - a_CAH) / b))``, so a suddenly short gap
    that the leader's speed and acceleration make harmless (a cut-in at the same speed)
    costs about ``b``, not the IDM's emergency braking. ``coolness`` is c (0.99 in the
    paper; 0 gives the IDM); ``c``: :data:`IDM_FIELDS`."""
    a_idm = idm_scalar(v, v_lead, gap, c)
    if math.isinf(gap):
        return a_idm
    a, b = c[3], c[4]
    a_cah = cah_scalar(v, v_lead, gap, a_lead, a)
    if a_idm >= a_cah:
        return a_idm
    return (1.0 - coolness) * a_idm + coolness * (a_cah + b * math.tanh((a_idm - a_cah) / b))
