"""Bayesian estimate of the driver's mode (paper section IV, eqs. 6-8).

Per decision (every planner ``dt``): *model prediction* with the warning just issued
(eq. 6), then for each simulation step inside the period an *observation correction* with the
likelihood of the ego acceleration measured in that step (eq. 7) followed by the *state
transition* that runs every clock one step (eq. 8). Corrections are done in log space.

Each mode's likelihood is a Gaussian around its action mean mixed with a small uniform
outlier density over the vehicle's acceleration range (weight ``outlier_weight``). An action
that no mode explains therefore leaves the belief where it was rather than driving every
entry to zero; if the belief still degenerates (no finite weight at all), it falls back to
the configured initial belief and :attr:`BeliefFilter.n_fallbacks` counts it. Never NaN.

With ``driver_monitoring.enabled`` the correction also multiplies in the likelihood of the
driver-monitoring camera's reading (:func:`warnsim.dms.reading_log_likelihood`): ``eyes``
True (on road) or False (off road); ``None`` (a dropout, or no camera) is no evidence. The
camera and the acceleration are taken as independent given the mode.

**This driver's braking** (beyond the paper). When the model's population spreads the
BRAKE deceleration (``driver.brake_decel``), the belief is joint over the mode and that
deceleration on ``estimator.brake_decel_points`` support points (equal-probability bins of
the population: the prior). The deceleration is constant per driver, so a warning and a
clock step move the mode alone, and a correction weighs each point by how well its BRAKE
mean explains the action: after a few tenths of a second of braking the marginal over the
points sits on the driver's own (``tests/test_learned_driver.py``). With one point the filter
is the paper's, operation for operation.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from warnsim import numpy_loops
from warnsim._jit import njit
from warnsim.config import Config
from warnsim.dms import reading_log_likelihood
from warnsim.driver import LOG_SQRT_2PI, DriverModel, ModelNumbers, means3
from warnsim.modes import BLIND, SAFE, Kind, ModeSpace
from warnsim.transition import TransitionModel
from warnsim.warning import WarningLevel


class BeliefFilter:
    """Belief over the modes of ``transition.space`` (nominal ``T_D``/``T_R``), joint with
    this driver's BRAKE deceleration when ``brake_decels`` (magnitudes, m/s^2: the prior's
    support points, equally likely) has more than one point.

    :attr:`belief` is the mode marginal and :attr:`decel_weights` the deceleration marginal;
    :attr:`joint` ``(K, n)`` the joint (``None`` with one point); :attr:`brake_grid` the BRAKE
    acceleration of each point (``model.a_decelerate`` when there is one).
    """

    def __init__(self, model: DriverModel, transition: TransitionModel, sigma: float,
                 initial: dict[str, float], outlier_weight: float = 0.0,
                 monitor: np.ndarray | None = None,
                 brake_decels: Sequence[float] = ()) -> None:
        self.model = model
        self.transition = transition
        self.space: ModeSpace = transition.space
        self.sigma = sigma
        self.initial = np.zeros(len(self.space))
        self.initial[self.space.index[BLIND]] = initial.get("blind", 0.0)
        self.initial[self.space.index[SAFE]] = initial.get("safe", 0.0)
        if not math.isclose(self.initial.sum(), 1.0, abs_tol=1e-9):
            raise ValueError("initial belief must sum to 1")
        self.belief = self.initial.copy()
        grid = sorted({float(d) for d in brake_decels})
        self.brake_grid = (np.array([-d for d in grid]) if len(grid) > 1
                           else np.array([model.a_decelerate]))
        k = len(self.brake_grid)
        self.decel_prior = np.full(k, 1.0 / k)
        self.decel_weights = self.decel_prior.copy()
        self.joint: np.ndarray | None = (np.outer(self.decel_prior, self.initial) if k > 1
                                         else None)
        self.monitor = monitor  # (2, n) log P(off | mode), log P(on | mode); None: no camera
        self.just_expired = np.zeros(len(self.space))
        self.joint_just_expired = np.zeros((k, len(self.space)))
        self.n_fallbacks = 0
        self._last_delay, self._expire_to = _last_delays(self.space)
        eps = float(outlier_weight)
        self._log_norm = float(np.log(sigma))  # gaussian_loglik's, once
        self._log_keep = math.log1p(-eps)
        self._log_outlier = (math.log(eps) - math.log(model.accel_max + model.decel_max)
                             if eps > 0 else -math.inf)
        # LIK_FIELDS but the std (read at each step, as log_likelihood does)
        self._lik = (self._log_norm, float(LOG_SQRT_2PI), self._log_keep,
                     float(self._log_outlier))
        # the one-call step's buffers (numpy's loops in a kernel), where it runs
        table = numpy_loops.loops()
        self._work = (numpy_loops.work_array(table)
                      if table is not None and len(self.space) <= PAIRWISE_BLOCK else None)
        if self._work is not None:
            self._work[numpy_loops.SPARE] = int(self._expire_to is not None)
            self._scratch = np.empty((3, len(self.space)))
            self._space_arrays = (self.space.behaviour, self.space.advance, self._last_delay)

    @classmethod
    def from_config(cls, cfg: Config, model: DriverModel, space: ModeSpace) -> BeliefFilter:
        b = cfg.estimator.initial_belief
        dms = cfg.driver_monitoring
        monitor = reading_log_likelihood(dms, space) if dms.enabled else None
        return cls(model, TransitionModel.cached(cfg.model_transition, space),
                   cfg.driver.likelihood_sigma, {"blind": b.blind, "safe": b.safe},
                   cfg.estimator.outlier_weight, monitor, brake_decel_grid(cfg))

    @property
    def learns_driver(self) -> bool:
        """Whether the belief carries this driver's BRAKE deceleration (more than one point)."""
        return self.joint is not None

    def decel_summary(self) -> tuple[float, float]:
        """(mean, std) of the belief over this driver's BRAKE deceleration magnitude, m/s^2."""
        d = -self.brake_grid
        mean = float(self.decel_weights @ d)
        return mean, math.sqrt(max(float(self.decel_weights @ (d - mean) ** 2), 0.0))

    def _set_joint(self, joint: np.ndarray) -> None:
        self.joint = joint
        self.belief = joint.sum(axis=0)
        self.decel_weights = joint.sum(axis=1)

    def predict(self, warning: WarningLevel) -> None:
        """Eq. 6: ``b^-(pi) = sum_pi' T(pi', w) b(pi')`` (for every deceleration point)."""
        if self.joint is not None:
            self._set_joint(self.transition.predict(self.joint, warning))
            return
        self.belief = self.transition.predict(self.belief, warning)

    def log_likelihood(self, v: float, gap: float, v_lead: float, a_obs: float,
                       a_lead: float = 0.0, a_prev: float | None = None) -> np.ndarray:
        """Log of the (outlier-mixed) likelihood of ``a_obs`` under every mode (``a_lead``:
        the leader's acceleration, ``a_prev``: the ego's of the step before, for the models
        that use them)."""
        means3 = self.model.behaviour_means_scalar(v, gap, v_lead, a_lead, a_prev)
        # per behaviour (a mode's likelihood is its behaviour's), gaussian_loglik's
        # operations in plain floats: the same values as on the modes' array
        sigma, norm, keep = self.sigma, self._log_norm, self._log_keep
        gauss = []
        for m in means3:
            z = (a_obs - m) / sigma
            gauss.append(-0.5 * z * z - norm - LOG_SQRT_2PI + keep)
        return np.logaddexp(np.array(gauss), self._log_outlier)[self.space.behaviour]

    def joint_log_likelihood(self, v: float, gap: float, v_lead: float, a_obs: float,
                             a_lead: float = 0.0, a_prev: float | None = None) -> np.ndarray:
        """:meth:`log_likelihood` for every deceleration point, ``(K, n)``: only BRAKE's mean
        differs between the points (each clipped and jerk-limited as the driver model does)."""
        m = self.model
        means3 = m.behaviour_means_scalar(v, gap, v_lead, a_lead, a_prev)
        brake = self.brake_grid.copy()
        if a_prev is not None and m.jerk_max < math.inf:
            brake = np.maximum(brake, a_prev - m.jerk_max * m.step_length)
        brake = np.clip(brake, max(-m.decel_max, -v / m.step_length), m.accel_max)
        means = np.empty((len(brake), 3))
        means[:, 0], means[:, 1], means[:, 2] = means3[0], means3[1], brake
        z = (a_obs - means) / self.sigma
        gauss = -0.5 * z * z - self._log_norm - LOG_SQRT_2PI + self._log_keep
        return np.logaddexp(gauss, self._log_outlier)[:, self.space.behaviour]

    def correct(self, v: float, gap: float, v_lead: float, a_obs: float, a_lead: float = 0.0,
                a_prev: float | None = None, eyes: bool | None = None) -> None:
        """Eq. 7 for one simulation step, on the scene at the start of that step; ``eyes``:
        the driver-monitoring reading of the step (``None``: none)."""
        if not math.isfinite(a_obs):
            raise ValueError(f"observed acceleration must be finite, got {a_obs!r}")
        if self.joint is not None:
            self._correct_joint(v, gap, v_lead, a_obs, a_lead, a_prev, eyes)
            return
        ll = self._with_monitor(self.log_likelihood(v, gap, v_lead, a_obs, a_lead, a_prev),
                                eyes)
        with np.errstate(divide="ignore"):  # modes of zero belief: log 0 = -inf
            logb = np.log(self.belief)
        logw = logb + ll
        top = float(logw.max())
        if not math.isfinite(top):
            self.belief = self.initial.copy()
            self.n_fallbacks += 1
            return
        w = np.exp(logw - top)
        self.belief = w / w.sum()

    def _with_monitor(self, ll: np.ndarray, eyes: bool | None) -> np.ndarray:
        """``ll`` plus the log-likelihood of the camera's reading ``eyes`` (none: as is)."""
        if eyes is None:
            return ll
        if self.monitor is None:
            raise ValueError("a driver-monitoring reading, but the filter has no camera "
                             "model (driver_monitoring.enabled is false)")
        return ll + self.monitor[int(eyes)]

    def _correct_joint(self, v: float, gap: float, v_lead: float, a_obs: float,
                       a_lead: float, a_prev: float | None, eyes: bool | None) -> None:
        ll = self._with_monitor(
            self.joint_log_likelihood(v, gap, v_lead, a_obs, a_lead, a_prev), eyes)
        joint = self.joint
        assert joint is not None  # the joint filter's path
        with np.errstate(divide="ignore"):
            logw = np.log(joint) + ll
        top = float(logw.max())
        if not math.isfinite(top):  # the mode restarts; what was learnt of the driver stays
            self.n_fallbacks += 1
            self._set_joint(np.outer(self.decel_weights, self.initial))
            return
        w = np.exp(logw - top)
        self._set_joint(w / w.sum())

    def advance(self) -> None:
        """Eq. 8 with the clocks: every BRAKE and DELAY clock runs one step.

        :attr:`just_expired` keeps the mass that reached a target from a DELAY(BLIND -> .)
        in this step: a reaction that has begun but that no action has shown yet.
        """
        if self.joint is not None:
            je = np.zeros_like(self.joint)
            # numpy's stubs refuse a tuple index for ufunc.at, which numpy takes
            np.add.at(je, (slice(None), self.space.advance[self._last_delay]),  # type: ignore[arg-type]
                      self.joint[:, self._last_delay])
            self.joint_just_expired = je
            self.just_expired = je.sum(axis=0)
            self._set_joint(self.space.advance_belief(self.joint))
            return
        self.just_expired = np.zeros(len(self.space))
        if self._expire_to is not None:  # distinct targets: each gets its one mass
            self.just_expired[self._expire_to] = self.belief[self._last_delay]
        else:
            np.add.at(self.just_expired, self.space.advance[self._last_delay],
                      self.belief[self._last_delay])
        self.belief = self.space.advance_belief(self.belief)

    def observe_step(self, v: float, gap: float, v_lead: float, a_obs: float,
                     a_lead: float = 0.0, a_prev: float | None = None,
                     eyes: bool | None = None) -> None:
        """Correction then clock advance for one simulation step."""
        if (self.joint is not None or eyes is not None or not math.isfinite(a_obs)
                or len(self.belief) > PAIRWISE_BLOCK):
            self.correct(v, gap, v_lead, a_obs, a_lead, a_prev, eyes)
            self.advance()
            return
        # the paper's filter without a camera reading: :meth:`correct` and :meth:`advance`
        # in one compiled call that runs numpy's own log, exp and product in it
        # (warnsim.numpy_loops), else in two around them; the same floats (tested)
        n = self.belief.shape[0]
        prev = math.nan if a_prev is None else a_prev
        lik = (float(self.sigma), *self._lik)
        just_expired = np.zeros(n)
        if self._work is not None:
            belief = np.empty(n)
            top = _filter_step((self.belief, belief, just_expired), self._scratch,
                               self._work, self._space_arrays, self.space.advance_matrix,
                               (a_obs, v, gap, v_lead, a_lead, prev), self.model.numbers, lik)
        else:
            with np.errstate(divide="ignore"):  # modes of zero belief: log 0 = -inf
                logb = np.log(self.belief)
            shifted = np.empty(n)
            top = _log_weights(logb, self.space.behaviour, a_obs,
                               (v, gap, v_lead, a_lead, prev), self.model.numbers, lik, shifted)
            if math.isfinite(top):
                w = np.exp(shifted)
                _normalise_expire(w, self.space.advance, self._last_delay,
                                  self._expire_to is not None, just_expired)
                belief = self.space.advance_belief(w)  # numpy's product: BLAS's order of sums
        if not math.isfinite(top):
            self.belief = self.initial.copy()
            self.n_fallbacks += 1
            self.advance()
            return
        self.just_expired = just_expired
        self.belief = belief

    def system_control(self) -> None:
        """The AEB brakes (the system's own action, not the driver's): nothing to learn from
        the step; the driver it hands back to is attentive (SAFE); what was learnt of the
        driver's braking stays."""
        self.belief = np.zeros(len(self.space))
        self.belief[self.space.index[SAFE]] = 1.0
        self.just_expired = np.zeros(len(self.space))
        if self.joint is not None:
            self._set_joint(np.outer(self.decel_weights, self.belief))
            self.joint_just_expired = np.zeros_like(self.joint)

    def joint_view(self) -> tuple[np.ndarray, np.ndarray]:
        """``(joint (K, n), just expired (K, n))``: with one point, the mode belief as one row."""
        if self.joint is None:
            return self.belief[None, :], self.just_expired[None, :]
        return self.joint, self.joint_just_expired

    def kind_probabilities(self) -> dict[str, float]:
        """Belief summed per kind: SAFE, BLIND, BRAKE, DELAY."""
        out: dict[str, float] = {}
        for m, p in zip(self.space.modes, self.belief, strict=True):
            out[m.kind.name] = out.get(m.kind.name, 0.0) + float(p)
        return out


