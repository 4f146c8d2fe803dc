"""The filters of the sensors' tracks (:mod:`warnsim.sensors`): an interacting-multiple-model
filter on the longitudinal motion and a Kalman filter on the lateral one. Pure numpy (the
IMM's steps compiled with numba where available, ``WARNSIM_NO_JIT=1`` runs them as Python).

**Longitudinal: IMM** (H. A. P. Blom, Y. Bar-Shalom, "The interacting multiple model
algorithm for systems with Markovian switching coefficients", IEEE Trans. Automatic Control
33(8):780-783, 1988; Y. Bar-Shalom, X. R. Li, T. Kirubarajan, "Estimation with Applications
to Tracking and Navigation", Wiley 2001, sec. 11.6). Two constant-acceleration models of the
state ``(s, v, a)`` (front-bumper position, speed, acceleration in the road frame), each
driven by a white jerk (``Q = sigma^2 G G^T``, ``G = (dt^3/6, dt^2/2, dt)``): a *quiet* one
(``tracker.jerk_sigma``) for a target holding its speed or its brake, and a *manoeuvre* one
(``tracker.manoeuvre_jerk_sigma``) for the onset and the end of a brake. A track switches
between them with ``tracker.manoeuvre_switch`` per step (a Markov chain). Each step mixes the
two models' estimates by the chain, predicts each, and corrects each with the step's
measurements of ``s`` and ``v``, weighing the models by their measurements' likelihood; the
estimate reported is the models' weighted mean. A single filter must choose between lag and
noise; the IMM has both the quiet model's smoothness while the target holds and the
manoeuvre model's quick response when it changes.

**Late measurements.** A sensor's detection of ``L`` steps ago is the state of then, so the
filters run ``L`` steps behind: at step ``k`` they take the detections of step ``k - L``
(with sensors of different latencies, that of the latest; a fresher sensor's detections wait
until the filters reach their step), and the object list reports their estimate predicted on
by ``L`` steps, the models' weighted mean run forward at constant acceleration (the speed
floored at 0). So a steady target is reported where it is now, and a change shows ``L``
steps after it happens: the latency is the time a change takes to reach the object list.

**Lateral: Kalman filter** on ``(y, vy)``, constant lateral speed driven by a white lateral
acceleration of SD ``tracker.lateral_sigma``, measuring ``y``, run on to now at the
estimated lateral speed.

The speed of a prediction is floored at 0 (a stopped target does not reverse; its
acceleration is then floored at 0 too). A track starts at its first measurement with zero
acceleration and lateral speed (SDs :data:`A0_SIGMA`, :data:`VY0_SIGMA`), both models equally
likely.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from warnsim._jit import njit

if TYPE_CHECKING:
    from warnsim.config import TrackerParams

A0_SIGMA = 3.0
"""m/s^2: SD of a new track's acceleration (it starts at 0: a target seen for the first time
may be braking hard or accelerating)."""
VY0_SIGMA = 1.0
"""m/s: SD of a new track's lateral speed (it starts at 0; a lane change moves at about 1 m/s)."""
SIGMA_MIN = 0.05
"""m and m/s: the smallest measurement SD the filters assume (of position, speed and lateral
position). A measurement taken as exact leaves the filters no room for a target that changes
its acceleration (a constant-acceleration model then rings, its acceleration swinging by
several m/s^2 from step to step after a brake's onset); a real sensor resolves range to
centimetres at best. The production preset's SDs are all above it, so it acts only on
configurations with a noise-free sensor."""
VAR_MIN = SIGMA_MIN * SIGMA_MIN
MODELS = ("quiet", "manoeuvre")


