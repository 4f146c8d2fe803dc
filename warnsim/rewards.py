"""Rewards of paper section VI-A."""

from __future__ import annotations

import numpy as np

from warnsim.config import RewardParams


def trajectory_reward(v: np.ndarray | float, a: np.ndarray | float, p: RewardParams,
                      v_desire: float | None = None) -> np.ndarray:
    """R_traj of one 0.1 s step without the collision term: ``-w_v (v - v_d)^2 - w_acc a^2``.

    ``v`` is the speed at the start of the step (m/s), ``a`` the applied acceleration (m/s^2);
    ``v_desire`` overrides ``p.v_desire`` (``None`` in a configuration that defers it to the
    scenario). The collision term is kept apart: reports count collisions beside the reward,
    and the planner charges its own finite penalty.
    """
    vd = p.v_desire if v_desire is None else v_desire
    if vd is None:
        raise ValueError("v_desire is not resolved: pass it or set reward.v_desire")
    v = np.asarray(v, dtype=float)
    a = np.asarray(a, dtype=float)
    return -p.w_v * (v - vd) ** 2 - p.w_acc * (a * a)


def trajectory_reward_scalar(v: float, a: float, p: RewardParams) -> float:
    """:func:`trajectory_reward` of one step in plain floats (the closed loop's, every step):
    the same operations on the same scalars, so the same value to the bit: there the speed
    term is a numpy float64 squared by C's ``pow`` (as Python's ``**``), the acceleration a
    0-d array that numpy squares as ``a * a``."""
    vd = p.v_desire
    if vd is None:
        raise ValueError("v_desire is not resolved: pass it or set reward.v_desire")
    return -p.w_v * (v - vd) ** 2 - p.w_acc * (a * a)
