"""The ``oracle`` predictor's trajectories in one compiled call.

A compiled mirror of :class:`warnsim.script.ScriptRunner` (the scripted vehicles) and of the
in-lane IDM of the background vehicles, step by step as
:meth:`warnsim.planner.prediction.Oracle` defines them: the same operations in the same
order, Python's ``min``/``max`` (first argument on ties), so the arrays are bit-identical to
the plain-Python prediction (``tests/reference_oracle.py``, tested on random scripts with
every manoeuvre and trigger). The Python runner stays the one SUMO's scripted vehicles run;
this is the oracle's copy of it, ``warnsim bench planner`` measures what it saves.

A manoeuvre is a row of :data:`MAN_FIELDS`; a trigger's ``to`` is the candidate index of the
vehicle it looks at, :data:`TO_EGO` for the ego, :data:`TO_UNSEEN` for a vehicle that is not
a candidate (a trigger on it never fires, as in :func:`warnsim.script.view_of`). A runner's
state is a row of :data:`STATE_FIELDS`, a background vehicle's IDM a row of
:data:`VTYPE_FIELDS`; the arguments travel in named tuples (:class:`Candidates`,
:class:`Scripts`, :class:`Road`), which numba compiles as structs, and the entry from Python
(:func:`oracle_trajectories`) takes each as the plain tuple of its fields.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import NamedTuple

import numpy as np

from warnsim._jit import njit
from warnsim.idm import idm_scalar
from warnsim.manoeuvre_types import LANE_CHANGES, TYPE_NAMES
from warnsim.script import TIME_EPS, ManoeuvreLike, ScriptState

TYPES = TYPE_NAMES
"""A manoeuvre's ``type``, coded by its index (:data:`warnsim.manoeuvre_types.TYPE_NAMES`)."""
HANDLED = ("brake", "stop", "accelerate", "hold", "cut_in", "cut_out", "lane_offset")
"""The types this kernel's branches implement (every one of the registry's; a test holds
the two equal, so that a new type cannot fall into another's branch)."""
BRAKE, STOP, ACCELERATE, HOLD, CUT_IN, CUT_OUT, LANE_OFFSET = range(len(TYPES))
TRIGGERS = ("", "gap_below", "ttc_below", "ego_position_above")
"""A trigger's kind, coded by its index (0: no trigger)."""
NO_TRIGGER, GAP_BELOW, TTC_BELOW, EGO_POSITION_ABOVE = range(len(TRIGGERS))
MAN_FIELDS = ("type", "start", "target_speed", "decel", "duration", "accel", "to_lane",
              "trigger", "trigger_value", "trigger_to", "offset")
"""Columns of a manoeuvre row; ``start`` NaN when not given, unused fields 0."""
(M_TYPE, M_START, M_TARGET_SPEED, M_DECEL, M_DURATION, M_ACCEL, M_TO_LANE, M_TRIGGER,
 M_TRIGGER_VALUE, M_TRIGGER_TO, M_OFFSET) = range(len(MAN_FIELDS))
STATE_FIELDS = tuple(f.name for f in dataclasses.fields(ScriptState))
"""Columns of a runner's state row (:class:`~warnsim.script.ScriptState`'s fields: the
manoeuvre index, 1.0 while it runs (0.0 not), since when (s), the commanded speed (m/s))."""
S_INDEX, S_RUNNING, S_BEGAN, S_SPEED = range(len(STATE_FIELDS))
VTYPE_FIELDS = ("tau", "min_gap", "accel", "decel", "delta", "emergency_decel",
                "desired_speed", "idm")
"""Columns of a candidate's IDM row: its vehicle type's (the names of
:class:`~warnsim.scenario_spec.VehicleType`'s fields: s, m, m/s^2, m/s^2, 1, m/s^2), its
desired speed (m/s), and ``idm`` 1.0 for a background vehicle (0.0 for a vehicle that is
neither scripted nor background: it keeps its speed)."""
(V_TAU, V_MIN_GAP, V_ACCEL, V_DECEL, V_DELTA, V_EMERGENCY_DECEL, V_DESIRED_SPEED,
 V_IDM) = range(len(VTYPE_FIELDS))
