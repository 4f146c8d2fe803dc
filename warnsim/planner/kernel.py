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
from warnsim.aeb import AEB_PARAMS, aeb_accel, aeb_released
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
takes)."""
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
def leader(front: np.ndarray, rear: np.ndarray, vp: np.ndarray, in_path: np.ndarray, k: int,
           x: float) -> tuple[float, float]:
    """(bumper gap m, speed m/s) of the nearest predicted vehicle in the path at step ``k``
    ahead of an ego front at ``x``; ``(inf, 0)`` when the path is free."""
    j, gap = leader_index(front, rear, in_path, k, x)
    return gap, (vp[k, j] if j >= 0 else 0.0)


@njit(helper=True)
def leader_accel(vp: np.ndarray, a_now: np.ndarray, j: int, k: int, dt: float) -> float:
    """The acceleration over the last step of predicted vehicle ``j`` at step ``k`` (m/s^2;
    ``a_now`` at k = 0, as measured; 0 for no vehicle)."""
    if j < 0:
        return 0.0
    return a_now[j] if k == 0 else (vp[k, j] - vp[k - 1, j]) / dt


@njit(helper=True)
def substep(x: float, v: float, behaviour: int, k: int, pred: Predicted, params: np.ndarray,
            a_prev: float) -> tuple[float, float, float, bool]:
    """One simulation step of one branch: (x', v', reward, contact at the new state).

    ``params`` is the branch's parameter row (:data:`PARAM_FIELDS`). ``AEB_B`` is the AEB's
    command, jerk-limited from ``a_prev`` (the branch's applied acceleration of the previous
    step, m/s^2); the caller hands back (switches to ``SAFE_B``) when
    :func:`warnsim.aeb.aeb_released` says so."""
    v0, T, s0, a_max_idm, b, delta = params[P_V0], params[P_T], params[P_S0], params[P_A], \
        params[P_B], params[P_DELTA]
    a_dec, accel_max, decel_max, dt = params[P_A_DECELERATE], params[P_ACCEL_MAX], \
        params[P_DECEL_MAX], params[P_DT]
    w_v, w_acc, v_des = params[P_W_V], params[P_W_ACC], params[P_V_DESIRE]
    front, rear, vp, in_path, a_now = pred.front, pred.rear, pred.v, pred.in_path, pred.a_now
    if behaviour == AEB_B:
        j, gap = leader_index(front, rear, in_path, k, x)
        v_lead = vp[k, j] if j >= 0 else 0.0
        a = aeb_accel(a_prev, v, gap, v_lead, leader_accel(vp, a_now, j, k, dt),
                      params[AEB_PARAMS_AT:AEB_PARAMS_END])
    else:
        if behaviour == SAFE_B:
            j, gap = leader_index(front, rear, in_path, k, x)
            v_lead = vp[k, j] if j >= 0 else 0.0
            if params[P_CAH] > 0.0:
                a = idm_cah_scalar(v, v_lead, gap, leader_accel(vp, a_now, j, k, dt),
                                   (v0, T, s0, a_max_idm, b, delta), params[P_COOLNESS])
            else:
                a = idm_scalar(v, v_lead, gap, (v0, T, s0, a_max_idm, b, delta))
        elif behaviour == BLIND_B:
            a = idm_scalar(v, v, math.inf, (v0, T, s0, a_max_idm, b, delta))
        else:
            a = a_dec
        a = max(a, a_prev - params[P_JERK_MAX] * dt)  # the driver's jerk limit
    lo = max(-decel_max, -v / dt)
    a = min(max(a, lo), accel_max)
    v1 = max(v + a * dt, 0.0)
    x1 = x + 0.5 * (v + v1) * dt
    applied = (v1 - v) / dt
    reward = -w_v * (v - v_des) ** 2 - w_acc * applied * applied
    gap1, _ = leader(front, rear, vp, in_path, k + 1, x1)
    return x1, v1, reward, gap1 < 0.0


@njit(helper=True)
def _step_branch(x: float, v: float, a_prev: float, behaviour: int, aeb_on: bool, k: int,
                 pred: Predicted, params: np.ndarray
                 ) -> tuple[float, float, float, bool, float, bool]:
    """One step of a branch with its AEB state: (x', v', reward, contact, applied a, AEB
    still on). A branch under ``AEB_B`` brakes until the AEB hands back, then acts SAFE."""
    if behaviour == AEB_B and aeb_on:
        gap, v_lead = leader(pred.front, pred.rear, pred.v, pred.in_path, k, x)
        if aeb_released(v, gap, v_lead, params[P_AEB_RELEASE_THW]):
            aeb_on = False
    b = SAFE_B if behaviour == AEB_B and not aeb_on else behaviour
    x1, v1, rew, hit = substep(x, v, b, k, pred, params, a_prev)
    return x1, v1, rew, hit, (v1 - v) / params[P_DT], aeb_on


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
    """
    every, horizon = settings.every, settings.horizon
    spine_sched, roll_sched, roll_root, roll_step = tree.spine_sched, tree.roll_sched, \
        tree.roll_root, tree.roll_step
    spine_same, roll_same = tree.spine_same, tree.roll_same
    n_roots, n_steps = spine_sched.shape
    n_roll = roll_sched.shape[0]
    xs = np.empty((n_roots, n_steps + 1))
    vs = np.empty((n_roots, n_steps + 1))
    acc = np.empty((n_roots, n_steps + 1))  # applied acceleration of the step before
    spine_rew = np.zeros((n_roots, horizon))
    spine_coll = np.full(n_roots, -1, dtype=np.int64)
    for r in range(n_roots):
        same = spine_same[r]
        if same >= 0:
            xs[r] = xs[same]
            vs[r] = vs[same]
            acc[r] = acc[same]
            spine_rew[r] = spine_rew[same]
            spine_coll[r] = spine_coll[same]
            continue
        x = x0
        v = v0
        a = a0
        on = True
        xs[r, 0] = x
        vs[r, 0] = v
        acc[r, 0] = a
        p_r = params[r]
        for k in range(n_steps):
            x, v, rew, hit, a, on = _step_branch(x, v, a, spine_sched[r, k], on, k, pred, p_r)
            xs[r, k + 1] = x
            vs[r, k + 1] = v
            acc[r, k + 1] = a
            if spine_coll[r] < 0:
                spine_rew[r, k // every] += rew
                if hit:
                    spine_coll[r] = k
    roll_rew = np.zeros((n_roll, horizon))
    roll_coll = np.full(n_roll, -1, dtype=np.int64)
    for b in range(n_roll):
        same = roll_same[b]
        if same >= 0:
            roll_rew[b] = roll_rew[same]
            roll_coll[b] = roll_coll[same]
            continue
        s0 = roll_step[b] * every
        r = roll_root[b]
        x = xs[r, s0]
        v = vs[r, s0]
        a = acc[r, s0]
        on = True
        p_r = params[r]
        for k in range(s0, n_steps):
            x, v, rew, hit, a, on = _step_branch(x, v, a, roll_sched[b, k - s0], on, k, pred,
                                                 p_r)
            roll_rew[b, k // every] += rew
            if hit:
                roll_coll[b] = k
                break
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