def _last_delays(space: ModeSpace) -> tuple[np.ndarray, np.ndarray | None]:
    """The DELAY(BLIND -> .) modes at their last step and their targets (``None`` when two
    share one), kept per mode space (immutable; read-only arrays shared by the filters)."""
    hit = _LAST_DELAYS.get(id(space))
    if hit is not None and hit[0] is space:
        return hit[1], hit[2]
    last = np.array([i for i, m in enumerate(space.modes)
                     if m.kind is Kind.DELAY and m.before is Kind.BLIND and m.clock == 1],
                    dtype=np.intp)
    targets = space.advance[last]
    expire_to = targets if len(set(targets.tolist())) == len(targets) else None
    if len(_LAST_DELAYS) >= 64:
        _LAST_DELAYS.clear()
    _LAST_DELAYS[id(space)] = (space, last, expire_to)
    return last, expire_to


_LAST_DELAYS: dict[int, tuple[ModeSpace, np.ndarray, np.ndarray | None]] = {}


LIK_FIELDS = ("sigma", "log_sigma", "log_sqrt_2pi", "log_keep", "log_outlier")
"""The likelihood's numbers as :func:`_log_weights` takes them, one plain tuple in this
order: the Gaussian's std and its log, ``log sqrt(2 pi)``, ``log(1 - outlier_weight)`` and
the outlier density's log (``-inf``: none)."""