TO_EGO, TO_UNSEEN = -1, -2


class Candidates(NamedTuple):
    """The candidates now, per candidate ``j`` (``(n,)`` float arrays)."""

    front: np.ndarray
    """Front bumper position along the road (m)."""
    v: np.ndarray
    """Speed (m/s)."""
    y: np.ndarray
    """Lateral position (m)."""
    length: np.ndarray
    """Length (m)."""
    width: np.ndarray
    """Width (m)."""


class Scripts(NamedTuple):
    """What moves each candidate: its script, or its IDM."""

    runner: np.ndarray
    """``(n,)`` int64: candidate ``j``'s script (an index into ``man``, ``n_man`` and
    ``states``), -1 for none."""
    man: np.ndarray
    """``(R, M, len(MAN_FIELDS))`` float: each script's manoeuvre rows (padded)."""
    n_man: np.ndarray
    """``(R,)`` int64: how many of a script's rows are manoeuvres."""
    states: np.ndarray
    """``(R, len(STATE_FIELDS))`` float: each runner's state now (copied, not changed)."""
    vtype: np.ndarray
    """``(n, len(VTYPE_FIELDS))`` float: each candidate's IDM row (a script's row unused)."""


class Road(NamedTuple):
    """The lanes a lane change goes to."""

    ego_lane: int
    """The ego's lane index (a cut-in's target)."""
    ego_lane_y: float
    """The ego lane's centre (m)."""
    lane_ys: np.ndarray
    """``(L,)`` float: each lane's centre (m) by index (a lane beyond it: the ego's)."""
    lat_rate: float
    """The lateral speed of a lane change (m/s)."""


class Trajectories(NamedTuple):
    """The prediction being filled in, ``(steps + 1, n)`` float per step and candidate, and
    the candidates' lengths: what a trigger sees."""

    front: np.ndarray
    """Front bumper position (m)."""
    v: np.ndarray
    """Speed (m/s)."""
    length: np.ndarray
    """``(n,)``: length (m)."""


class Step(NamedTuple):
    """One prediction step (scalars only: free to build in a loop)."""

    k: int
    """Its index (row ``k`` of the trajectories is its start)."""
    t: float
    """Its time (s)."""
    dt: float
    """Its length (s)."""
    ego_s: float
    """The ego's front then (m; a trigger sees the ego at constant speed)."""
    ego_v: float
    """The ego's speed (m/s)."""


def encode(manoeuvres: Sequence[ManoeuvreLike]) -> tuple[np.ndarray, tuple[str | None, ...]]:
    """A script as rows of :data:`MAN_FIELDS` and each row's trigger target id (``None``:
    the ego or no trigger), resolved to a candidate index per prediction."""
    rows = np.zeros((len(manoeuvres), len(MAN_FIELDS)))
    to: list[str | None] = []
    for i, m in enumerate(manoeuvres):
        trig = m.trigger
        row = rows[i]
        row[M_TYPE] = TYPES.index(m.type)
        row[M_START] = math.nan if m.start is None else m.start
        row[M_TARGET_SPEED] = (m.target_speed or 0.0) if m.type not in LANE_CHANGES else (
            math.nan if m.target_speed is None else m.target_speed)  # NaN: keeps its speed
        row[M_DECEL] = m.decel or 0.0
        row[M_DURATION] = m.duration or 0.0
        row[M_ACCEL] = m.accel or 0.0
        row[M_TO_LANE] = m.to_lane or 0
        row[M_TRIGGER] = 0 if trig is None else TRIGGERS.index(trig.kind)
        row[M_TRIGGER_VALUE] = 0.0 if trig is None else trig.value
        row[M_TRIGGER_TO] = TO_EGO
        row[M_OFFSET] = m.offset or 0.0
        to.append(None if trig is None else trig.to)
    return rows, tuple(to)


