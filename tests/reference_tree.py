"""The searcher's simulation branch by branch, as the kernel made it before its branches were
swept together (warnsim/planner/kernel.py at 52c3fdc): the reference the sweep is held to bit
for bit (tests/test_search.py). Compiled with numba as it was, from the kernel's own helpers.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from warnsim.aeb import aeb_accel, aeb_released
from warnsim.idm import idm_cah_scalar, idm_scalar
from warnsim.modes import AEB_B, BLIND_B, SAFE_B
from warnsim.planner.kernel import (
    AEB_PARAMS_AT,
    AEB_PARAMS_END,
    P_A,
    P_A_DECELERATE,
    P_ACCEL_MAX,
    P_AEB_RELEASE_THW,
    P_B,
    P_CAH,
    P_COOLNESS,
    P_DECEL_MAX,
    P_DELTA,
    P_DT,
    P_JERK_MAX,
    P_S0,
    P_T,
    P_V0,
    P_V_DESIRE,
    P_W_ACC,
    P_W_V,
    Branches,
    Predicted,
    SearchSettings,
    leader_index,
)


@njit(cache=False, _nrt=False)
def leader(front: np.ndarray, rear: np.ndarray, vp: np.ndarray, in_path: np.ndarray, k: int,
           x: float) -> tuple[float, float]:
    """(bumper gap m, speed m/s) of the nearest predicted vehicle in the path at step ``k``
    ahead of an ego front at ``x``; ``(inf, 0)`` when the path is free."""
    j, gap = leader_index(front, rear, in_path, k, x)
    return gap, (vp[k, j] if j >= 0 else 0.0)


@njit(cache=False, _nrt=False)
def leader_accel(vp: np.ndarray, a_now: np.ndarray, j: int, k: int, dt: float) -> float:
    """The acceleration over the last step of predicted vehicle ``j`` at step ``k`` (m/s^2;
    ``a_now`` at k = 0, as measured; 0 for no vehicle)."""
    if j < 0:
        return 0.0
    return a_now[j] if k == 0 else (vp[k, j] - vp[k - 1, j]) / dt


@njit(cache=False, _nrt=False)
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


@njit(cache=False, _nrt=False)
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


@njit(cache=False)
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



@njit(cache=False)
def simulate_tree(x0: float, v0: float, a0: float, tree_fields: tuple, pred_fields: tuple,
                  params: np.ndarray, settings_fields: tuple
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_simulate_tree` from the plain tuples (the kernel's entry's form)."""
    return _simulate_tree(x0, v0, a0, Branches(*tree_fields), Predicted(*pred_fields), params,
                          SearchSettings(*settings_fields))
