"""The planner's prediction model ``g`` of the other vehicles (paper eq. 5). Pure numpy.

A predictor turns the scene at a decision instant into the trajectories of the vehicles
that can be in the ego's path over the horizon, at the simulation step. The other vehicles
do not react to the ego's branch (the vehicles that could, the ones behind it, are never in
its path), so one prediction serves every branch of a decision.

- ``oracle`` (the paper's assumption of an accurate predictor): the scripted vehicles follow
  the scenario's own script exactly as SUMO executes it (the
  :class:`~warnsim.script.ScriptRunner`'s semantics, compiled in
  :mod:`~warnsim.planner.oracle_kernel`; continuous lane changes at the lane-change rate);
  in-lane background vehicles follow SUMO's IDM with their own vehicle type behind the
  nearest predicted vehicle ahead.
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

from warnsim._jit import njit
from warnsim.planner import kernel, oracle_kernel
from warnsim.scenario import Scenario
from warnsim.scene import DANGEROUS, Scene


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
    a_now: np.ndarray | None = None  # (J,) measured acceleration now (m/s^2); None: zeros

    @property
    def accel_now(self) -> np.ndarray:
        """``(J,)``: each candidate's acceleration over the step before the prediction."""
        return np.zeros(self.front.shape[1]) if self.a_now is None else self.a_now

    @property
    def arrays(self) -> kernel.Predicted:
        """The arrays as the searcher's kernels take them."""
        return kernel.Predicted(self.front, self.rear, self.v, self.in_path, self.accel_now)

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

    def leader_accel_at(self, k: int, ego_front: float) -> float:
        """The acceleration over the last step of the vehicle in the path at step ``k`` (the
        measured one at k = 0; 0 when the path is free). Plain loops, as :meth:`leader_at`."""
        gap, a = math.inf, 0.0
        for j in range(self.front.shape[1]):
            if self.in_path[k, j] and self.front[k, j] > ego_front:
                g = self.rear[k, j] - ego_front
                if g < gap:
                    gap = g
                    a = float(self.accel_now[j]) if k == 0 else \
                        float((self.v[k, j] - self.v[k - 1, j]) / self.dt)
        return a


def _overlaps(scene: Scene, y: np.ndarray, width: np.ndarray) -> np.ndarray:
    return np.abs(y - scene.ego_lane_y) < 0.5 * (scene.lane_width + width)


def _lateral_limits(scene: Scene) -> tuple[float, float]:
    ys = scene.lane_ys or (scene.ego_lane_y,)
    return min(ys), max(ys)


def pack(scene: Scene, ahead: np.ndarray, front: np.ndarray, v: np.ndarray, y: np.ndarray,
         dt: float) -> Prediction:
    """The :class:`Prediction` of the candidates ``ahead`` (scene indices) from their
    trajectories ``(K + 1, len(ahead))``, keeping those that are ever in the ego's path
    (:func:`pack_reference`'s arrays, in one compiled call: tested)."""
    keep, front_k, rear_k, v_k, in_path_k = _pack(
        front, v, y, scene.width[ahead], scene.length[ahead],
        (float(scene.ego_lane_y), float(scene.lane_width)))
    idx = ahead[keep]
    return Prediction(dt, tuple(scene.ids[i] for i in idx), front_k, rear_k, v_k, in_path_k,
                      np.asarray(scene.a[idx], dtype=float))