def script_rows(scripts: Sequence[tuple[np.ndarray, tuple[str | None, ...]]],
                index: Mapping[str, int]) -> tuple[np.ndarray, np.ndarray]:
    """:class:`Scripts`' ``man`` and ``n_man`` of ``scripts`` (each as :func:`encode` gives
    it): their rows padded into one ``(R, M, len(MAN_FIELDS))`` array (a script may have
    none), each trigger's target the index ``index`` gives its id (:data:`TO_UNSEEN` for one
    it does not have: a trigger on it never fires)."""
    width = max([1, *(len(rows) for rows, _ in scripts)])
    man = np.zeros((len(scripts), width, len(MAN_FIELDS)))
    for r, (rows, to) in enumerate(scripts):
        man[r, :len(rows)] = rows
        for i, target in enumerate(to):
            if target is not None:
                man[r, i, M_TRIGGER_TO] = index.get(target, TO_UNSEEN)
    return man, np.array([len(rows) for rows, _ in scripts], dtype=np.int64)


@njit
def _max(a: float, b: float) -> float:
    """Python's ``max(a, b)``: ``a`` unless ``b`` is greater."""
    return b if b > a else a


@njit
def _min(a: float, b: float) -> float:
    """Python's ``min(a, b)``: ``a`` unless ``b`` is smaller."""
    return b if b < a else a


@njit(helper=True)
def _gap(i: int, to: int, traj: Trajectories, step: Step) -> float:
    """:func:`warnsim.script.view_of`'s ``gap`` for candidate ``i`` at step ``step.k``."""
    front, length, k = traj.front, traj.length, step.k
    if to == TO_EGO:
        if front[k, i] > step.ego_s:
            return front[k, i] - length[i] - step.ego_s
        return math.inf
    if to < 0 or not front[k, to] > front[k, i]:
        return math.inf
    return front[k, to] - length[to] - front[k, i]


@njit(helper=True)
def _closing(i: int, to: int, traj: Trajectories, step: Step) -> float:
    """:func:`warnsim.script.view_of`'s ``closing`` for candidate ``i`` at step ``step.k``."""
    v, k = traj.v, step.k
    if to == TO_EGO:
        return step.ego_v - v[k, i]
    if to < 0:
        return 0.0
    return v[k, i] - v[k, to]


@njit(helper=True)
def _trigger_holds(m: np.ndarray, i: int, traj: Trajectories, step: Step) -> bool:
    """:func:`warnsim.script.trigger_holds` of manoeuvre row ``m`` on the prediction's step."""
    kind = int(m[M_TRIGGER])
    if kind == EGO_POSITION_ABOVE:
        return step.ego_s > m[M_TRIGGER_VALUE]
    to = int(m[M_TRIGGER_TO])
    gap = _gap(i, to, traj, step)
    if not math.isfinite(gap):
        return False
    if kind == GAP_BELOW:
        return gap < m[M_TRIGGER_VALUE]
    closing = _closing(i, to, traj, step)
    return closing > 0.0 and _max(gap, 0.0) / closing < m[M_TRIGGER_VALUE]


