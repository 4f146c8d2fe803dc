"""The compiled loop's kernel: :func:`run_steps`, the steps between two decisions of an
episode in one numba call, and the named tuples it takes (:mod:`warnsim.sumo.segment` binds an
episode to it).

The kernel calls the same compiled kernels the Python loop calls
(:func:`warnsim.scene.leader_ttc`, the driver's :func:`~warnsim.driver._driver_action`, the
estimator's :func:`~warnsim.estimator._filter_step`, the scripts' compiled mirror
:func:`~warnsim.planner.oracle_kernel._script_step`) in the same order on the same floats, and
SUMO through ``_direct.cpp``'s ``ws_call`` (the scripted vehicles' commands, the ego's speed,
the step and the read, the ego's collision): the calls the Python loop makes through libsumo,
to the same C++ functions. The C functions are called by their addresses, through numba
intrinsics (as :mod:`warnsim.numpy_loops` calls numpy's loops), so that the compiled code
caches across processes.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from warnsim import _jit, numpy_loops
from warnsim._jit import njit
from warnsim.driver import _driver_action, _py_max
from warnsim.estimator import _filter_step
from warnsim.planner import decision_kernel as dk
from warnsim.planner import oracle_kernel as ok
from warnsim.scene import leader_ttc

(OP_SPEED, OP_LANE, OP_SUBLANE, OP_STEP, OP_COLLIDED, OP_STEP_LIGHT, OP_READ, OP_CLOCK,
 OP_STEP_DECIDE) = range(9)
"""``ws_call``'s operations (``_direct.cpp``): a step whose scene the Python loop does not
read is read light (without the lateral speeds, the ego's acceleration and y; with the ego's
acceleration before a decision made in the kernel, its tree's start), and read whole again
where the loop ends early; ``OP_CLOCK`` reads the steady clock (ns), which times a decision
made in the kernel."""

DONE, COLLIDED, HANDED_BACK, LOST, REFUSED, DECIDE = range(6)
"""How :func:`run_steps` ended: every step made; the ego collided in the last step made
(that step complete); the last step's rest is the Python loop's (SUMO stepped: the belief's
fallback); SUMO lost a vehicle in the last step (the read's ``bad`` count); SUMO refused a
call (``ws_call``'s code: the reader's :meth:`~warnsim.sumo.direct.DirectReader.error` says
why); the next step's decision is the Python loop's (a take-over that starts the AEB: the
kernel decided it, and leaves the decision, the step and everything after to Python, which
decides the same)."""

def _call_intrinsic() -> Any:
    """numba's intrinsic that calls ``ws_call`` by its address: ``call(fn, op, i, x, y)``
    (int64, int64, int64, float64, float64) -> int64."""
    from llvmlite import ir
    from numba.core import types
    from numba.extending import intrinsic

    @intrinsic
    def call(typingctx: Any, fn: Any, op: Any, i: Any, x: Any, y: Any) -> Any:
        sig = types.int64(types.int64, types.int64, types.int64, types.float64, types.float64)

        def codegen(context: Any, builder: Any, signature: Any, values: Any) -> Any:
            i64, f64 = ir.IntType(64), ir.DoubleType()
            fnty = ir.FunctionType(i64, [i64, i64, f64, f64])
            target = builder.inttoptr(values[0], fnty.as_pointer())
            return builder.call(target, list(values[1:]))

        return sig, codegen

    return call


def _pow_intrinsic() -> Any:
    """numba's intrinsic that calls a C ``double f(double, double)`` by its address:
    ``call(fn, x, y)``. The reward squares the speed error with C's ``pow`` as Python's
    ``**`` does (``pow(x, 2.0)`` differs from ``x * x`` in the last bit of about one square in
    a thousand); numba's own ``**`` multiplies, and LLVM turns a ``pow`` it recognises into
    that product, so the kernel calls the C library's by its address."""
    from llvmlite import ir
    from numba.core import types
    from numba.extending import intrinsic

    @intrinsic
    def call(typingctx: Any, fn: Any, x: Any, y: Any) -> Any:
        sig = types.float64(types.int64, types.float64, types.float64)

        def codegen(context: Any, builder: Any, signature: Any, values: Any) -> Any:
            f64 = ir.DoubleType()
            fnty = ir.FunctionType(f64, [f64, f64])
            target = builder.inttoptr(values[0], fnty.as_pointer())
            return builder.call(target, list(values[1:]))

        return sig, codegen

    return call


def c_pow_address() -> int:
    """The address of the C library's ``pow``, the one Python's ``float ** float`` calls."""
    import ctypes

    return int(ctypes.cast(ctypes.CDLL(None).pow, ctypes.c_void_p).value or 0)


if _jit.JIT_ENABLED:
    _ws_call = _call_intrinsic()
    _c_call = _pow_intrinsic()
else:  # pragma: no cover - run_steps is not called without compilation
    def _ws_call(fn: int, op: int, i: int, x: float, y: float) -> int:
        raise RuntimeError("ws_call is called from the compiled loop only")

    def _c_call(fn: int, x: float, y: float) -> float:
        raise RuntimeError("C functions are called from the compiled loop only")


ROW_FIELDS = ("gap", "ego_v", "v_lead", "a_applied", "ego_s", "action", "leader", "ttc",
              "a_lead")
"""The columns of :func:`run_steps`' per-step rows: what the Python loop keeps of a step (the
true gap, m; the ego's speed and its leader's, m/s; the acceleration SUMO applied, the
driver's action and the leader's acceleration, m/s^2; the ego's position, m; the leader's
index in the scene, -1: none; the TTC, s)."""
(R_GAP, R_EGO_V, R_V_LEAD, R_A_APPLIED, R_EGO_S, R_ACTION, R_LEADER, R_TTC,
 R_A_LEAD) = range(len(ROW_FIELDS))


class World(NamedTuple):
    """SUMO's side of the kernel: how to call it and the buffers its reads fill."""

    call: int
    """The address of ``_direct.cpp``'s ``ws_call``."""
    pow: int
    """The address of the C library's ``pow`` (:func:`c_pow_address`)."""
    dt: float
    """The step (s)."""
    lane_width: float
    """The scenario's lane width (m): who is in the ego's path."""
    buf: np.ndarray
    """``(5, n + 1)``: the direct read's s, y, v, a and lateral speed, the ego first."""
    lanes: np.ndarray
    """``(n + 1,)`` int64: each vehicle's lane index."""
    edges: np.ndarray
    """``(n + 1,)`` int64: each vehicle's edge (an index into the route frame's)."""
    length: np.ndarray
    """``(n,)``: the others' lengths (m)."""
    width: np.ndarray
    """``(n,)``: the others' widths (m)."""
    centres: np.ndarray
    """Every edge's lane centres (m), one after the other."""
    starts: np.ndarray
    """int64: where each edge's lane centres start in ``centres``."""


class Driver(NamedTuple):
    """The ground-truth driver (:class:`~warnsim.driver.GroundTruthDriver`)."""

    state: np.ndarray
    """``(3,)`` int64: its mode (an index into its mode space), the next noise draw's index,
    the next transition uniform's index; written."""
    a_prev: np.ndarray
    """``(1,)``: its last action (m/s^2, the jerk limit's start); written."""
    noise: np.ndarray
    """Its noise stream's standard normal draws
    (:meth:`~warnsim.driver.GroundTruthDriver.noise_ahead`)."""
    sigma: float
    """The action noise's std (m/s^2)."""
    behaviour: np.ndarray
    """Its mode space's behaviour code of each mode."""
    advance: np.ndarray
    """Its mode space's mode one step later of each mode."""
    numbers: np.ndarray
    """Its model's numbers (:data:`~warnsim.driver.MODEL_FIELDS`; an array: the dispatcher
    types one array faster than 13 floats, :func:`_numbers` makes the kernels' tuple)."""
    uniforms: np.ndarray
    """Its transition stream's uniforms
    (:meth:`~warnsim.driver.GroundTruthDriver.uniforms_ahead`)."""


class Filter(NamedTuple):
    """The estimator (:class:`~warnsim.estimator.BeliefFilter`, the paper's filter)."""

    beliefs: np.ndarray
    """``(2, m)``: the belief and the next one, in turn; written."""
    just_expired: np.ndarray
    """``(m,)``: the last correction's expired DELAY mass; written."""
    which: np.ndarray
    """``(1,)`` int64: the row of ``beliefs`` that is the belief; written."""
    scratch: np.ndarray
    """``(3, m)``: :func:`~warnsim.estimator._filter_step`'s scratch."""
    work: np.ndarray
    """:func:`~warnsim.numpy_loops.work_array`: numpy's loops."""
    space: tuple
    """The nominal mode space's behaviour codes, advance and last delays."""
    advance_matrix: np.ndarray
    """``(m, m)``: the nominal mode space's advance matrix."""
    numbers: np.ndarray
    """The estimator's model's numbers (:data:`~warnsim.driver.MODEL_FIELDS`, an array)."""
    lik: np.ndarray
    """The likelihood's std and numbers (:func:`~warnsim.estimator._log_weights`', an
    array)."""
    transitions: np.ndarray
    """``(warnings, m, m)``: the estimator's transition matrices (``T(., w)``, eq. 6)."""


class ScriptSet(NamedTuple):
    """The scripted vehicles' runners (:class:`~warnsim.scripted.Scripts`), as the oracle's
    compiled mirror of them takes them (:mod:`warnsim.planner.oracle_kernel`)."""

    man: np.ndarray
    """``(R, M, len(MAN_FIELDS))``: each script's manoeuvre rows (padded)."""
    n_man: np.ndarray
    """``(R,)`` int64: how many of a script's rows are manoeuvres."""
    states: np.ndarray
    """``(R, len(STATE_FIELDS))``: each runner's state; written."""
    owner: np.ndarray
    """``(R,)`` int64: each runner's vehicle (its index in the direct read: the ego is 0)."""
    lane_change_duration: float
    """How long SUMO is given for a lane change (s)."""
    ego_lane: int
    """The ego's lane (a cut-in's target)."""


class Carry(NamedTuple):
    """What the first step brings from the Python loop."""

    leader: int
    """Its leader's index in the scene (-1: none)."""
    gap: float
    """Its true gap (m)."""
    v_lead: float
    """Its leader's speed (m/s)."""
    ttc: float
    """Its true TTC (s)."""
    a_lead: float
    """Its leader's acceleration (m/s^2)."""
    a_before: float
    """The acceleration SUMO applied in the step before (m/s^2)."""
    reward: float
    """The episode's reward so far."""
    warning: int
    """The warning decided at the first step, whose prediction (eq. 6) the kernel makes
    first (``belief @ transitions[warning]``, numpy's product); -1: none decided;
    :data:`DECIDE_FIRST`: the kernel makes the first step's decision too (:class:`Decisions`)."""


class Episode(NamedTuple):
    """The episode's reward weights and what the kernel keeps of each step."""

    v_desire: float
    """The reward's desired speed (m/s)."""
    w_v: float
    """The reward's speed weight."""
    w_acc: float
    """The reward's acceleration weight."""
    rows: np.ndarray
    """``(n_steps, len(ROW_FIELDS))``: each step's values; written."""
    modes: np.ndarray
    """``(n_steps,)`` int64: each step's driver mode; written."""
    beliefs: np.ndarray
    """``(n_steps, m)``: each step's belief, before its correction (written with
    ``keep_beliefs``)."""
    keep_beliefs: bool
    """Whether to write ``beliefs``."""
    every: int
    """Steps between two decisions."""
    decides: bool
    """The kernel makes the method's decisions (``decisions``; the call's first too when
    :class:`Carry`'s ``warning`` is :data:`DECIDE_FIRST`)."""
    silent: bool
    """The method never warns (:meth:`~warnsim.methods.WarningMethod.never_warns`): the
    kernel makes its decisions after the first, each ``none`` -- the driver's transition draw
    (``T(., none)`` keeps every mode, so only the draw) and the estimator's prediction
    (:meth:`~warnsim.driver.GroundTruthDriver.warn`,
    :meth:`~warnsim.estimator.BeliefFilter.predict`)."""
    decisions: tuple
    """The fields of the :class:`Decisions` (read with ``decides``)."""


class Decisions(NamedTuple):
    """A paper planner's decisions made in the kernel
    (:func:`~warnsim.planner.decision_kernel.decide`) and the driver's response to them;
    ``n`` decisions at most."""

    plan: tuple
    """The fields of a :class:`~warnsim.planner.decision_kernel.Planning`."""
    times: np.ndarray
    """``(n_steps,)``: each step's time (s), the Python loop's ``round(k * dt, 9)``."""
    k: np.ndarray
    """``(n,)`` int64: each decision's step; written."""
    chosen: np.ndarray
    """``(n,)`` int64: its warning; written."""
    n_roots: np.ndarray
    """``(n,)`` int64: its number of root modes; written."""
    q: np.ndarray
    """``(n, W)``: its Q; written."""
    risk: np.ndarray
    """``(n, W)``: its risk; written."""
    roots: np.ndarray
    """``(n, m)`` int64: its root modes; written."""
    weights: np.ndarray
    """``(n, m)``: their weights; written."""
    plans: np.ndarray
    """``(n, H)`` int64: its plan; written."""
    ns: np.ndarray
    """``(n,)`` int64: how long it took (ns, the steady clock); written."""
    made: np.ndarray
    """``(1,)`` int64: how many were made; written."""
    scratch: np.ndarray
    """``(W,)``: room for a product."""
    cumulative: np.ndarray
    """``(W, md, md)``: the driver's transition rows, cumulated
    (:meth:`~warnsim.transition.TransitionModel.sample`'s)."""
    last: np.ndarray
    """``(W, md)`` int64: each row's last outcome of positive probability."""
    responds: bool
    """The driver responds to text, voice and alarm."""
    aeb: bool
    """A take-over starts the AEB (the kernel then hands the decision to Python)."""


DECIDE_FIRST = -2
""":class:`Carry`'s ``warning`` when the kernel decides at the call's first step."""


@njit(helper=True)
def _bisect_right(row: np.ndarray, u: float) -> int:
    """``bisect.bisect_right(row, u)``: how many of the sorted ``row`` are at most ``u``."""
    lo, hi = 0, row.shape[0]
    while lo < hi:
        mid = (lo + hi) // 2
        if u < row[mid]:
            hi = mid
        else:
            lo = mid + 1
    return lo


@njit(helper=True)
def _numbers(m: np.ndarray) -> tuple[float, float, float, float, float, float, float, float,
                                     float, float, float, float, float]:
    """The tuple of :data:`~warnsim.driver.MODEL_FIELDS` the kernels take, from its array."""
    return (m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8], m[9], m[10], m[11], m[12])


@njit(helper=True)
def _predict(belief_0: np.ndarray, belief_1: np.ndarray, which: np.ndarray,
             transition: np.ndarray, work: np.ndarray) -> None:
    """:meth:`~warnsim.estimator.BeliefFilter.predict`'s product with numpy's own loop: the
    belief row ``which[0]`` times ``transition`` into the other row, which then holds it."""
    if which[0] == 0:
        numpy_loops.vecmat(belief_0, transition, belief_1, work)
    else:
        numpy_loops.vecmat(belief_1, transition, belief_0, work)
    which[0] = 1 - which[0]


@njit
def run_steps(k0: int, k_end: int, carry_fields: tuple, world_fields: tuple,
              driver_fields: tuple, filter_fields: tuple, script_fields: tuple,
              episode_fields: tuple) -> tuple[int, int, float, float]:
    """Steps ``k0`` to ``k_end - 1`` of an episode, as :func:`warnsim.episode.run_episode`
    makes them: step ``k0`` from its action on (its leader is the Python loop's, and its
    decision too unless the kernel makes it: :class:`Carry`), the others whole.

    The ``*_fields``: the fields of a :class:`Carry`, a :class:`World`, a :class:`Driver`, a
    :class:`Filter`, a :class:`ScriptSet` and an :class:`Episode` (its ``decisions`` the
    fields of :class:`Decisions`), as plain tuples (numba's
    dispatcher types a named tuple by its class and field names on every call, a plain tuple
    by its items alone: :func:`~warnsim.planner.oracle_kernel.oracle_trajectories`).

    Returns ``(how it ended, the next step, the episode's reward, a_before)`` (``a_before``:
    the acceleration applied in the last step made whole): ``how`` one of :data:`DONE` ...
    :data:`DECIDE`; with :data:`HANDED_BACK` the last step made (``next - 1``) had SUMO's
    step, not its rest; with :data:`DECIDE` step ``next`` has not begun."""
    carry, world, driver = Carry(*carry_fields), World(*world_fields), Driver(*driver_fields)
    filt, scripts = Filter(*filter_fields), ScriptSet(*script_fields)
    ep = Episode(*episode_fields)
    dec = Decisions(*ep.decisions)
    fn, dt, lane_width, buf = world.call, world.dt, world.lane_width, world.buf
    lanes, edges, length, width = world.lanes, world.edges, world.length, world.width
    centres, starts = world.centres, world.starts
    state, a_prev, noise, sigma = driver.state, driver.a_prev, driver.noise, driver.sigma
    uniforms = driver.uniforms
    behaviour, advance, numbers = driver.behaviour, driver.advance, _numbers(driver.numbers)
    f_numbers, lik = _numbers(filt.numbers), (filt.lik[0], filt.lik[1], filt.lik[2],
                                              filt.lik[3], filt.lik[4])
    beliefs, just_expired, which = filt.beliefs, filt.just_expired, filt.which
    man, n_man, st, owner = scripts.man, scripts.n_man, scripts.states, scripts.owner
    lc_duration, ego_lane = scripts.lane_change_duration, scripts.ego_lane
    v_desire, w_v, w_acc, rows, modes = ep.v_desire, ep.w_v, ep.w_acc, ep.rows, ep.modes
    belief_rows, keep_beliefs = ep.beliefs, ep.keep_beliefs
    li, gap, v_lead, ttc, a_lead = carry.leader, carry.gap, carry.v_lead, carry.ttc, \
        carry.a_lead
    a_before, total = carry.a_before, carry.reward
    # the others' rows, viewed once (a view made in the loop counts a reference each time)
    others_s, others_y, others_v, others_a = buf[0, 1:], buf[1, 1:], buf[2, 1:], buf[3, 1:]
    # and the filter's arrays a step reads as locals (a named tuple's field read in the loop
    # counts too; a decision's step still views its transition matrix)
    f_scratch, f_work, f_space, f_advance = filt.scratch, filt.work, filt.space, \
        filt.advance_matrix
    belief_0, belief_1 = beliefs[0], beliefs[1]
    if carry.warning >= 0:
        _predict(belief_0, belief_1, which, filt.transitions[carry.warning], f_work)
    traj = ok.Trajectories(buf[0:1, 1:], buf[2:3, 1:], length)
    for k in range(k0, k_end):
        ego_s, v = buf[0, 0], buf[2, 0]
        ego_lane_y = centres[starts[edges[0]] + lanes[0]]
        if k > k0:
            li, gap, v_lead, ttc, a_lead = leader_ttc(
                others_s, others_y, length, width, others_v, others_a,
                (ego_s, ego_lane_y, lane_width, v))
        if k > k0 or carry.warning == DECIDE_FIRST:
            if ep.silent and k % ep.every == 0:  # a decision, none: T(., none) keeps the
                state[2] += 1  # driver's mode (the binding checked), GroundTruthDriver.warn
                # draws its uniform all the same; BeliefFilter.predict's product
                _predict(belief_0, belief_1, which, filt.transitions[0], f_work)
            elif ep.decides and k % ep.every == 0:  # the method's decision
                t0 = _ws_call(fn, OP_CLOCK, 0, 0.0, 0.0)
                i = dec.made[0]
                e = edges[0]
                w, n_r = dk.decide(
                    beliefs[which[0]], dec.times[k],
                    (ego_s, v, buf[3, 0], others_s, others_y, others_v, others_a, length,
                     width), (ego_lane_y, lane_width, centres[starts[e]:starts[e + 1]]), st,
                    dec.plan, (dec.q[i], dec.risk[i], dec.roots[i], dec.weights[i],
                               dec.plans[i], dec.scratch), f_work)
                if w == dk.TAKEOVER and dec.aeb:  # it starts the AEB: the Python loop's,
                    if k > k0:  # on the whole scene (the last step's read was light)
                        bad = _ws_call(fn, OP_READ, 0, 0.0, 0.0)
                        if bad != 0:
                            return (REFUSED, k, total, a_before) if bad < 0 else \
                                (LOST, k, total, a_before)
                    return DECIDE, k, total, a_before
                dec.ns[i] = _ws_call(fn, OP_CLOCK, 0, 0.0, 0.0) - t0
                dec.k[i], dec.chosen[i], dec.n_roots[i] = k, w, n_r
                dec.made[0] = i + 1
                u = uniforms[state[2]]  # GroundTruthDriver.warn: its uniform, its sample
                state[2] += 1
                if dec.responds or w == dk.TAKEOVER:
                    mode = state[0]
                    j = _bisect_right(dec.cumulative[w, mode], u)
                    state[0] = min(j, dec.last[w, mode])
                _predict(belief_0, belief_1, which, filt.transitions[w], f_work)
        mode = state[0]
        draw = sigma * noise[state[1]]
        state[1] += 1
        a = _driver_action(v, gap, v_lead, a_lead, a_prev[0], behaviour[mode], draw, numbers)
        a_prev[0] = a
        v_next = _py_max(0.0, v + a * dt)
        cur = which[0]
        rows[k, R_GAP], rows[k, R_EGO_V], rows[k, R_V_LEAD], rows[k, R_EGO_S] = \
            gap, v, v_lead, ego_s
        rows[k, R_ACTION], rows[k, R_LEADER], rows[k, R_TTC], rows[k, R_A_LEAD] = \
            a, li, ttc, a_lead
        modes[k] = mode
        if keep_beliefs:
            for i in range(beliefs.shape[1]):
                belief_rows[k, i] = beliefs[cur, i]
        t = k * dt
        step = ok.Step(0, t, dt, ego_s, v)
        for r in range(n_man.shape[0]):  # the scripted vehicles' commands, in order
            j = owner[r]
            lane = ok._script_step(man, r, n_man[r], st, j - 1, ego_lane, traj, step)
            idx = int(st[r, ok.S_INDEX])
            shift = 0.0
            if idx < n_man[r] and st[r, ok.S_RUNNING] > 0.0 and \
                    int(man[r, idx, ok.M_TYPE]) == ok.LANE_OFFSET:  # this step's sideways move
                shift = ok._offset_shift(man[r, idx, ok.M_OFFSET], man[r, idx, ok.M_DURATION],
                                         t - st[r, ok.S_BEGAN], dt)
            if lane >= 0 and _ws_call(fn, OP_LANE, j, float(lane), lc_duration) < 0:
                return REFUSED, k, total, a_before
            if shift != 0.0 and _ws_call(fn, OP_SUBLANE, j, shift, 0.0) < 0:
                return REFUSED, k, total, a_before
            if _ws_call(fn, OP_SPEED, j, st[r, ok.S_SPEED], 0.0) < 0:
                return REFUSED, k, total, a_before
        # the call's last step is read whole (the scene Python builds)
        light = k < k_end - 1
        op = OP_STEP if not light else OP_STEP_DECIDE if ep.decides and \
            (k + 1) % ep.every == 0 else OP_STEP_LIGHT
        bad = _ws_call(fn, op, 0, v_next, 0.0)
        if bad != 0:
            return (REFUSED, k, total, a_before) if bad < 0 else (LOST, k + 1, total, a_before)
        collided = _ws_call(fn, OP_COLLIDED, 0, 0.0, 0.0)
        if collided < 0:
            return REFUSED, k + 1, total, a_before
        a_applied = (buf[2, 0] - v) / dt  # as SUMO measured it
        rows[k, R_A_APPLIED] = a_applied
        nxt = 1 - cur
        top = math.nan  # a_applied not finite: the Python loop's correction (handed back)
        if math.isfinite(a_applied):
            for i in range(just_expired.shape[0]):
                just_expired[i] = 0.0
            top = _filter_step((belief_0, belief_1, just_expired) if cur == 0 else
                               (belief_1, belief_0, just_expired), f_scratch,
                               f_work, f_space, f_advance,
                               (a_applied, v, gap, v_lead, a_lead, a_before), f_numbers, lik)
        if light and (collided == 1 or not math.isfinite(top)):  # the call ends: read whole
            bad = _ws_call(fn, OP_READ, 0, 0.0, 0.0)
            if bad != 0:
                return (REFUSED, k + 1, total, a_before) if bad < 0 else \
                    (LOST, k + 1, total, a_before)
        if not math.isfinite(top):  # the estimator's fallback: the Python loop's
            return HANDED_BACK, k + 1, total, a_before
        which[0] = nxt
        a_before = a_applied
        state[0] = advance[mode]
        # trajectory_reward_scalar's: Python's ** is C's pow
        total += -w_v * _c_call(world.pow, v - v_desire, 2.0) - w_acc * (a_applied * a_applied)
        if collided == 1:
            return COLLIDED, k + 1, total, a_before
    return DONE, k_end, total, a_before