@njit
def _logaddexp(x: float, y: float) -> float:
    """numpy's ``logaddexp`` of two floats, its operations in its order (``log1p`` and
    ``exp`` of the C library, which numpy's scalar loop calls)."""
    if x == y:
        return x + math.log(2.0)
    tmp = x - y
    if tmp > 0.0:
        return x + math.log1p(math.exp(-tmp))
    if tmp <= 0.0:
        return y + math.log1p(math.exp(tmp))
    return tmp


@njit(helper=True)
def _log_weights(logb: np.ndarray, behaviour: np.ndarray, a_obs: float,
                 scene: tuple[float, float, float, float, float], m: ModelNumbers,
                 lik: tuple[float, float, float, float, float], out: np.ndarray) -> float:
    """:meth:`BeliefFilter.correct`'s log weights, ``log b + log-likelihood`` of ``a_obs``
    under each mode's behaviour mean on ``scene`` (``(v, gap, v_lead, a_lead, a_prev)``,
    ``a_prev`` NaN for none: :func:`~warnsim.driver.means3` of the model numbers ``m``;
    ``lik``: :data:`LIK_FIELDS`), minus their largest, written into ``out``; returns that
    largest (NaN when any is NaN, as numpy's ``max``; not finite: ``out`` is left
    unspecified)."""
    v, gap, v_lead, a_lead, a_prev = scene
    means = means3(v, gap, v_lead, a_lead, a_prev, m)
    sigma, norm, log_sqrt_2pi, keep, log_outlier = lik
    z0 = (a_obs - means[0]) / sigma
    z1 = (a_obs - means[1]) / sigma
    z2 = (a_obs - means[2]) / sigma
    ll = (_logaddexp(-0.5 * z0 * z0 - norm - log_sqrt_2pi + keep, log_outlier),
          _logaddexp(-0.5 * z1 * z1 - norm - log_sqrt_2pi + keep, log_outlier),
          _logaddexp(-0.5 * z2 * z2 - norm - log_sqrt_2pi + keep, log_outlier))
    n = logb.shape[0]
    top = -math.inf
    for i in range(n):
        w = logb[i] + ll[behaviour[i]]
        out[i] = w
        if math.isnan(w) or (not math.isnan(top) and w > top):
            top = w
    if not math.isfinite(top):
        return top
    for i in range(n):
        out[i] = out[i] - top
    return top