@njit(helper=True)
def _script_step(scripts: np.ndarray, r: int, n_man: int, states: np.ndarray, i: int,
                 ego_lane: int, traj: Trajectories, step: Step) -> int:
    """:meth:`warnsim.script.ScriptRunner.step` of candidate ``i``'s runner ``r`` (its rows
    ``scripts[r]``, ``n_man`` of them) on its state ``states[r]`` (a row of
    :data:`STATE_FIELDS`), updated in place; returns the lane to change to (-1: none). (The
    whole arrays and the row's index, not the row: a caller that counts references would
    count each row's view at every step.)"""
    man = scripts[r]
    state = states[r]
    t, dt = step.t, step.dt
    lane_change = -1
    idx = int(state[S_INDEX])
    if idx < n_man and state[S_RUNNING] > 0.0:
        m = man[idx]
        kind = int(m[M_TYPE])
        if kind == BRAKE:
            ended = state[S_SPEED] <= m[M_TARGET_SPEED]
        elif kind == ACCELERATE:
            ended = state[S_SPEED] >= m[M_TARGET_SPEED]
        elif kind == STOP:
            ended = False
        else:
            ended = t >= state[S_BEGAN] + m[M_DURATION] - TIME_EPS
            if ended and (kind in (CUT_IN, CUT_OUT)):  # and at its target, if any
                ended = math.isnan(m[M_TARGET_SPEED]) or state[S_SPEED] == m[M_TARGET_SPEED]
        if ended:
            idx += 1
            state[S_INDEX] = idx
            state[S_RUNNING] = 0.0
    if idx < n_man and not state[S_RUNNING] > 0.0:
        m = man[idx]
        if int(m[M_TRIGGER]) != NO_TRIGGER:
            begin = _trigger_holds(m, i, traj, step)
        else:
            begin = math.isnan(m[M_START]) or t >= m[M_START] - TIME_EPS
        if begin:
            state[S_RUNNING] = 1.0
            state[S_BEGAN] = t
            if int(m[M_TYPE]) == CUT_IN:
                lane_change = ego_lane
            elif int(m[M_TYPE]) == CUT_OUT:
                lane_change = int(m[M_TO_LANE])
    if idx < n_man and state[S_RUNNING] > 0.0:
        m = man[idx]
        kind = int(m[M_TYPE])
        s = state[S_SPEED]
        if kind == BRAKE:
            if s > m[M_TARGET_SPEED]:  # a brake never raises the speed
                s = _max(m[M_TARGET_SPEED], s - m[M_DECEL] * dt)
        elif kind == STOP:
            s = _max(0.0, s - m[M_DECEL] * dt)
        elif kind == ACCELERATE and s < m[M_TARGET_SPEED]:  # an accelerate never lowers it
            s = _min(m[M_TARGET_SPEED], s + m[M_ACCEL] * dt)
        elif (kind in (CUT_IN, CUT_OUT)) and not math.isnan(m[M_TARGET_SPEED]):
            target = m[M_TARGET_SPEED]  # toward it, either way
            s = _min(target, s + m[M_ACCEL] * dt) if s < target else _max(
                target, s - m[M_ACCEL] * dt)
        state[S_SPEED] = s
    return lane_change


@njit(helper=True)
def _offset_shift(offset: float, duration: float, since: float, dt: float) -> float:
    """:func:`warnsim.script.offset_shift`: a ``lane_offset``'s sideways move (m) in the step
    from ``since`` to ``since + dt`` (s after it began)."""
    u0 = _min(_max(since / duration, 0.0), 1.0)
    u1 = _min(_max((since + dt) / duration, 0.0), 1.0)
    return offset * (1.0 - math.cos(math.pi * u1)) / 2.0 - \
        offset * (1.0 - math.cos(math.pi * u0)) / 2.0


@njit(helper=True)
def _lane_y(lane: int, road: Road) -> float:
    """The centre (m) of lane ``lane`` (the ego lane's for the ego's or an unknown one)."""
    if lane == road.ego_lane or lane >= road.lane_ys.shape[0]:
        return road.ego_lane_y
    return road.lane_ys[lane]