@dataclass
class Track:
    """One target's filter state: the IMM's per-model ``X`` (2, 3), ``P`` (2, 3, 3) and model
    probabilities ``mu`` (2), the lateral ``xl`` (2), ``Pl`` (2, 2); the tracker's counts."""

    length: float
    width: float
    X: np.ndarray
    P: np.ndarray
    mu: np.ndarray
    xl: np.ndarray
    Pl: np.ndarray
    hits: int = 0
    confirmed: bool = False
    misses: int = 0

    def state(self) -> tuple[float, float, float, float, float]:
        """The reported ``(s, v, a, y, vy)``: the models' weighted mean."""
        x = self.mu @ self.X
        return float(x[0]), float(x[1]), float(x[2]), float(self.xl[0]), float(self.xl[1])


@njit
def imm_predict(X: np.ndarray, P: np.ndarray, mu: np.ndarray, Pi: np.ndarray,
                F: np.ndarray, Q: np.ndarray) -> None:
    """One IMM step's mixing and prediction, in place: ``mu`` becomes the predicted model
    probabilities ``Pi^T mu``."""
    M = X.shape[0]
    c = np.zeros(M)
    for j in range(M):
        for i in range(M):
            c[j] += Pi[i, j] * mu[i]
    W = np.zeros((M, M))  # the mixing weights P(model i before | model j now)
    for j in range(M):
        for i in range(M):
            W[i, j] = Pi[i, j] * mu[i] / c[j] if c[j] > 0.0 else (1.0 if i == j else 0.0)
    X0 = np.zeros((M, 3))
    P0 = np.zeros((M, 3, 3))
    for j in range(M):
        for i in range(M):
            for a in range(3):
                X0[j, a] += W[i, j] * X[i, a]
        for i in range(M):
            w = W[i, j]
            for a in range(3):
                da = X[i, a] - X0[j, a]
                for b in range(3):
                    P0[j, a, b] += w * (P[i, a, b] + da * (X[i, b] - X0[j, b]))
    for j in range(M):
        for a in range(3):
            acc = 0.0
            for b in range(3):
                acc += F[a, b] * X0[j, b]
            X[j, a] = acc
        if X[j, 1] < 0.0:  # a stopped target does not reverse
            X[j, 1] = 0.0
            if X[j, 2] < 0.0:
                X[j, 2] = 0.0
        FP = np.zeros((3, 3))
        for a in range(3):
            for b in range(3):
                acc = 0.0
                for e in range(3):
                    acc += F[a, e] * P0[j, e, b]
                FP[a, b] = acc
        for a in range(3):
            for b in range(3):
                acc = 0.0
                for e in range(3):
                    acc += FP[a, e] * F[b, e]
                P[j, a, b] = acc + Q[j, a, b]
    for j in range(M):
        mu[j] = c[j]


@njit
def imm_correct(X: np.ndarray, P: np.ndarray, mu: np.ndarray, zs: float, zv: float,
                var_s: float, var_v: float) -> None:
    """Each model corrected with a measurement ``(zs, zv)`` of the position and the speed, in
    place; the model probabilities multiplied by the measurement's likelihood under each and
    normalised (left as they are if every likelihood underflows)."""
    M = X.shape[0]
    logl = np.zeros(M)
    for j in range(M):
        # H = [[1, 0, 0], [0, 1, 0]]: H P is P's first two rows, S = H P H^T + R its top block
        hp0 = P[j, 0, :].copy()
        hp1 = P[j, 1, :].copy()
        s00 = var_s + P[j, 0, 0]
        s01 = P[j, 0, 1]
        s11 = var_v + P[j, 1, 1]
        e0 = zs - X[j, 0]
        e1 = zv - X[j, 1]
        det = s00 * s11 - s01 * s01
        for a in range(3):
            k0 = (hp0[a] * s11 - hp1[a] * s01) / det
            k1 = (hp1[a] * s00 - hp0[a] * s01) / det
            X[j, a] += k0 * e0 + k1 * e1
            for b in range(3):
                P[j, a, b] -= k0 * hp0[b] + k1 * hp1[b]
        maha = (s11 * e0 * e0 - 2.0 * s01 * e0 * e1 + s00 * e1 * e1) / det
        logl[j] = -0.5 * maha - 0.5 * math.log(det)
    top = logl.max()
    total = 0.0
    w = np.zeros(M)
    for j in range(M):
        w[j] = mu[j] * math.exp(logl[j] - top)
        total += w[j]
    if total > 0.0:
        for j in range(M):
            mu[j] = w[j] / total


