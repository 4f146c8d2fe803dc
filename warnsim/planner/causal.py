"""A causal, multi-hypothesis predictor: only what a forward radar and camera give. Pure numpy.

It never sees the scenario. It is fed the scene at every simulation step
(:meth:`CausalPredictor.update`) and keeps, per vehicle ahead:

- a Kalman filter on speed and acceleration, measuring the speed (as openpilot's radar
  tracker filters its radar tracks, ``selfdrive/controls/radard.py``: ``KF1D``); the state
  runs with a white-jerk process noise ``causal.jerk_sigma`` and a speed-measurement noise
  ``causal.speed_sigma``. On a tracked scene (``Scene.tracked``: the sensors' object list,
  whose tracker has filtered speed and acceleration already, :mod:`warnsim.tracker`) the
  state is the tracker's ``(v, a)`` as they are;
- a weight per **hypothesis** of its future longitudinal motion, updated every step by how
  well each hypothesis predicted the filtered acceleration (a Gaussian of ``causal.accel_sigma``),
  then mixed with the prior by ``causal.switch`` so that a hypothesis can always come back:

  ``decay``: the acceleration decays with a time constant ``causal.accel_tau`` (openpilot's
  ``_LEAD_ACCEL_TAU = 1.5`` s); ``constant_speed``: it keeps its speed; ``constant_accel``: it
  keeps its acceleration (a steady brake runs to a standstill); ``emergency_brake``: it brakes
  at ``causal.emergency_decel`` to a standstill.

Lateral motion continues at the measured lateral speed under every hypothesis, stopped at the
outermost lane centres (a lateral move continuing into the ego's lane).

:meth:`CausalPredictor.worlds` returns weighted predictions: one per hypothesis of the
*principal* vehicle (the one in the ego's path now) whose weight is at least
``planner.belief_floor``, the other vehicles following their own most likely hypothesis. The
searchers average Q over these worlds (the hypothesis treated as known after the first step,
as the paper's tree treats the driver's mode).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from warnsim._jit import njit
from warnsim.config import CausalParams
from warnsim.planner.prediction import Prediction, Predictor, _lateral_limits, pack
from warnsim.scene import Scene

HYPOTHESES = ("decay", "constant_speed", "constant_accel", "emergency_brake")
"""The hypotheses, in the order of their weights (the fields of ``causal.priors``)."""


@dataclass
class Track:
    """One vehicle's filter state: ``x = [v, a]`` (m/s, m/s^2), covariance ``P``, and the
    weight of each hypothesis."""

    x: np.ndarray
    P: np.ndarray
    weights: np.ndarray


@functools.lru_cache(maxsize=16)
def _kf_matrices(dt: float, jerk_sigma: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``F``, ``F.T`` and the process noise ``jerk_sigma^2 G G^T`` of :func:`kf_step`."""
    F = np.array([[1.0, dt], [0.0, 1.0]])
    G = np.array([0.5 * dt * dt, dt])
    return F, F.T, jerk_sigma**2 * np.outer(G, G)