@njit
def _pack(front: np.ndarray, v: np.ndarray, y: np.ndarray, width: np.ndarray,
          length: np.ndarray, road: tuple[float, float]
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`pack_reference`'s arithmetic: the in-path mask of every step and candidate
    (``road``: the ego's lane centre and the lane width), the candidates ever in the path
    (their columns), and their fronts, rears, speeds and masks."""
    ego_lane_y, lane_width = road
    n_k, n_j = y.shape
    in_path = np.empty((n_k, n_j), dtype=np.bool_)
    n_keep = 0
    keep = np.empty(n_j, dtype=np.int64)
    for j in range(n_j):
        half = 0.5 * (lane_width + width[j])
        ever = False
        for k in range(n_k):
            hit = abs(y[k, j] - ego_lane_y) < half
            in_path[k, j] = hit
            ever = ever or hit
        if ever:
            keep[n_keep] = j
            n_keep += 1
    front_k = np.empty((n_k, n_keep))
    rear_k = np.empty((n_k, n_keep))
    v_k = np.empty((n_k, n_keep))
    in_k = np.empty((n_k, n_keep), dtype=np.bool_)
    for c in range(n_keep):
        j = keep[c]
        for k in range(n_k):
            front_k[k, c] = front[k, j]
            rear_k[k, c] = front[k, j] - length[j]
            v_k[k, c] = v[k, j]
            in_k[k, c] = in_path[k, j]
    return keep[:n_keep].copy(), front_k, rear_k, v_k, in_k


def pack_reference(scene: Scene, ahead: np.ndarray, front: np.ndarray, v: np.ndarray,
                   y: np.ndarray, dt: float) -> Prediction:
    """:func:`pack` in numpy (its reference)."""
    width = scene.width[ahead]
    in_path = _overlaps(scene, y, width[None, :])
    keep = in_path.any(axis=0)
    idx = ahead[keep]
    length = scene.length[idx]
    front = front[:, keep]
    return Prediction(dt, tuple(scene.ids[i] for i in idx), front, front - length[None, :],
                      v[:, keep], in_path[:, keep], np.asarray(scene.a[idx], dtype=float))


class Predictor:
    """Base: chooses candidates and packs the arrays; subclasses move the vehicles."""

    name = "base"

    def update(self, scene: Scene) -> None:
        """The scene at every simulation step, in order (a causal predictor's sensor stream);
        the others predict from the scene of the decision alone."""

    def worlds(self, scene: Scene, t: float, steps: int, dt: float
               ) -> list[tuple[float, Prediction]]:
        """Weighted predictions whose weights sum to 1 (one here)."""
        return [(1.0, self.predict(scene, t, steps, dt))]

    def describe(self) -> str:
        """What the predictor believes now, for ``decisions.csv`` (empty: nothing to say)."""
        return ""

    def predict(self, scene: Scene, t: float, steps: int, dt: float) -> Prediction:
        ahead = np.flatnonzero(scene.s > scene.ego_s)
        front, v, y = self._trajectories(scene, t, steps, dt, ahead)
        return pack(scene, ahead, front, v, y, dt)

    def _trajectories(self, scene: Scene, t: float, steps: int, dt: float, idx: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        raise NotImplementedError


class ConstantVelocity(Predictor):
    name = "constant_velocity"
    use_acceleration = False

    def _trajectories(self, scene: Scene, t: float, steps: int, dt: float, idx: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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
    """The scenario's script for the scripted vehicles, SUMO's IDM for the others.

    A scripted vehicle's future comes from its :class:`~warnsim.script.ScriptRunner`'s state
    now (``Scene.scripts``), run forward by the compiled mirror of the runner
    (:func:`~warnsim.planner.oracle_kernel.oracle_trajectories`, bit-identical to the runner:
    ``tests/reference_oracle.py``), so time-started and chained manoeuvres are predicted
    exactly; a trigger still to come (a gap, a TTC, the ego's position) is
    evaluated with the ego at its current speed, and sees only the predicted candidates.
    Lateral motion goes toward the lane of the last lane change begun, at SUMO's rate
    (lane width over the lane-change duration).
    """

    name = "oracle"

    def __init__(self, scenario: Scenario) -> None:
        self.sc = scenario
        types = {b.id: (scenario.vehicle_types[b.vtype], b.desired_speed or b.speed)
                 for b in scenario.background.vehicles}
        self._types = types
        self._scripts = {DANGEROUS: scenario.dangerous.manoeuvres.manoeuvres,
                         **{v.id: v.manoeuvres.manoeuvres for v in scenario.scripted.vehicles}}
        duration = scenario.lane_change_duration
        self._lat_rate = scenario.lane_width / duration if duration else 0.0
        self._encoded = {vid: oracle_kernel.encode(m) for vid, m in self._scripts.items()}
        self._cand: dict[tuple[str, ...], tuple[np.ndarray, np.ndarray, np.ndarray,
                                                np.ndarray, np.ndarray]] = {}
        # the kernel's Road (as its plain tuple) per (lane centres, ego lane centre)
        self._roads: dict[tuple[tuple[float, ...], float], tuple] = {}

    def _candidates(self, ids: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                          np.ndarray, np.ndarray]:
        """What the kernel needs of a candidate set (cached: it changes rarely): each
        candidate's script (an index into the scripts, -1: none), the scripts (padded, their
        triggers' targets as candidate indices), their lengths, each candidate's IDM row, and
        the candidate each script belongs to."""
        out = self._cand.get(ids)
        if out is not None:
            return out
        runner = np.full(len(ids), -1, dtype=np.int64)
        scripts: list[tuple[np.ndarray, tuple[str | None, ...]]] = []
        owners: list[int] = []
        vtype = np.zeros((len(ids), len(oracle_kernel.VTYPE_FIELDS)))
        for j, vid in enumerate(ids):
            if vid in self._encoded:
                runner[j] = len(scripts)
                scripts.append(self._encoded[vid])
                owners.append(j)
            elif vid in self._types:
                vt, v0 = self._types[vid]
                vtype[j] = oracle_kernel.vtype_row(vt, v0)
        # trigger targets as candidate indices
        man, n_man = oracle_kernel.script_rows(scripts, {vid: j for j, vid in enumerate(ids)})
        out = self._cand[ids] = (runner, man, n_man, vtype, np.array(owners, dtype=np.int64))
        return out

    def _trajectories(self, scene: Scene, t: float, steps: int, dt: float, idx: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        ids = tuple(scene.ids[i] for i in idx)
        runner, man, n_man, vtype, owners = self._candidates(ids)
        front0, v0 = scene.s[idx], scene.v[idx]
        scripts = dict(scene.scripts)
        ok = oracle_kernel
        states = np.zeros((len(owners), len(ok.STATE_FIELDS)))
        for r, j in enumerate(owners):  # each runner in the state SUMO's has now
            st = scripts.get(ids[j])
            if st is not None:
                states[r, ok.S_INDEX] = st.index
                states[r, ok.S_RUNNING] = float(st.running)
                states[r, ok.S_BEGAN] = st.began
            states[r, ok.S_SPEED] = v0[j]  # commanding its current speed
        key = (scene.lane_ys, float(scene.ego_lane_y))
        road = self._roads.get(key)
        if road is None:
            road = self._roads[key] = tuple(ok.Road(
                int(self.sc.ego.lane), float(scene.ego_lane_y),
                np.array(scene.lane_ys, dtype=float), float(self._lat_rate)))
        # the fields of an oracle_kernel.Candidates and a Scripts, as plain tuples: the kernel
        # names them (building the named tuples here only to unpack them costs 0.3 us each)
        cand = (front0, v0, scene.y[idx], scene.length[idx], scene.width[idx])
        return ok.oracle_trajectories(float(t), int(steps), float(dt), float(scene.ego_s),
                                      float(scene.ego_v), cand,
                                      (runner, man, n_man, states, vtype), road)
