"""A paper planner's whole decision in one compiled function, for the compiled loop.

:func:`decide` makes the decision of ``pomdp`` or ``mdp`` (paper V-B, V-A) with the
``oracle`` predictor as :meth:`warnsim.methods.planners.PlannerMethod.decide` makes it, from
the arrays of a scene: the root modes from the belief (eq. 9's, or every mode above the belief
floor), the oracle's prediction of the vehicles ahead
(:func:`~warnsim.planner.oracle_kernel.oracle_trajectories` and
:func:`~warnsim.planner.prediction._pack`, :meth:`Predictor.predict`'s), the roots' stacked
trees (:meth:`~warnsim.planner.search.TreeSearch.batch`'s concatenation, gathered from every
mode's tree built once: :class:`Planning`), the tree search
(:func:`~warnsim.planner.kernel.search_tree`), the belief-weighted ``Q`` and risk with numpy's
own product and sum (:func:`~warnsim.numpy_loops.vecmat`,
:func:`~warnsim.estimator._block_sum`) and the decision rule
(:func:`~warnsim.methods.planners.choose`). The same operations on the same floats: the
compiled loop's episodes are the Python loop's byte for byte (``tests/test_segment.py``).

It serves the paper's filter (one BRAKE deceleration: each root mode is one row, rows never
repeat), and the oracle's one world of weight 1. Pure numpy and numba: no SUMO here.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from warnsim import numpy_loops
from warnsim._jit import njit
from warnsim.estimator import _block_sum
from warnsim.planner import kernel
from warnsim.planner import oracle_kernel as ok
from warnsim.planner.prediction import _pack

POMDP_RULE, MDP_RULE = 0, 1
"""How the roots are chosen: every mode with at least the belief floor (``pomdp``), or eq. 9's
one mode (``mdp``: BLIND if its belief exceeds ``Th_safety``, else the most likely)."""
TAKEOVER = 4
"""The take-over's index among the warnings (:class:`~warnsim.warning.WarningLevel`)."""


class Planning(NamedTuple):
    """A searcher's trees for every root mode, its numbers and the oracle's scripts, as
    :func:`decide` takes them (:meth:`~warnsim.methods.planners.PlannerMethod.compiled_planning`
    builds them)."""

    rule: int
    """:data:`POMDP_RULE` or :data:`MDP_RULE`."""
    floor: float
    """``planner.belief_floor`` (pomdp) or ``planner.Th_safety`` (mdp)."""
    i_blind: int
    """BLIND's index in the mode space (mdp's rule)."""
    bound: float
    """``planner.max_collision_risk``; NaN: none (the cost-only rule)."""
    spine_sched: np.ndarray
    """``(m, K)`` int8: each root mode's spine (:class:`~warnsim.planner.search.TreeStructure`)."""
    roll_start: np.ndarray
    """``(m + 1,)`` int64: where each root mode's rollouts start in the ``roll_*`` rows."""
    roll_step: np.ndarray
    """``(B,)`` int64: each rollout's planner step."""
    roll_sched: np.ndarray
    """``(B, K)`` int8: its behaviours."""
    roll_prob: np.ndarray
    """``(B, W)``: its outcome's probability under each warning."""
    stay_prob: np.ndarray
    """``(m, H, W)``: each root mode's spine staying, per planner step and warning."""
    roll_parent: np.ndarray
    """``(B,)`` int64: the branch a rollout repeats first (-1 its spine, else another rollout
    of its mode, by its index among the mode's rollouts;
    :class:`~warnsim.planner.kernel.Branches`')."""
    roll_shared: np.ndarray
    """``(B,)`` int64: for how many steps."""
    params: np.ndarray
    """``(m, P)``: the parameter rows (:data:`~warnsim.planner.kernel.PARAM_FIELDS`; the
    paper's filter: all alike)."""
    every: int
    """Simulation steps per planner step."""
    horizon: int
    """Planner steps of the tree."""
    gamma: float
    """Discount per planner step."""
    penalty: float
    """The collision penalty."""
    costs: np.ndarray
    """``(W,)``: the warnings' costs."""
    steps: int
    """Simulation steps of the prediction (the tree's)."""
    dt: float
    """The simulation step (s)."""
    runner: np.ndarray
    """``(n,)`` int64: each scene vehicle's oracle script (a row of ``man``), -1: none."""
    state_of: np.ndarray
    """``(n,)`` int64: each scene vehicle's runner in the episode's scripts (whose state the
    oracle starts from), -1: none."""
    man: np.ndarray
    """``(S, M, len(MAN_FIELDS))``: the oracle's scripts, triggers' targets as scene
    indices (:data:`~warnsim.planner.oracle_kernel.TO_EGO`, ``TO_UNSEEN`` as they are)."""
    n_man: np.ndarray
    """``(S,)`` int64: their manoeuvres' counts."""
    vtype: np.ndarray
    """``(n, len(VTYPE_FIELDS))``: each scene vehicle's IDM row (zeros: none)."""
    ego_lane: int
    """The ego's lane index (a cut-in's target)."""
    lat_rate: float
    """A lane change's lateral speed (m/s)."""
    batch: tuple
    """Room for a batch of roots, and the roots it holds (:func:`batch_buffers`): the same
    roots decision after decision (a SAFE driver's) are stacked once."""


