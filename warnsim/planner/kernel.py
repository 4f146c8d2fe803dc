"""Compiled kernels of the warning searcher: every branch of a decision in one call.

A branch is an ego trajectory under a fixed behaviour schedule (SAFE, BLIND or BRAKE at each
simulation step) with no further warnings. Spines start at the decision instant; a rollout
starts at a planner step from its spine's state there. Each simulation step uses the
noise-free action mean of its behaviour, clipped as the driver model clips it, integrates as
SUMO does (:mod:`warnsim.dynamics`), earns ``R_traj`` and is checked for contact with the
predicted vehicles in the ego's path. A branch's rewards stop after its first contact (the
contact step itself counts, as in an episode); the collision step is returned so that the
caller charges the penalty once.

The arguments travel in named tuples (:class:`Predicted`, :class:`Branches`,
:class:`Outcomes`, :class:`SearchSettings`), which numba compiles as structs; the entries
from Python (:func:`search_tree`, :func:`simulate_tree`) take each as the plain tuple of its
fields. ``params`` is one parameter row per spine (``(R, P)``, columns
:data:`PARAM_FIELDS`): the rows differ where the planner plans over this driver's BRAKE
deceleration (``params[r, P_A_DECELERATE]``); a rollout uses its spine's.
:func:`_back_propagate` also gives each first warning's collision probability within the
horizon when warnings alone follow it (the best sequence without a take-over), which the
risk bound reads: a take-over is never deferred on the model's word that a later one would
still be in time.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from warnsim._jit import njit
from warnsim.aeb import AEB_PARAMS, aeb_accel_of, aeb_released
from warnsim.driver import CAR_FOLLOWING_FIELDS
from warnsim.idm import IDM_FIELDS, idm_cah_scalar, idm_scalar
from warnsim.modes import AEB_B, BLIND_B, SAFE_B

AEB_FIELDS = tuple(f"aeb_{f}" for f in AEB_PARAMS)
"""The AEB's parameter vector (:data:`warnsim.aeb.AEB_PARAMS`, ``TakeoverParams.vector``)."""
CF_FIELDS = CAR_FOLLOWING_FIELDS
"""The driver's car following (:data:`warnsim.driver.CAR_FOLLOWING_FIELDS`)."""
PARAM_FIELDS: tuple[str, ...] = (
    *IDM_FIELDS, "a_decelerate", "accel_max", "decel_max", "dt", "w_v", "w_acc", "v_desire",
    *AEB_FIELDS, *CF_FIELDS)
"""Columns of a spine's parameter row: the IDM, BRAKE's acceleration (m/s^2, < 0), the
vehicle's limits (m/s^2), the simulation step (s), the reward's weights and desired speed
(m/s), the AEB's vector, the car following."""
(P_V0, P_T, P_S0, P_A, P_B, P_DELTA, P_A_DECELERATE, P_ACCEL_MAX, P_DECEL_MAX, P_DT, P_W_V,
 P_W_ACC, P_V_DESIRE, P_AEB_DECEL_MAX, P_AEB_JERK_MAX, P_AEB_MARGIN, P_AEB_DECEL_MARGIN,
 P_AEB_RELEASE_THW, P_AEB_DT, P_CAH, P_COOLNESS, P_JERK_MAX) = range(len(PARAM_FIELDS))
AEB_PARAMS_AT = P_AEB_DECEL_MAX
"""``params[AEB_PARAMS_AT:AEB_PARAMS_END]`` is the AEB's vector (what :func:`aeb_accel`
takes; the tree's step reads its numbers one by one for :func:`aeb_accel_of`)."""
AEB_PARAMS_END = AEB_PARAMS_AT + len(AEB_FIELDS)


class Predicted(NamedTuple):
    """The predicted vehicles every branch of a decision runs against (a
    :class:`~warnsim.planner.prediction.Prediction`'s arrays): per simulation step ``k`` (row
    0: now) and candidate ``j``."""

    front: np.ndarray
    """``(K + 1, J)`` float: front bumper position along the ego's path (m)."""
    rear: np.ndarray
    """``(K + 1, J)`` float: rear bumper position (m)."""
    v: np.ndarray
    """``(K + 1, J)`` float: speed (m/s)."""
    in_path: np.ndarray
    """``(K + 1, J)`` bool: overlaps the ego's lane."""
    a_now: np.ndarray
    """``(J,)`` float: acceleration over the step before the prediction (m/s^2)."""