def kf_step(x: np.ndarray, P: np.ndarray, z: float, dt: float, jerk_sigma: float,
            speed_sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """One predict-and-correct step of the speed/acceleration filter with a speed measurement
    ``z`` (m/s): ``x' = F x``, ``F = [[1, dt], [0, 1]]``, white jerk ``G = [dt^2/2, dt]``."""
    F, FT, Q = _kf_matrices(dt, jerk_sigma)
    x = F @ x
    P = F @ P @ FT + Q
    S = P[0, 0] + speed_sigma**2
    K = P[:, 0] / S
    x = x + K * (z - x[0])
    P = P - np.outer(K, P[0, :])
    return x, P


def hypothesis_accels(v: float, a: float, dt: float, steps: int, settings: CausalParams
                      ) -> np.ndarray:
    """``(H, steps)``: each hypothesis's acceleration over the coming steps from ``(v, a)``
    (the speed floor is applied when the trajectory is integrated)."""
    k = np.arange(steps)
    out = np.empty((len(HYPOTHESES), steps))
    out[0] = a * np.exp(-k * dt / settings.accel_tau)
    out[1] = 0.0
    out[2] = a
    out[3] = -settings.emergency_decel if v > 0.0 else 0.0
    return out


@njit(helper=True)
def _integrate(front: np.ndarray, v: np.ndarray, y: np.ndarray, acc: np.ndarray,
               vy: np.ndarray, dt: float, lo: float, hi: float) -> None:
    """Rows 1.. of ``front``, ``v``, ``y`` from row 0: each vehicle's accelerations ``acc``
    (``(n, steps)``), the speed floored at 0, the lateral speed ``vy`` stopped at ``[lo,
    hi]``; numpy's ``maximum`` and ``clip`` element by element (their NaN and tie rules), so
    the values are those of the array loop it replaced."""
    for k in range(front.shape[0] - 1):
        for j in range(front.shape[1]):
            u = v[k, j] + acc[j, k] * dt
            v[k + 1, j] = u if (u >= 0.0 or math.isnan(u)) else 0.0  # np.maximum(u, 0)
            front[k + 1, j] = front[k, j] + 0.5 * (v[k, j] + v[k + 1, j]) * dt
            w = y[k, j] + vy[j] * dt
            w = w if (math.isnan(w) or w > lo) else lo  # np.clip(w, lo, hi)
            y[k + 1, j] = w if (math.isnan(w) or w < hi) else hi


class CausalPredictor(Predictor):
    """See the module doc. One instance per episode (it keeps the tracks)."""

    name = "causal"

    def __init__(self, settings: CausalParams, step_length: float, floor: float) -> None:
        self.settings = settings
        self.floor = floor  # planner.belief_floor: a hypothesis below it is not a world
        self.dt = step_length
        self.priors = np.asarray([getattr(settings.priors, h) for h in HYPOTHESES], dtype=float)
        self.tracks: dict[str, Track] = {}
        self.principal: str | None = None

    def update(self, scene: Scene) -> None:
        """Filter the scene at one simulation step (call once per step, in order)."""
        st = self.settings
        ahead = set(np.flatnonzero(scene.s > scene.ego_s).tolist())
        for i, vid in enumerate(scene.ids):
            if i not in ahead:
                self.tracks.pop(vid, None)
                continue
            z = float(scene.v[i])
            tr = self.tracks.get(vid)
            if scene.tracked:  # the sensors' tracker has filtered the speed already
                x = np.array([z, float(scene.a[i])])
                if tr is None:
                    self.tracks[vid] = Track(x, np.zeros((2, 2)), self.priors.copy())
                    continue
                v_prev, a_prev = tr.x
                tr.x = x
                self._weigh(tr, v_prev, a_prev)
                continue
            if tr is None:
                P = np.diag([st.speed_sigma**2 + 1e-6, 4.0])
                self.tracks[vid] = Track(np.array([z, 0.0]), P, self.priors.copy())
                continue
            v_prev, a_prev = tr.x
            tr.x, tr.P = kf_step(tr.x, tr.P, z, self.dt, st.jerk_sigma, st.speed_sigma)
            self._weigh(tr, v_prev, a_prev)
        li, _, _ = scene.leader()
        self.principal = scene.ids[li] if li >= 0 else None

    def _weigh(self, tr: Track, v_prev: float, a_prev: float) -> None:
        """Bayes' rule on the hypotheses' weights from how each predicted the acceleration
        now (``tr.x[1]``) from the state a step before, then the prior mixed in."""
        st = self.settings
        # hypothesis_accels(v_prev, a_prev, dt, 1, st)[:, 0]: at k = 0 the decay's factor
        # is exp(-0) = 1 exactly
        predicted = np.array([a_prev, 0.0, a_prev,
                              -st.emergency_decel if v_prev > 0.0 else 0.0])
        loglik = -0.5 * ((tr.x[1] - predicted) / st.accel_sigma) ** 2
        w = tr.weights * np.exp(loglik - loglik.max())
        w /= w.sum()
        tr.weights = (1.0 - st.switch) * w + st.switch * self.priors

    def weights(self, vid: str) -> np.ndarray:
        tr = self.tracks.get(vid)
        return self.priors if tr is None else tr.weights

    def worlds(self, scene: Scene, t: float, steps: int, dt: float
               ) -> list[tuple[float, Prediction]]:
        """Weighted predictions (see the module doc); weights sum to 1."""
        if self.principal is None or self.principal not in self.tracks:
            return [(1.0, self._predict(scene, steps, dt, None, 0))]
        w = self.weights(self.principal)
        keep = [h for h in range(len(HYPOTHESES)) if w[h] >= self.floor]
        if not keep:
            keep = [int(np.argmax(w))]
        total = float(sum(w[h] for h in keep))
        return [(float(w[h]) / total, self._predict(scene, steps, dt, self.principal, h))
                for h in keep]

    def predict(self, scene: Scene, t: float, steps: int, dt: float) -> Prediction:
        """The most likely world."""
        return max(self.worlds(scene, t, steps, dt), key=lambda wp: wp[0])[1]

    def _predict(self, scene: Scene, steps: int, dt: float, principal: str | None,
                 hypothesis: int) -> Prediction:
        ahead = np.flatnonzero(scene.s > scene.ego_s)
        n = len(ahead)
        front, v, y = (np.empty((steps + 1, n)) for _ in range(3))
        front[0], y[0] = scene.s[ahead], scene.y[ahead]
        lo, hi = _lateral_limits(scene)
        acc = np.zeros((n, steps))
        for j, i in enumerate(ahead):
            vid = scene.ids[i]
            tr = self.tracks.get(vid)
            v0, a0 = (float(scene.v[i]), 0.0) if tr is None else (float(tr.x[0]),
                                                                     float(tr.x[1]))
            v0 = max(v0, 0.0)
            v[0, j] = v0
            h = hypothesis if vid == principal else int(np.argmax(self.weights(vid)))
            acc[j] = hypothesis_accels(v0, a0, dt, steps, self.settings)[h]
        _integrate(front, v, y, acc, scene.vy[ahead], dt, lo, hi)
        return pack(scene, ahead, front, v, y, dt)

    def describe(self) -> str:
        """The principal vehicle's hypothesis weights, for ``decisions.csv``."""
        if self.principal is None:
            return ""
        w = self.weights(self.principal)
        return f"{self.principal}:" + ";".join(f"{h}={p:.4g}" for h, p in
                                               zip(HYPOTHESES, w, strict=True))


__all__ = ["HYPOTHESES", "CausalPredictor", "hypothesis_accels", "kf_step"]