def batch_buffers(spine_sched: np.ndarray, roll_sched: np.ndarray, roll_prob: np.ndarray,
                  stay_prob: np.ndarray) -> tuple:
    """:attr:`Planning.batch` for these trees (every mode's: room for all of them at once):
    ``(spine_sched, stay, roll_root, roll_step, roll_sched, roll_prob, roll_parent,
    roll_shared, none, roots, held)``; ``held`` ``(2,)``: the number of roots and rollouts it
    holds (-1: none yet)."""
    m, n_k = spine_sched.shape
    n_b = roll_sched.shape[0]
    return (np.zeros((m, n_k), dtype=np.int8), np.zeros(stay_prob.shape),
            np.zeros(n_b, dtype=np.int64), np.zeros(n_b, dtype=np.int64),
            np.zeros((n_b, n_k), dtype=np.int8), np.zeros((n_b, roll_prob.shape[1])),
            np.zeros(n_b, dtype=np.int64), np.zeros(n_b, dtype=np.int64),
            np.full(max(m, n_b), -1, dtype=np.int64), np.zeros(m, dtype=np.int64),
            np.full(2, -1, dtype=np.int64))


class Decision(NamedTuple):
    """What :func:`decide` writes: the decision log's numbers."""

    q: np.ndarray
    """``(W,)``: the belief-weighted ``Q`` of each warning."""
    risk: np.ndarray
    """``(W,)``: the belief-weighted collision probability of each warning."""
    roots: np.ndarray
    """``(m,)`` int64: the root modes (the first ``n`` of them)."""
    weights: np.ndarray
    """``(m,)``: their weights."""
    plan: np.ndarray
    """``(H,)`` int64: the warning sequence along the heaviest root's spine."""
    scratch: np.ndarray
    """``(W,)``: room for a product, and for the decision rule's masked ``Q``."""