class Filters:
    """The tracks' constant matrices for one step ``dt`` and the tracker's settings (any
    object with ``jerk_sigma``, ``manoeuvre_jerk_sigma``, ``manoeuvre_switch`` and
    ``lateral_sigma``)."""

    def __init__(self, dt: float, tracker: TrackerParams) -> None:
        self.dt = dt
        self.F = np.array([[1.0, dt, 0.5 * dt * dt], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
        g = np.array([dt ** 3 / 6.0, 0.5 * dt * dt, dt])
        sig = (float(tracker.jerk_sigma), float(tracker.manoeuvre_jerk_sigma))
        self.Q = np.array([q * q * np.outer(g, g) for q in sig])
        p = float(tracker.manoeuvre_switch)
        self.Pi = np.array([[1.0 - p, p], [p, 1.0 - p]])
        self.Fl = np.array([[1.0, dt], [0.0, 1.0]])
        gl = np.array([0.5 * dt * dt, dt])
        lat = float(tracker.lateral_sigma)
        self.Ql = lat * lat * np.outer(gl, gl)

    def start(self, length: float, width: float, s: float, v: float, y: float, var_s: float,
              var_v: float, var_y: float) -> Track:
        """A new track at its first measurement."""
        P1 = np.diag([max(var_s, VAR_MIN), max(var_v, VAR_MIN), A0_SIGMA ** 2])
        return Track(length, width, np.array([[s, v, 0.0], [s, v, 0.0]]), np.array([P1, P1]),
                     np.array([0.5, 0.5]), np.array([y, 0.0]),
                     np.diag([max(var_y, VAR_MIN), VY0_SIGMA ** 2]))

    def predict(self, tr: Track) -> None:
        """One step on: the IMM's mixing and prediction, the lateral filter's prediction."""
        imm_predict(tr.X, tr.P, tr.mu, self.Pi, self.F, self.Q)
        tr.xl = self.Fl @ tr.xl
        tr.Pl = self.Fl @ tr.Pl @ self.Fl.T + self.Ql

    def correct(self, tr: Track, s: float, v: float, y: float, var_s: float, var_v: float,
                var_y: float) -> None:
        """A measurement of the filters' own step (variances below :data:`VAR_MIN` taken as
        it)."""
        imm_correct(tr.X, tr.P, tr.mu, s, v, max(var_s, VAR_MIN), max(var_v, VAR_MIN))
        Pl = tr.Pl
        kl = Pl[:, 0] / (Pl[0, 0] + max(var_y, VAR_MIN))
        tr.xl = tr.xl + kl * (y - tr.xl[0])
        tr.Pl = Pl - np.outer(kl, Pl[0, :])

    def ahead(self, tr: Track, steps: int) -> tuple[float, float, float, float, float]:
        """The reported ``(s, v, a, y, vy)`` run ``steps`` steps on from the filters' step:
        the models' weighted mean at constant acceleration, the speed floored at 0 (then the
        acceleration too), the lateral position at the estimated lateral speed."""
        s, v, a, y, vy = tr.state()
        dt = self.dt
        for _ in range(steps):
            s += v * dt + 0.5 * a * dt * dt
            v += a * dt
            if v < 0.0:
                v = 0.0
                a = max(a, 0.0)
        return s, v, a, y + vy * steps * dt, vy


__all__ = ["A0_SIGMA", "MODELS", "SIGMA_MIN", "VAR_MIN", "VY0_SIGMA", "Filters", "Track",
           "imm_correct", "imm_predict"]