class Branches(NamedTuple):
    """What a decision's tree simulates: ``R`` spines from the decision instant and ``B``
    rollouts, each off a spine at a planner step (a :class:`~warnsim.planner.search.RootBatch`).
    Behaviours are the codes of :mod:`warnsim.modes` (``SAFE_B`` ... ``AEB_B``)."""

    spine_sched: np.ndarray
    """``(R, K)`` int8: each spine's behaviour at each simulation step."""
    roll_root: np.ndarray
    """``(B,)`` int64: the spine (row) each rollout starts from."""
    roll_step: np.ndarray
    """``(B,)`` int64: the planner step at which it starts."""
    roll_sched: np.ndarray
    """``(B, K)`` int8: its behaviours from its own start."""
    spine_same: np.ndarray
    """``(R,)`` int64: an earlier spine whose trajectory this one is step for step (it differs
    only in a parameter it never reads: a BRAKE deceleration where it never brakes), copied
    instead of simulated, or -1."""
    roll_same: np.ndarray
    """``(B,)`` int64: the same for the rollouts."""
    roll_parent: np.ndarray
    """``(B,)`` int64: the branch whose first steps a rollout repeats (the same behaviours
    from the same state): -1 its spine, else an earlier rollout of its spine from the same
    step."""
    roll_shared: np.ndarray
    """``(B,)`` int64: how many steps from its start it repeats them (0: none; never through
    an ``AEB_B`` step, whose hand-back state a rollout starts afresh)."""


class Outcomes(NamedTuple):
    """What each warning does on a decision's tree (the transition model along the spines)."""

    roll_prob: np.ndarray
    """``(B, W)`` float: probability of rollout ``b``'s outcome under each warning at its
    step."""
    stay_prob: np.ndarray
    """``(R, H, W)`` float: probability that warning ``w`` leaves the spine's mode unchanged
    at planner step ``t``."""


class SearchSettings(NamedTuple):
    """The searcher's numbers that every decision shares (``planner.*``, ``reward.*``)."""

    every: int
    """Simulation steps per planner step."""
    horizon: int
    """Planner steps ``H`` of the tree."""
    gamma: float
    """Discount per planner step."""
    penalty: float
    """The collision penalty, charged once per branch (reward units, > 0)."""
    costs: np.ndarray
    """``(W,)`` float: each warning's cost (reward units, <= 0; the last one the take-over)."""


# The helpers of the innermost loop take the arrays they read one by one, not the whole
# Predicted: a call that is not inlined copies every array of a named tuple argument, and
# these run twice per simulation step of every branch (measured: a few per cent of a
# decision's simulation).


@njit(helper=True)
def leader_index(front: np.ndarray, rear: np.ndarray, in_path: np.ndarray, k: int, x: float
                 ) -> tuple[int, float]:
    """(index, bumper gap) of the nearest predicted vehicle in the path at step ``k`` ahead of
    an ego front at ``x`` (m; the arrays :class:`Predicted`'s); ``(-1, inf)`` when the path
    is free."""
    gap = math.inf
    lead = -1
    for j in range(front.shape[1]):
        if in_path[k, j] and front[k, j] > x:
            g = rear[k, j] - x
            if g < gap:
                gap = g
                lead = j
    return lead, gap


@njit(helper=True)
def leader_accel(vp: np.ndarray, a_now: np.ndarray, j: int, k: int, dt: float) -> float:
    """The acceleration over the last step of predicted vehicle ``j`` at step ``k`` (m/s^2;
    ``a_now`` at k = 0, as measured; 0 for no vehicle)."""
    if j < 0:
        return 0.0
    return a_now[j] if k == 0 else (vp[k, j] - vp[k - 1, j]) / dt


@njit(helper=True)
def _takes_over(roll_sched: np.ndarray, b: int, n: int) -> bool:
    """Whether rollout ``b``'s first ``n`` behaviours are all the AEB's (a take-over's)."""
    for c in range(n):
        if roll_sched[b, c] != AEB_B:
            return False
    return n > 0