@njit
def decide(b: np.ndarray, t: float, scene: tuple, road: tuple, script_states: np.ndarray,
           plan_fields: tuple, out_fields: tuple, work: np.ndarray) -> tuple[int, int]:
    """The decision for the belief ``b`` in the scene ``scene`` (the fields ``(ego_s, ego_v,
    ego_a, s, y, v, a, length, width)``: the ego's front (m), speed (m/s) and acceleration
    (m/s^2), the others' arrays) on the road ``road`` (``(ego_lane_y, lane_width,
    lane_ys)``, m) at ``t`` (s), the episode's runners in the states ``script_states``;
    ``plan_fields``, ``out_fields``: a :class:`Planning`'s, a :class:`Decision`'s fields;
    ``work``: :func:`~warnsim.numpy_loops.work_array`. Returns ``(the warning, the number of
    roots)``; the log's numbers are in the :class:`Decision`."""
    p, out = Planning(*plan_fields), Decision(*out_fields)
    ego_s, ego_v, ego_a = scene[0], scene[1], scene[2]
    roots, weights = out.roots, out.weights
    m = b.shape[0]
    n_r = 0
    if p.rule == POMDP_RULE:  # ApproximatePOMDP.roots
        for i in range(m):
            if b[i] >= p.floor:
                roots[n_r] = i
                weights[n_r] = b[i]
                n_r += 1
        if n_r == 0:
            roots[0] = _argmax(b, m)
            weights[0] = b[roots[0]]
            n_r = 1
    else:  # EstimatedStateMDP.roots
        roots[0] = p.i_blind if b[p.i_blind] > p.floor else _argmax(b, m)
        weights[0] = 1.0
        n_r = 1
    pred = _oracle(t, scene, road, script_states, p)
    n_b = _batch(roots, n_r, p.batch, (p.spine_sched, p.roll_start, p.roll_step, p.roll_sched,
                                       p.roll_prob, p.stay_prob, p.roll_parent, p.roll_shared))
    (spine_sched, stay, roll_root, roll_step, roll_sched, roll_prob, roll_parent, roll_shared,
     none, _, _) = p.batch
    # a Branches' and an Outcomes' fields
    tree = (spine_sched[:n_r], roll_root[:n_b], roll_step[:n_b], roll_sched[:n_b], none[:n_r],
            none[:n_b], roll_parent[:n_b], roll_shared[:n_b])
    outcomes = (roll_prob[:n_b], stay[:n_r])
    q, seq, risk, _ = kernel.search_tree(
        ego_s, ego_v, ego_a, tree, outcomes, pred, p.params[:n_r],
        (p.every, p.horizon, p.gamma, p.penalty, p.costs))
    row_w = weights[:n_r].copy()
    total = _block_sum(row_w)
    n_w = p.costs.shape[0]
    numpy_loops.vecmat(row_w, q, out.scratch, work)  # q_sum += w * (row_w @ q / sum), w = 1
    for w in range(n_w):
        out.q[w] = 0.0 + 1.0 * (out.scratch[w] / total)
    numpy_loops.vecmat(row_w, risk, out.scratch, work)
    for w in range(n_w):
        out.risk[w] = 0.0 + 1.0 * (out.scratch[w] / total)
    heaviest = _argmax(row_w, n_r)
    for h in range(seq.shape[1]):
        out.plan[h] = seq[heaviest, h]
    return _choose(out.q, out.risk, p.bound, out.scratch), n_r


@njit(helper=True)
def _argmax(x: np.ndarray, n: int) -> int:
    """``np.argmax(x[:n])``: the first maximum (the first NaN, as numpy's)."""
    best = 0
    for i in range(n):
        if math.isnan(x[i]):
            return i
        if x[i] > x[best]:
            best = i
    return best


@njit(helper=True)
def _choose(q: np.ndarray, risk: np.ndarray, bound: float, masked: np.ndarray) -> int:
    """:func:`~warnsim.methods.planners.choose` (``bound`` NaN: ``None``): the first maximum
    of ``q`` where ``risk <= bound`` (elsewhere ``-inf``, as ``np.where`` makes it, written
    into ``masked``), a take-over where no warning is allowed."""
    n_w = q.shape[0]
    if math.isnan(bound):
        return _argmax(q, n_w)
    anyone = False
    for w in range(n_w):
        allowed = risk[w] <= bound
        anyone = anyone or allowed
        masked[w] = q[w] if allowed else -math.inf
    return _argmax(masked, n_w) if anyone else TAKEOVER


@njit(helper=True)
def _batch(roots: np.ndarray, n_r: int, batch: tuple, trees: tuple) -> int:
    """:meth:`~warnsim.planner.search.TreeSearch.batch`'s stacking of the roots' trees
    (``trees``: :class:`Planning`'s every tree, its fields ``spine_sched`` to
    ``roll_shared``) in :attr:`Planning.batch`'s room ``batch`` (rows never repeat with one
    BRAKE deceleration: nothing is the same as an earlier row), filled again only when the
    roots change; returns the number of rollouts it holds. A helper (no reference counted:
    it makes no array, and the caller views the room)."""
    (spine_sched, stay, roll_root, roll_step, roll_sched, roll_prob, roll_parent, roll_shared,
     _, held_roots, held) = batch
    same = held[0] == n_r
    if same:
        for r in range(n_r):
            if held_roots[r] != roots[r]:
                same = False
                break
    if not same:  # element by element (a row view would count a reference)
        p_spine, p_start, p_step, p_sched, p_prob, p_stay, p_parent, p_shared = trees
        at = 0
        for r in range(n_r):
            mode = roots[r]
            held_roots[r] = mode
            for c in range(p_spine.shape[1]):
                spine_sched[r, c] = p_spine[mode, c]
            for h in range(p_stay.shape[1]):
                for w in range(p_stay.shape[2]):
                    stay[r, h, w] = p_stay[mode, h, w]
            first = p_start[mode]
            for i in range(first, p_start[mode + 1]):
                roll_root[at] = r
                roll_step[at] = p_step[i]
                for c in range(p_sched.shape[1]):
                    roll_sched[at, c] = p_sched[i, c]
                for w in range(p_prob.shape[1]):
                    roll_prob[at, w] = p_prob[i, w]
                parent = p_parent[i]  # a row of the mode's: the batch's
                roll_parent[at] = -1 if parent < 0 else at - (i - first) + parent
                roll_shared[at] = p_shared[i]
                at += 1
        held[0], held[1] = n_r, at
    return held[1]


