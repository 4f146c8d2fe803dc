"""Automatic emergency braking: the take-over as a controller, not as the driver's reflex.

Once a take-over is issued (``takeover.model: aeb``), the system brakes the ego as hard as the
situation needs -- the deceleration that stops the closing within the gap left minus a stop
margin, plus a margin -- up to the vehicle's limit, with a jerk limit on the way there and
back; it hands back to the (then attentive, SAFE) driver when the ego no longer closes on the
vehicle in its path and its time headway is at least ``release_thw`` (or the path is free, or
the ego has stopped). One compiled law (:func:`aeb_accel_of`; :func:`aeb_accel` takes its
numbers as the parameter vector) serves both the ground truth (:mod:`warnsim.driver`) and
the searcher's kernel, so the planner predicts the AEB exactly.

Its numbers (``takeover.*`` in the configuration): the limit is the vehicle's emergency
deceleration (9 m/s^2, SUMO's and MovSim's); the jerk limit 12.65 m/s^3 is the braking
build-up of UN Regulation No. 157's reference driver as coded in ec-jrc/JRC-FSM (production
AEB systems ramp faster, so this is on the cautious side); the stop margin (2 m) is the
IDM's jam distance s0; the deceleration margin (1 m/s^2) and the 1 s release headway are
ours (assumed).
"""

from __future__ import annotations

import math

import numpy as np

from warnsim._jit import njit
from warnsim.config import TakeoverParams

AEB_PARAMS = TakeoverParams.VECTOR_FIELDS
"""The order of the AEB parameter vector the kernels take (``TakeoverParams.vector``)."""
RELEASE_THW = AEB_PARAMS.index("release_thw")


@njit
def aeb_released(v: float, gap: float, v_lead: float, release_thw: float) -> bool:
    """Whether the AEB hands back now: the path is free, or the ego has stopped, or it no
    longer closes and keeps a time headway of at least ``release_thw``."""
    if not math.isfinite(gap) or v <= 0.0:
        return True
    return v - v_lead <= 0.0 and gap >= release_thw * v


@njit
def aeb_accel(a_prev: float, v: float, gap: float, v_lead: float, a_lead: float,
              p: np.ndarray) -> float:
    """The AEB's acceleration for the coming step (m/s^2, <= 0), jerk-limited from
    ``a_prev`` (before the vehicle-limit and speed-floor clipping every action gets), with
    the parameters ``p`` (:func:`aeb_accel_of`'s, in the take-over's vector order)."""
    return aeb_accel_of(a_prev, v, gap, v_lead, a_lead, (p[0], p[1], p[2], p[3], p[5]))


@njit
def aeb_accel_of(a_prev: float, v: float, gap: float, v_lead: float, a_lead: float,
                 numbers: tuple[float, float, float, float, float]) -> float:
    """:func:`aeb_accel` with its parameters as the numbers ``(decel_max, jerk_max, margin,
    decel_margin, dt)`` (a kernel's branch step calls it with its parameter row's, taking no
    array: no reference to count).

    What the situation needs: the deceleration that ends the closing within the gap left
    (``gap - margin``) if the vehicle ahead keeps its speed, or -- when it decelerates
    (``a_lead`` < 0, its acceleration over the last step) -- that stops the ego within the gap
    left plus the distance the vehicle ahead needs to stop; the larger of the two, plus
    ``decel_margin``, at most ``decel_max``; jerk-limited (``jerk_max``, over the step
    ``dt``)."""
    decel_max, jerk_max, margin, decel_margin, dt = numbers
    closing = v - v_lead
    need = 0.0
    if math.isfinite(gap):
        room = max(gap - margin, 0.1)
        if closing > 0.0:
            need = closing * closing / (2.0 * room)
        if a_lead < 0.0 and v > 0.0:
            need = max(need, v * v / (2.0 * (room + v_lead * v_lead / (-2.0 * a_lead))))
    target = -min(decel_max, need + decel_margin) if need > 0.0 else 0.0
    step = jerk_max * dt
    return min(max(target, a_prev - step), a_prev + step)


def braking_distance(dv: float, decel: float, jerk: float) -> float:
    """Distance (m) a speed difference ``dv`` (m/s) takes to end when braking starts now and
    builds up at ``jerk`` (m/s^3) to ``decel`` (m/s^2), then holds it: ``dv^2 / (2 decel) +
    dv tau / 2 - decel tau^2 / 24`` with ``tau = decel / jerk``, or, when ``dv`` ends within
    the build-up (``dv <= decel tau / 2``), ``dv t - jerk t^3 / 6`` at ``t = sqrt(2 dv /
    jerk)``."""
    if dv <= 0.0:
        return 0.0
    tau = decel / jerk
    if dv <= 0.5 * decel * tau:
        t = math.sqrt(2.0 * dv / jerk)
        return dv * t - jerk * t ** 3 / 6.0
    return dv * dv / (2.0 * decel) + 0.5 * dv * tau - decel * tau * tau / 24.0


def aeb_triggers(v: float, gap: float, v_lead: float, a_lead: float, p: np.ndarray,
                 trigger_margin: float, min_speed: float = 0.0) -> bool:
    """Whether the independent AEB layer fires now (``aeb.independent``): when the distance
    the braking needs -- at the AEB's deceleration limit after its jerk-limited build-up
    (:func:`braking_distance`), plus a margin of ``trigger_margin`` s -- reaches the gap left
    (``gap - margin``). The braking needs the larger of two distances: ending
    the closing if the vehicle ahead keeps its speed (plus ``trigger_margin`` s of the
    closing), and, when it decelerates (``a_lead < 0``), stopping within the gap plus the
    distance it needs to stop (plus ``trigger_margin`` s of the ego's speed) -- the two cases of
    :func:`aeb_accel`. With no vehicle ahead, or none closing and none braking, it does not
    fire, nor below ``min_speed`` (m/s). ``p`` is the AEB's parameter vector
    (:data:`AEB_PARAMS`)."""
    if not math.isfinite(gap) or v <= 0.0 or v < min_speed:
        return False
    decel, jerk, margin = float(p[0]), float(p[1]), float(p[2])
    closing = v - v_lead
    need = braking_distance(closing, decel, jerk) + max(closing, 0.0) * trigger_margin
    if a_lead < 0.0 and v_lead > 0.0:
        lead_stop = v_lead * v_lead / (-2.0 * a_lead)
        need = max(need, braking_distance(v, decel, jerk) + v * trigger_margin - lead_stop)
    return need > 0.0 and gap - margin <= need


__all__ = ["AEB_PARAMS", "RELEASE_THW", "aeb_accel", "aeb_accel_of", "aeb_released",
           "aeb_triggers", "braking_distance"]
