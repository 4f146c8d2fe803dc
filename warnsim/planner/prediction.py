"""The planner's prediction model ``g`` of the other vehicles (paper eq. 5). Pure numpy.

A predictor turns the scene at a decision instant into the trajectories of the vehicles
that can be in the ego's path over the horizon, at the simulation step. The other vehicles
do not react to the ego's branch (the vehicles that could, the ones behind it, are never in
its path), so one prediction serves every branch of a decision.

- ``oracle`` (the paper's assumption of an accurate predictor): the dangerous vehicle follows
  the scenario's own script exactly as SUMO executes it (brake profile, or the continuous
  lane change at the lane-change rate); in-lane background vehicles follow SUMO's IDM with
  their own vehicle type behind the nearest predicted vehicle ahead.
- ``constant_velocity``: every candidate keeps its speed and its lateral speed (lateral
  motion stops at the outermost lane centres).
- ``constant_acceleration``: as above with the measured longitudinal acceleration, the speed
  floored at 0.

Candidates are the vehicles ahead of the ego now (front bumper ahead of the ego's). A vehicle
is in the path at a step when its body overlaps the ego's lane laterally, as in
:meth:`warnsim.scene.Scene.in_path`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from warnsim.idm import idm_scalar
from warnsim.scenario import Scenario
from warnsim.scene import DANGEROUS, Scene

TIME_EPS = 1e-9


@dataclass(frozen=True)
class Prediction:
    """Predicted candidates over ``K`` steps of ``dt``: arrays of shape ``(K + 1, J)``.

    Row 0 is the scene now. ``front``/``rear`` are bumper positions (m), ``v`` speeds (m/s),
    ``in_path`` whether the vehicle overlaps the ego's lane at that step.
    """

    dt: float
    ids: tuple[str, ...]
    front: np.ndarray
    rear: np.ndarray
    v: np.ndarray
    in_path: np.ndarray

    @property
    def steps(self) -> int:
        return self.front.shape[0] - 1

    def leader_at(self, k: int, ego_front: float) -> tuple[float, float]:
        """(bumper gap m, leader speed m/s) at step ``k`` for an ego front at ``ego_front``;
        ``(inf, nan)`` when the path is free. Plain loops: the reference for the kernels."""
        gap, v_lead = math.inf, math.nan
        for j in range(self.front.shape[1]):
            if self.in_path[k, j] and self.front[k, j] > ego_front:
                g = self.rear[k, j] - ego_front
                if g < gap:
                    gap, v_lead = g, self.v[k, j]
        return gap, v_lead


def _overlaps(scene: Scene, y: np.ndarray, width: np.ndarray) -> np.ndarray:
    return np.abs(y - scene.ego_lane_y) < 0.5 * (scene.lane_width + width)


def _lateral_limits(scene: Scene) -> tuple[float, float]:
    ys = scene.lane_ys or (scene.ego_lane_y,)
    return min(ys), max(ys)


class Predictor:
    """Base: chooses candidates and packs the arrays; subclasses move the vehicles."""

    name = "base"

    def predict(self, scene: Scene, t: float, steps: int, dt: float) -> Prediction:
        ahead = np.flatnonzero(scene.s > scene.ego_s)
        front, v, y = self._trajectories(scene, t, steps, dt, ahead)
        width = scene.width[ahead]
        in_path = _overlaps(scene, y, width[None, :])
        keep = in_path.any(axis=0)
        idx = ahead[keep]
        length = scene.length[idx]
        front = front[:, keep]
        return Prediction(dt, tuple(scene.ids[i] for i in idx), front, front - length[None, :],
                          v[:, keep], in_path[:, keep])

    def _trajectories(self, scene: Scene, t: float, steps: int, dt: float, idx: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        raise NotImplementedError


class ConstantVelocity(Predictor):
    name = "constant_velocity"
    use_acceleration = False

    def _trajectories(self, scene, t, steps, dt, idx):  # type: ignore[no-untyped-def]
        n = len(idx)
        front, v, y = (np.empty((steps + 1, n)) for _ in range(3))
        front[0], v[0], y[0] = scene.s[idx], scene.v[idx], scene.y[idx]
        acc = scene.a[idx] if self.use_acceleration else np.zeros(n)
        vy = scene.vy[idx]
        lo, hi = _lateral_limits(scene)
        for k in range(steps):
            v[k + 1] = np.maximum(v[k] + acc * dt, 0.0)
            front[k + 1] = front[k] + 0.5 * (v[k] + v[k + 1]) * dt
            y[k + 1] = np.clip(y[k] + vy * dt, lo, hi)
        return front, v, y


class ConstantAcceleration(ConstantVelocity):
    name = "constant_acceleration"
    use_acceleration = True


class Oracle(Predictor):
    """The scenario's script for the dangerous vehicle, SUMO's IDM for the others."""

    name = "oracle"

    def __init__(self, scenario: Scenario) -> None:
        self.sc = scenario
        types = {b.id: (scenario.vehicle_types[b.vtype], b.desired_speed or b.speed)
                 for b in scenario.background.vehicles}
        self._types = types

    def _trajectories(self, scene, t, steps, dt, idx):  # type: ignore[no-untyped-def]
        n = len(idx)
        front, v, y = (np.empty((steps + 1, n)) for _ in range(3))
        front[0], v[0], y[0] = scene.s[idx], scene.v[idx], scene.y[idx]
        ids = [scene.ids[i] for i in idx]
        length = scene.length[idx]
        width = scene.width[idx]
        m = self.sc.dangerous.manoeuvre
        d = ids.index(DANGEROUS) if DANGEROUS in ids else -1
        lat_rate = self.sc.lane_width / m.duration if m.type == "cut_in" else 0.0
        order = np.argsort(-front[0], kind="stable")
        for k in range(steps):
            tk = t + k * dt
            started = tk >= m.start - TIME_EPS
            y[k + 1] = y[k]
            for j in order:
                if j == d:
                    if m.type == "brake":
                        v[k + 1, j] = max(m.target_speed, v[k, j] - m.decel * dt) if started \
                            else v[k, j]
                    else:
                        v[k + 1, j] = v[k, j]
                        if started:
                            target = scene.ego_lane_y
                            step = min(lat_rate * dt, abs(target - y[k, j]))
                            y[k + 1, j] = y[k, j] + math.copysign(step, target - y[k, j])
                else:
                    vt, v0 = self._types.get(ids[j], (None, None))
                    gap, v_lead = math.inf, v[k, j]
                    for i in range(n):
                        if i != j and front[k, i] > front[k, j] and \
                                abs(y[k, i] - y[k, j]) < 0.5 * (width[i] + width[j]):
                            g = front[k, i] - length[i] - front[k, j]
                            if g < gap:
                                gap, v_lead = g, v[k, i]
                    if vt is None:  # not a background vehicle of this scenario: keep speed
                        acc = 0.0
                    else:
                        acc = idm_scalar(v[k, j], v_lead, gap, v0, vt.tau, vt.min_gap,
                                         vt.accel, vt.decel, vt.delta)
                        acc = max(acc, -vt.emergency_decel)
                    v[k + 1, j] = max(0.0, v[k, j] + acc * dt)
                front[k + 1, j] = front[k, j] + 0.5 * (v[k, j] + v[k + 1, j]) * dt
        return front, v, y


def make_predictor(name: str, scenario: Scenario) -> Predictor:
    if name == "oracle":
        return Oracle(scenario)
    if name == "constant_velocity":
        return ConstantVelocity()
    if name == "constant_acceleration":
        return ConstantAcceleration()
    raise ValueError(f"unknown predictor {name!r}; allowed: oracle, constant_velocity, "
                     "constant_acceleration")
