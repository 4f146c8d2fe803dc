"""Longitudinal kinematics, integrated exactly as SUMO's ballistic step method does.

The ego's speed is set in SUMO every step (``vehicle.setSpeed`` with speed mode 0), so SUMO
takes ``v' = max(0, v + a dt)`` as given and advances the position by the ballistic rule
``x' = x + (v + v') / 2 * dt``. The planner's world model uses this same function, so a
noise-free episode is predicted exactly.
"""

from __future__ import annotations

import numpy as np


def step(x: np.ndarray | float, v: np.ndarray | float, a: np.ndarray | float, dt: float
         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One step of length ``dt`` (s) at acceleration ``a`` (m/s^2); broadcasts over arrays.

    Returns ``(x_next, v_next, a_applied)``: the speed is floored at 0, and ``a_applied`` is
    the acceleration that really happened, ``(v_next - v) / dt``.
    """
    v = np.asarray(v, dtype=float)
    v_next = np.maximum(v + np.asarray(a, dtype=float) * dt, 0.0)
    x_next = np.asarray(x, dtype=float) + 0.5 * (v + v_next) * dt
    return x_next, v_next, (v_next - v) / dt