@njit
def _oracle(t: float, scene: tuple, road: tuple, script_states: np.ndarray, p: Planning
            ) -> tuple:
    """The fields of the oracle's :class:`~warnsim.planner.kernel.Predicted` in ``scene`` on
    ``road`` (:func:`decide`'s) at ``t``:
    :meth:`~warnsim.planner.prediction.Predictor.predict` of
    :class:`~warnsim.planner.prediction.Oracle` (its candidates, scripts and road as
    ``Oracle._trajectories`` builds them, then :func:`~warnsim.planner.prediction._pack`)."""
    ego_s, ego_v, _, s, y, v, a, length, width = scene
    ego_lane_y, lane_width, lane_ys = road
    # the planning's arrays as locals: a named tuple's field read in a loop counts a
    # reference each time (numba's reference counting: atomic operations)
    p_runner, p_man, p_n_man, p_state_of, p_vtype = p.runner, p.man, p.n_man, p.state_of, \
        p.vtype
    n = s.shape[0]
    pos = np.full(n, -1, dtype=np.int64)  # each scene vehicle's candidate index
    ahead = np.empty(n, dtype=np.int64)
    n_c = 0
    for j in range(n):  # np.flatnonzero(scene.s > scene.ego_s)
        if s[j] > ego_s:
            pos[j] = n_c
            ahead[n_c] = j
            n_c += 1
    ahead = ahead[:n_c]
    runner = np.full(n_c, -1, dtype=np.int64)
    n_s = 0
    for c in range(n_c):
        if p_runner[ahead[c]] >= 0:
            n_s += 1
    man = np.zeros((n_s, p_man.shape[1], p_man.shape[2]))
    n_man = np.zeros(n_s, dtype=np.int64)
    states = np.zeros((n_s, len(ok.STATE_FIELDS)))
    vtype = np.zeros((n_c, p_vtype.shape[1]))
    front0 = np.empty(n_c)
    v0 = np.empty(n_c)
    y0 = np.empty(n_c)
    len_c = np.empty(n_c)
    wid_c = np.empty(n_c)
    k_s = 0
    for c in range(n_c):
        j = ahead[c]
        front0[c], v0[c], y0[c], len_c[c], wid_c[c] = s[j], v[j], y[j], length[j], width[j]
        src = p_runner[j]
        if src >= 0:
            runner[c] = k_s
            n_man[k_s] = p_n_man[src]
            for i in range(p_man.shape[1]):
                for f in range(p_man.shape[2]):
                    man[k_s, i, f] = p_man[src, i, f]
                to = p_man[src, i, ok.M_TRIGGER_TO]
                if to >= 0.0:  # a scene index: the candidate's, or unseen
                    c_to = pos[int(to)]
                    man[k_s, i, ok.M_TRIGGER_TO] = float(c_to) if c_to >= 0 else ok.TO_UNSEEN
            r = p_state_of[j]
            if r >= 0:
                states[k_s, ok.S_INDEX] = script_states[r, ok.S_INDEX]
                states[k_s, ok.S_RUNNING] = script_states[r, ok.S_RUNNING]
                states[k_s, ok.S_BEGAN] = script_states[r, ok.S_BEGAN]
            states[k_s, ok.S_SPEED] = v0[c]  # commanding its current speed
            k_s += 1
        else:
            for f in range(p_vtype.shape[1]):
                vtype[c, f] = p_vtype[j, f]
    front, vk, yk = ok.oracle_trajectories(
        t, p.steps, p.dt, ego_s, ego_v, (front0, v0, y0, len_c, wid_c),
        (runner, man, n_man, states, vtype), (p.ego_lane, ego_lane_y, lane_ys, p.lat_rate))
    keep, front_k, rear_k, v_k, in_k = _pack(front, vk, yk, wid_c, len_c,
                                             (ego_lane_y, lane_width))
    a_now = np.empty(keep.shape[0])
    for i in range(keep.shape[0]):
        a_now[i] = a[ahead[keep[i]]]
    return front_k, rear_k, v_k, in_k, a_now