@njit
def oracle_trajectories(t: float, steps: int, dt: float, ego_s: float, ego_v: float,
                        cand_fields: tuple, scripts_fields: tuple, road_fields: tuple
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Front bumpers, speeds and lateral positions ``(steps + 1, n)`` of the candidates over
    ``steps`` steps of ``dt`` (s) from time ``t`` (s), the ego at front ``ego_s`` (m) and
    speed ``ego_v`` (m/s) now; the runners' states are copied, not changed.

    ``cand_fields``, ``scripts_fields``, ``road_fields``: the fields of a :class:`Candidates`,
    a :class:`Scripts`, a :class:`Road`, as plain tuples, named again here: numba's
    dispatcher types a namedtuple argument on every call by encoding its class and field
    names (about 0.5 us each here), a plain tuple by its items alone."""
    cand, scripts, road = Candidates(*cand_fields), Scripts(*scripts_fields), \
        Road(*road_fields)
    runner, man, n_man, vtype = scripts.runner, scripts.man, scripts.n_man, scripts.vtype
    length, width = cand.length, cand.width
    ego_lane = road.ego_lane
    n = cand.front.shape[0]
    front = np.empty((steps + 1, n))
    v = np.empty((steps + 1, n))
    y = np.empty((steps + 1, n))
    front[0] = cand.front
    v[0] = cand.v
    y[0] = cand.y
    traj = Trajectories(front, v, length)
    st = scripts.states.copy()
    has_target = np.zeros(n, dtype=np.bool_)
    target = np.zeros(n)
    for j in range(n):  # the lane change a running manoeuvre is making
        r = runner[j]
        if r >= 0:
            idx = int(st[r, S_INDEX])
            if idx < n_man[r] and st[r, S_RUNNING] > 0.0:
                kind = int(man[r, idx, M_TYPE])
                if kind == CUT_IN:
                    has_target[j] = True
                    target[j] = _lane_y(ego_lane, road)
                elif kind == CUT_OUT:
                    has_target[j] = True
                    target[j] = _lane_y(int(man[r, idx, M_TO_LANE]), road)
    for k in range(steps):
        tk = t + k * dt
        ego_k = ego_s + ego_v * k * dt  # a trigger sees the ego at constant speed
        step = Step(k, tk, dt, ego_k, ego_v)
        for j in range(n):
            y[k + 1, j] = y[k, j]
        for j in range(n):
            r = runner[j]
            if r >= 0:
                lane = _script_step(man, r, n_man[r], st, j, ego_lane, traj, step)
                v[k + 1, j] = st[r, S_SPEED]
                if lane >= 0:
                    has_target[j] = True
                    target[j] = _lane_y(lane, road)
                if has_target[j]:
                    dy = _min(road.lat_rate * dt, abs(target[j] - y[k, j]))
                    y[k + 1, j] = y[k, j] + math.copysign(dy, target[j] - y[k, j])
                idx = int(st[r, S_INDEX])
                if idx < n_man[r] and st[r, S_RUNNING] > 0.0 and \
                        int(man[r, idx, M_TYPE]) == LANE_OFFSET:  # this step's sideways move
                    y[k + 1, j] += _offset_shift(man[r, idx, M_OFFSET], man[r, idx, M_DURATION],
                                                 tk - st[r, S_BEGAN], dt)
            else:  # (vtype[j, .] read in place: a row view would count a reference each step)
                gap = math.inf
                v_lead = v[k, j]
                for i in range(n):
                    if i != j and front[k, i] > front[k, j] and \
                            abs(y[k, i] - y[k, j]) < 0.5 * (width[i] + width[j]):
                        g = front[k, i] - length[i] - front[k, j]
                        if g < gap:
                            gap = g
                            v_lead = v[k, i]
                if vtype[j, V_IDM] == 0.0:
                    acc = 0.0
                else:
                    acc = idm_scalar(v[k, j], v_lead, gap,
                                     (vtype[j, V_DESIRED_SPEED], vtype[j, V_TAU],
                                      vtype[j, V_MIN_GAP], vtype[j, V_ACCEL], vtype[j, V_DECEL],
                                      vtype[j, V_DELTA]))
                    acc = _max(acc, -vtype[j, V_EMERGENCY_DECEL])
                v[k + 1, j] = _max(0.0, v[k, j] + acc * dt)
            front[k + 1, j] = front[k, j] + 0.5 * (v[k, j] + v[k + 1, j]) * dt
    return front, v, y


def vtype_row(vtype: object, desired_speed: float) -> tuple[float, ...]:
    """A background vehicle's IDM row (:data:`VTYPE_FIELDS`) from its vehicle type (any
    object with the type's fields) and its desired speed (m/s)."""
    return (*(float(getattr(vtype, f)) for f in VTYPE_FIELDS[:V_DESIRED_SPEED]),
            float(desired_speed), 1.0)