PAIRWISE_BLOCK = 128
"""The longest array numpy sums in one block of its pairwise summation (a longer one it
splits in two): the compiled filter's sum covers up to this many modes."""


@njit(helper=True)
def _block_sum(a: np.ndarray) -> float:
    """numpy's pairwise sum of ``a`` (what ``a.sum()`` of a contiguous float array computes)
    for at most :data:`PAIRWISE_BLOCK` elements, its additions in its order (not recursive:
    numba's cache cannot hold a recursive function)."""
    n = a.shape[0]
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[i]
        return res
    r0, r1, r2, r3, r4, r5, r6, r7 = a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7]
    i = 8
    while i < n - (n % 8):
        r0 += a[i]
        r1 += a[i + 1]
        r2 += a[i + 2]
        r3 += a[i + 3]
        r4 += a[i + 4]
        r5 += a[i + 5]
        r6 += a[i + 6]
        r7 += a[i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[i]
        i += 1
    return res


@njit(helper=True)
def _normalise_expire(w: np.ndarray, advance: np.ndarray, last_delay: np.ndarray,
                      distinct: bool, just_expired: np.ndarray) -> None:
    """The end of :meth:`BeliefFilter.correct` and the start of :meth:`BeliefFilter.advance`
    in one loop: ``w / w.sum()`` in place (at most :data:`PAIRWISE_BLOCK` modes), then the
    mass each DELAY(BLIND -> .) reaching its end hands on, into ``just_expired`` (zeros)."""
    n = w.shape[0]
    total = _block_sum(w)
    for i in range(n):
        w[i] = w[i] / total
    for k in range(last_delay.shape[0]):
        i = last_delay[k]
        if distinct:
            just_expired[advance[i]] = w[i]
        else:
            just_expired[advance[i]] += w[i]


@njit(helper=True)
def _filter_step(beliefs: tuple[np.ndarray, np.ndarray, np.ndarray], scratch: np.ndarray,
                 work: np.ndarray, space: tuple[np.ndarray, np.ndarray, np.ndarray],
                 advance_matrix: np.ndarray, obs: tuple[float, float, float, float, float,
                                                        float],
                 m: ModelNumbers, lik: tuple[float, float, float, float, float]) -> float:
    """:meth:`BeliefFilter.observe_step` of the paper's filter in one call: numpy's ``log`` of
    the belief, :func:`_log_weights`, numpy's ``exp``, :func:`_normalise_expire` and numpy's
    ``w @ advance_matrix`` (:mod:`warnsim.numpy_loops`: numpy's own loops, so numpy's bits).

    ``beliefs``: (the belief, the next belief, just expired (zeros)), the last two written;
    ``scratch`` (3, n); ``work``: :func:`~warnsim.numpy_loops.work_array`, its spare slot 1
    when each last DELAY(BLIND -> .) has its own target; ``space``: the mode space's
    behaviour codes, its advance and the last delays; ``obs``: ``(a_obs, v, gap, v_lead,
    a_lead, a_prev)``; ``m``, ``lik``: as :func:`_log_weights`. Returns the largest log
    weight: where it is not finite, nothing is written but the scratch."""
    belief, out, just_expired = beliefs
    behaviour, advance, last_delay = space
    logb, shifted, w = scratch[0], scratch[1], scratch[2]
    numpy_loops.unary(numpy_loops.LOG, belief, logb, work)
    top = _log_weights(logb, behaviour, obs[0], (obs[1], obs[2], obs[3], obs[4], obs[5]),
                       m, lik, shifted)
    if not math.isfinite(top):
        return top
    numpy_loops.unary(numpy_loops.EXP, shifted, w, work)
    _normalise_expire(w, advance, last_delay, work[numpy_loops.SPARE] == 1, just_expired)
    numpy_loops.vecmat(w, advance_matrix, out, work)
    return top


def brake_decel_grid(cfg: Config) -> tuple[float, ...]:
    """The support points (m/s^2, magnitudes) of the estimator's belief over this driver's
    BRAKE deceleration: ``estimator.brake_decel_points`` equal-probability points of the
    model's ``driver.brake_decel``; empty (BRAKE is ``driver.a_decelerate``) when that is null
    or one point is asked for."""
    pop, n = cfg.driver.brake_decel, cfg.estimator.brake_decel_points
    if pop is None or n <= 1:
        return ()
    return pop.grid(n)