@njit
def _simulate_tree(x0: float, v0: float, a0: float, tree: Branches, pred: Predicted,
                   params: np.ndarray, settings: SearchSettings
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Rewards per planner step and first contact step of every spine and rollout.

    The ego starts at front ``x0`` (m), speed ``v0`` (m/s) with ``a0`` (m/s^2) applied over
    the last step; ``params`` ``(R, P)``: each spine's parameter row (its rollouts use it
    too). Returns ``(spine_rew (R, H), spine_coll (R,), roll_rew (B, H), roll_coll (B,))``
    where a contact step ``c`` means contact at the state after simulation step ``c`` (-1:
    none).

    A step: under ``AEB_B`` the AEB's command, jerk-limited from the branch's last applied
    acceleration, until :func:`warnsim.aeb.aeb_released` hands back (then SAFE); under SAFE
    the driver's car following (the IDM, or the IDM with the CAH); under BLIND the free-road
    IDM; under BRAKE the row's ``a_decelerate``; the driver's jerk limit, the vehicle's
    limits, SUMO's integration, ``R_traj``, and the contact check at the new state.

    All branches advance together, one simulation step of every live branch at a time
    (spines from step 0, a rollout from its start step until its contact), with the step
    written out once in this loop (as a function it took the prediction's arrays by value,
    twice a step: measured on the paper's decisions, 59 us a tree branch by branch through
    the function, 33 us swept inline). The leader that a
    step's contact check finds at the new state is the one the branch's next step acts on
    (the same scan at the same step and position), so it is kept, not searched again. A
    rollout whose first steps repeat its spine's behaviours or an earlier sibling's
    (:attr:`Branches.roll_parent`, ``roll_shared``: the same behaviours from the same state)
    copies those steps. A take-over's rollout (the AEB to its end) whose AEB hands back at
    its first step drives SAFE from its spine's state from then on: where the spine itself is
    SAFE from there to the end (and had no contact before), that is the spine's own
    trajectory, whose rewards and contact it takes instead of simulating them (a SAFE
    root's take-over rollouts are half its tree's steps; measured on 96 trees of the
    paper's decisions: 24 us a tree, now 18). Each branch still gets exactly its own
    operations in its own order: every number is the one a branch-by-branch loop gives
    (``tests/test_search.py``).
    """
    every, horizon = settings.every, settings.horizon
    spine_sched, roll_sched, roll_root, roll_step = tree.spine_sched, tree.roll_sched, \
        tree.roll_root, tree.roll_step
    spine_same, roll_same = tree.spine_same, tree.roll_same
    roll_parent, roll_shared = tree.roll_parent, tree.roll_shared
    front, rear, vp, in_path, a_now = pred.front, pred.rear, pred.v, pred.in_path, pred.a_now
    n_roots, n_steps = spine_sched.shape
    n_roll = roll_sched.shape[0]
    n_br = n_roots + n_roll  # branch i: spine i (i < R), else rollout i - R
    xs = np.empty((n_roots, n_steps + 1))  # the spines' states, where rollouts start
    vs = np.empty((n_roots, n_steps + 1))
    acc = np.empty((n_roots, n_steps + 1))  # applied acceleration of the step before
    spine_rew = np.zeros((n_roots, horizon))
    spine_coll = np.full(n_roots, -1, dtype=np.int64)
    roll_rew = np.zeros((n_roll, horizon))
    roll_coll = np.full(n_roll, -1, dtype=np.int64)
    bx = np.empty(n_br)
    bv = np.empty(n_br)
    ba = np.empty(n_br)
    bon = np.ones(n_br, dtype=np.bool_)
    lead = np.empty(n_br, dtype=np.int64)  # the leader at the branch's present state
    lgap = np.empty(n_br)
    # each branch's last step (what a rollout that repeats it copies), and who repeats whom
    o_rew = np.empty(n_br)
    o_hit = np.empty(n_br, dtype=np.bool_)
    parent = np.full(n_roll, -1, dtype=np.int64)
    shared_to = np.zeros(n_roll, dtype=np.int64)  # the step from which it is its own
    live = np.empty(n_br, dtype=np.int64)
    src = np.empty(n_roots, dtype=np.int64)  # the spine whose states a row's rollouts take
    n_live = 0
    for r in range(n_roots):
        src[r] = spine_same[r] if spine_same[r] >= 0 else r
        xs[r, 0] = x0
        vs[r, 0] = v0
        acc[r, 0] = a0
        if src[r] == r:
            bx[r] = x0
            bv[r] = v0
            ba[r] = a0
            lead[r], lgap[r] = leader_index(front, rear, in_path, 0, x0)
            live[n_live] = r
            n_live += 1
    has_child = np.zeros(n_roll, dtype=np.bool_)  # a rollout another repeats
    for b in range(n_roll):
        if roll_shared[b] > 0:
            p = roll_parent[b]
            if p < 0:
                parent[b] = src[roll_root[b]]
            elif roll_same[p] < 0:
                parent[b] = n_roots + p
                has_child[p] = True
            if parent[b] >= 0:
                shared_to[b] = roll_step[b] * every + roll_shared[b]
    # a take-over's rollout that hands back at its first step drives SAFE from its spine's
    # state, which is its spine's own trajectory where the spine is SAFE from there to the
    # end: its rewards and contact are the spine's (copied at the end, not simulated)
    safe_from = np.empty(n_roots, dtype=np.int64)  # the step from which a spine is SAFE
    for r in range(n_roots):
        f = n_steps
        while f > 0 and spine_sched[r, f - 1] == SAFE_B:
            f -= 1
        safe_from[r] = f
    follows = np.full(n_roll, -1, dtype=np.int64)  # the spine a rollout is, from its start
    order = np.empty(n_roll, dtype=np.int64)  # the rollouts by start step (in their order
    at = 0  # among equals: a stable sort, by counting)
    for t in range(horizon):
        for b in range(n_roll):
            if roll_step[b] == t:
                order[at] = b
                at += 1
    nxt = 0
    for k in range(n_steps):
        while nxt < n_roll and roll_step[order[nxt]] * every == k:
            b = order[nxt]
            nxt += 1
            if roll_same[b] >= 0:
                continue
            s = src[roll_root[b]]
            i = n_roots + b
            bx[i] = xs[s, k]
            bv[i] = vs[s, k]
            ba[i] = acc[s, k]
            lead[i], lgap[i] = leader_index(front, rear, in_path, k, bx[i])
            r = roll_root[b]
            if s == r and safe_from[s] <= k and spine_coll[s] < 0 and not has_child[b] \
                    and roll_shared[b] == 0 and _takes_over(roll_sched, b, n_steps - k):
                j = lead[i]
                if aeb_released(bv[i], lgap[i], vp[k, j] if j >= 0 else 0.0,
                                params[r, P_AEB_RELEASE_THW]):
                    follows[b] = s
                    continue
            live[n_live] = i
            n_live += 1
        t = k // every  # the planner step (once per step: an integer division is slow)
        kept = 0
        for li in range(n_live):
            i = live[li]
            if i >= n_roots and k < shared_to[i - n_roots]:  # its parent's step, just made
                pb = parent[i - n_roots]
                rew, hit = o_rew[pb], o_hit[pb]
                o_rew[i], o_hit[i] = rew, hit
                roll_rew[i - n_roots, t] += rew
                if hit:
                    roll_coll[i - n_roots] = k
                    continue
                # (not the AEB's state: the shared steps have none, and a rollout's own
                # starts afresh)
                bx[i], bv[i], ba[i], lead[i], lgap[i] = bx[pb], bv[pb], ba[pb], lead[pb], \
                    lgap[pb]
                live[kept] = i
                kept += 1
                continue
            if i < n_roots:
                r = i
                behaviour = spine_sched[r, k]
            else:
                r = roll_root[i - n_roots]
                behaviour = roll_sched[i - n_roots, k - roll_step[i - n_roots] * every]
            x, v, a_prev, on, j, gap = bx[i], bv[i], ba[i], bon[i], lead[i], lgap[i]
            dt = params[r, P_DT]
            # the AEB's hand-back, then the step
            v_lead = vp[k, j] if j >= 0 else 0.0
            if behaviour == AEB_B and on and aeb_released(v, gap, v_lead,
                                                          params[r, P_AEB_RELEASE_THW]):
                on = False
            if behaviour == AEB_B and not on:
                behaviour = SAFE_B
            if behaviour == AEB_B:
                a = aeb_accel_of(a_prev, v, gap, v_lead, leader_accel(vp, a_now, j, k, dt),
                                 (params[r, P_AEB_DECEL_MAX], params[r, P_AEB_JERK_MAX],
                                  params[r, P_AEB_MARGIN], params[r, P_AEB_DECEL_MARGIN],
                                  params[r, P_AEB_DT]))  # aeb_accel's numbers
            else:
                coeffs = (params[r, P_V0], params[r, P_T], params[r, P_S0], params[r, P_A],
                          params[r, P_B], params[r, P_DELTA])
                if behaviour == SAFE_B:
                    if params[r, P_CAH] > 0.0:
                        a = idm_cah_scalar(v, v_lead, gap, leader_accel(vp, a_now, j, k, dt),
                                           coeffs, params[r, P_COOLNESS])
                    else:
                        a = idm_scalar(v, v_lead, gap, coeffs)
                elif behaviour == BLIND_B:
                    a = idm_scalar(v, v, math.inf, coeffs)
                else:
                    a = params[r, P_A_DECELERATE]
                a = max(a, a_prev - params[r, P_JERK_MAX] * dt)  # the driver's jerk limit
            lo = max(-params[r, P_DECEL_MAX], -v / dt)
            a = min(max(a, lo), params[r, P_ACCEL_MAX])
            v1 = max(v + a * dt, 0.0)
            x1 = x + 0.5 * (v + v1) * dt
            applied = (v1 - v) / dt
            rew = -params[r, P_W_V] * (v - params[r, P_V_DESIRE]) ** 2 \
                - params[r, P_W_ACC] * applied * applied
            j1, gap1 = leader_index(front, rear, in_path, k + 1, x1)
            hit = gap1 < 0.0
            o_rew[i], o_hit[i] = rew, hit
            a1 = (v1 - v) / dt
            if i < n_roots:
                xs[r, k + 1] = x1
                vs[r, k + 1] = v1
                acc[r, k + 1] = a1
                if spine_coll[r] < 0:
                    spine_rew[r, t] += rew
                    if hit:
                        spine_coll[r] = k
            else:
                roll_rew[i - n_roots, t] += rew
                if hit:
                    roll_coll[i - n_roots] = k
                    continue
            bx[i], bv[i], ba[i], bon[i], lead[i], lgap[i] = x1, v1, a1, on, j1, gap1
            live[kept] = i
            kept += 1
        n_live = kept
    for b in range(n_roll):
        s = follows[b]
        if s >= 0:
            for t in range(roll_step[b], horizon):
                roll_rew[b, t] = spine_rew[s, t]
            roll_coll[b] = spine_coll[s]
    for r in range(n_roots):
        if src[r] != r:
            spine_rew[r] = spine_rew[src[r]]
            spine_coll[r] = spine_coll[src[r]]
    for b in range(n_roll):
        if roll_same[b] >= 0:
            roll_rew[b] = roll_rew[roll_same[b]]
            roll_coll[b] = roll_coll[roll_same[b]]
    return spine_rew, spine_coll, roll_rew, roll_coll


@njit
def rollout_returns(roll_rew: np.ndarray, roll_coll: np.ndarray, roll_step: np.ndarray,
                    every: int, gamma: float, penalty: float) -> np.ndarray:
    """Discounted return of each rollout from its own start step, penalty included."""
    n_roll, horizon = roll_rew.shape
    out = np.zeros(n_roll)
    for b in range(n_roll):
        t0 = roll_step[b]
        g = 0.0
        disc = 1.0
        for t in range(t0, horizon):
            g += disc * roll_rew[b, t]
            disc *= gamma
        if roll_coll[b] >= 0:
            g -= penalty * gamma ** (roll_coll[b] // every - t0)
        out[b] = g
    return out


@njit
def _back_propagate(spine_rew: np.ndarray, spine_coll: np.ndarray, roll_coll: np.ndarray,
                    returns: np.ndarray, tree: Branches, outcomes: Outcomes,
                    settings: SearchSettings
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Eq. 10 backward along each spine (algorithm 3).

    ``spine_rew``, ``spine_coll``, ``roll_coll``: :func:`_simulate_tree`'s (``roll_coll``:
    each rollout's contact step, -1: none); ``returns``: :func:`rollout_returns`'. Returns
    ``Q`` ``(R, W)`` at the root, the warning sequence ``(R, H)`` that backward induction
    picks along each spine (ties: the less severe warning), the risk ``(R, W)``: the
    probability of a contact within the horizon when ``w`` is issued at the root and the
    best sequence *without a take-over* (the last warning is the take-over) follows, and that
    sequence ``(R, H)`` (its first entry: the best first warning but a take-over). A spine
    node at or after the spine's contact has value 0.
    """
    roll_root, roll_step = tree.roll_root, tree.roll_step
    roll_prob, stay_prob = outcomes.roll_prob, outcomes.stay_prob
    every, gamma, penalty, costs = settings.every, settings.gamma, settings.penalty, \
        settings.costs
    n_roots, horizon = spine_rew.shape
    n_w = costs.shape[0]
    branch = np.zeros((n_roots, horizon, n_w))
    branch_risk = np.zeros((n_roots, horizon, n_w))
    for b in range(roll_root.shape[0]):
        hit_b = 1.0 if roll_coll[b] >= 0 else 0.0
        for w in range(n_w):
            branch[roll_root[b], roll_step[b], w] += roll_prob[b, w] * returns[b]
            branch_risk[roll_root[b], roll_step[b], w] += roll_prob[b, w] * hit_b
    q_root = np.zeros((n_roots, n_w))
    risk_root = np.zeros((n_roots, n_w))
    seq = np.zeros((n_roots, horizon), dtype=np.int64)
    warn_seq = np.zeros((n_roots, horizon), dtype=np.int64)
    for r in range(n_roots):
        c = spine_coll[r]
        for only_warnings in (False, True):
            n_a = n_w - 1 if only_warnings else n_w
            value = 0.0
            risk = 0.0
            for t in range(horizon - 1, -1, -1):
                if c >= 0 and c < t * every:  # contact before this node: the episode is over
                    value = 0.0
                    risk = 0.0
                    continue
                r_t = spine_rew[r, t]
                ahead = risk
                if c >= 0 and c // every == t:
                    r_t -= penalty
                    ahead = 1.0
                best = -math.inf
                best_w = 0
                for w in range(n_w):
                    q = costs[w] + stay_prob[r, t, w] * (r_t + gamma * value) + branch[r, t, w]
                    if t == 0:
                        if only_warnings:
                            risk_root[r, w] = stay_prob[r, t, w] * ahead + branch_risk[r, t, w]
                        else:
                            q_root[r, w] = q
                    if w < n_a and q > best:
                        best = q
                        best_w = w
                value = best
                risk = stay_prob[r, t, best_w] * ahead + branch_risk[r, t, best_w]
                if only_warnings:
                    warn_seq[r, t] = best_w
                else:
                    seq[r, t] = best_w
    return q_root, seq, risk_root, warn_seq


# The entries from Python. They take each named tuple as the plain tuple of its fields
# (``tuple(nt)``) and name it again inside: numba's dispatcher types a namedtuple argument on
# every call by encoding its class name and each field name (about 0.5 us a named tuple here,
# measured), a plain tuple by its items alone, as fast as positional arguments.


@njit
def simulate_tree(x0: float, v0: float, a0: float, tree_fields: tuple, pred_fields: tuple,
                  params: np.ndarray, settings_fields: tuple
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Rewards per planner step and first contact step of every spine and rollout
    (:func:`_simulate_tree`); ``tree_fields``, ``pred_fields``, ``settings_fields``: the
    fields of a :class:`Branches`, a :class:`Predicted`, a :class:`SearchSettings`."""
    return _simulate_tree(x0, v0, a0, Branches(*tree_fields), Predicted(*pred_fields), params,
                          SearchSettings(*settings_fields))


@njit
def search_tree(x0: float, v0: float, a0: float, tree_fields: tuple, outcomes_fields: tuple,
                pred_fields: tuple, params: np.ndarray, settings_fields: tuple
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A decision's whole tree in one call: :func:`_simulate_tree`, :func:`rollout_returns`
    and :func:`_back_propagate`; returns ``Q`` ``(R, W)``, the spines' warning sequences, the
    risk ``(R, W)`` and the warnings-only sequences it follows. ``tree_fields``,
    ``outcomes_fields``, ``pred_fields``, ``settings_fields``: the fields of a
    :class:`Branches`, an :class:`Outcomes`, a :class:`Predicted`, a :class:`SearchSettings`;
    the ego starts at front ``x0`` (m), speed ``v0`` (m/s) with ``a0`` (m/s^2) applied over
    the last step; ``params`` ``(R, P)``: each spine's parameter row."""
    tree, settings = Branches(*tree_fields), SearchSettings(*settings_fields)
    spine_rew, spine_coll, roll_rew, roll_coll = _simulate_tree(
        x0, v0, a0, tree, Predicted(*pred_fields), params, settings)
    returns = rollout_returns(roll_rew, roll_coll, tree.roll_step, settings.every,
                              settings.gamma, settings.penalty)
    return _back_propagate(spine_rew, spine_coll, roll_coll, returns, tree,
                           Outcomes(*outcomes_fields), settings)
