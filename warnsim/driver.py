"""Driver behaviour model (paper section III-A): action means, likelihood, ground truth.

The planner and the estimator use :class:`DriverModel` with the nominal ``T_D``/``T_R``;
the ground-truth driver of an episode uses the same model with its own drawn timings and
samples noise and transitions from its own random streams.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from warnsim._jit import njit
from warnsim.aeb import RELEASE_THW, aeb_accel, aeb_released
from warnsim.config import Config, IdmParams
from warnsim.idm import idm_accel, idm_accel_scalar, idm_cah_scalar, idm_coeffs, idm_scalar
from warnsim.modes import BLIND, SAFE, Mode, ModeSpace
from warnsim.transition import TransitionModel
from warnsim.warning import WarningLevel

LOG_SQRT_2PI = 0.5 * np.log(2.0 * np.pi)


def seconds_to_steps(seconds: float, step_length: float) -> int:
    """Whole simulation steps nearest to ``seconds`` (clocks count whole steps)."""
    return round(seconds / step_length)


CAR_FOLLOWING_FIELDS = ("cah", "coolness", "jerk_max")
"""The car-following part of the kernels' parameter vector (:meth:`DriverModel.vector`): 1
for the IDM + CAH (0: the IDM), its coolness, the jerk limit of a braking build-up (m/s^3,
``inf``: none)."""

@dataclass(frozen=True)
class DriverModel:
    """The action mean of each behaviour (SAFE, BLIND, BRAKE) on a scene.

    ``idm.v0`` is resolved (never ``None``); ``step_length`` is the simulation step (s), used to
    keep every mean physically realisable: the speed cannot go below 0 within one step, so a
    mean is never below ``-v / step_length``.
    """

    idm: IdmParams
    a_decelerate: float
    accel_max: float
    decel_max: float
    step_length: float
    cah: bool = False
    coolness: float = 0.99
    jerk_max: float = math.inf

    @classmethod
    def from_config(cls, cfg: Config, v_desire: float, step_length: float) -> DriverModel:
        v0 = cfg.idm.v0 if cfg.idm.v0 is not None else v_desire
        d = cfg.driver
        return cls(dataclasses.replace(cfg.idm, v0=v0), d.a_decelerate,
                   cfg.vehicle.accel_max, cfg.vehicle.decel_max, step_length,
                   d.car_following.value == "idm_cah", d.cah_coolness,
                   math.inf if d.jerk_max is None else d.jerk_max)

    @property
    def vector(self) -> tuple[float, float, float]:
        """``(1 if idm_cah else 0, coolness, jerk_max)`` (:data:`CAR_FOLLOWING_FIELDS`): the
        car-following part of the compiled kernels' parameter vector."""
        cah, coolness, jerk_max = (float(getattr(self, f)) for f in CAR_FOLLOWING_FIELDS)
        return (cah, coolness, jerk_max)

    def clip(self, a: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Clip to the vehicle limits and to what the speed floor allows in one step."""
        lo = np.maximum(-self.decel_max, -np.asarray(v, dtype=float) / self.step_length)
        return np.clip(a, lo, self.accel_max)

    def behaviour_means(self, v: np.ndarray | float, gap: np.ndarray | float,
                        v_lead: np.ndarray | float, a_lead: np.ndarray | float = 0.0,
                        a_prev: np.ndarray | float | None = None) -> np.ndarray:
        """Action means, shape ``(..., 3)`` in the order SAFE, BLIND, BRAKE.

        ``v`` is the ego speed (m/s), ``gap`` the bumper gap to the vehicle in the ego's path
        (m, ``np.inf`` when there is none), ``v_lead`` and ``a_lead`` that vehicle's speed and
        acceleration (the CAH's), ``a_prev`` the driver's applied acceleration of the last
        step (the jerk limit's start; ``None``: no limit); all broadcast. SAFE follows that
        vehicle with the IDM or the IDM + CAH, BLIND drives as on a free road (paper eq. 1),
        BRAKE applies ``a_decelerate`` (eq. 2); with ``jerk_max`` a mean is at most
        ``jerk_max * step_length`` below ``a_prev``.
        """
        v = np.asarray(v, dtype=float)
        if self.cah:
            p, v0 = self.idm, self.idm.v0
            assert v0 is not None  # from_config set it
            c = idm_coeffs(p, v0)
            safe = np.vectorize(lambda vv, vl, g, al: idm_cah_scalar(
                vv, vl, g, al, c, self.coolness), otypes=[float])(v, v_lead, gap, a_lead)
        else:
            safe = idm_accel(v, v_lead, gap, self.idm)
        blind = idm_accel(v, v, np.inf, self.idm)
        safe, blind = np.broadcast_arrays(safe, blind)
        brake = np.full_like(safe, self.a_decelerate)
        means = np.stack([safe, blind, brake], axis=-1)
        if a_prev is not None and math.isfinite(self.jerk_max):
            floor = np.asarray(a_prev, dtype=float) - self.jerk_max * self.step_length
            means = np.maximum(means, floor[..., None] if np.ndim(floor) else floor)
        return self.clip(means, v[..., None] if v.ndim else v)

    def behaviour_means_scalar(self, v: float, gap: float, v_lead: float, a_lead: float = 0.0,
                               a_prev: float | None = None) -> tuple[float, float, float]:
        """:meth:`behaviour_means` for one scene, in plain floats (the closed loop's hot path)."""
        v0 = self.idm.v0
        assert v0 is not None  # from_config set it
        if self.cah:
            p = self.idm
            safe = idm_cah_scalar(float(v), float(v_lead), float(gap), float(a_lead),
                                  idm_coeffs(p, v0), self.coolness)
        else:
            safe = idm_accel_scalar(v, v_lead, gap, self.idm, v0)
        blind = idm_accel_scalar(v, v, math.inf, self.idm, v0)
        brake = self.a_decelerate
        if a_prev is not None and self.jerk_max < math.inf:
            floor = a_prev - self.jerk_max * self.step_length
            safe, blind, brake = max(safe, floor), max(blind, floor), max(brake, floor)
        lo = max(-self.decel_max, -v / self.step_length)
        hi = self.accel_max
        return (min(max(safe, lo), hi), min(max(blind, lo), hi), min(max(brake, lo), hi))

    @functools.cached_property
    def numbers(self) -> ModelNumbers:
        """The model's numbers as :func:`means3` takes them (:data:`MODEL_FIELDS` order)."""
        v0 = self.idm.v0
        assert v0 is not None  # from_config set it
        c = idm_coeffs(self.idm, v0)
        return (float(c[0]), float(c[1]), float(c[2]), float(c[3]), float(c[4]), float(c[5]),
                1.0 if self.cah else 0.0, float(self.coolness), float(self.jerk_max),
                float(self.a_decelerate), float(self.decel_max), float(self.accel_max),
                float(self.step_length))


MODEL_FIELDS = ("v0", "T", "s0", "a", "b", "delta", "cah", "coolness", "jerk_max",
                "a_decelerate", "decel_max", "accel_max", "step_length")
"""The numbers of a :class:`DriverModel` as the compiled :func:`means3` takes them, one plain
tuple in this order (:attr:`DriverModel.numbers`): the IDM's (:data:`~warnsim.idm.IDM_FIELDS`),
1 for the IDM + CAH (else 0), its coolness, the jerk limit, BRAKE's deceleration, the vehicle
limits and the simulation step."""

ModelNumbers = tuple[float, float, float, float, float, float, float, float, float, float,
                     float, float, float]
"""The type of :data:`MODEL_FIELDS`' tuple."""


@njit
def _py_max(a: float, b: float) -> float:
    """Python's ``max(a, b)`` for floats, to the bit (the first of equals: ``max(-0.0, 0.0)``
    is ``-0.0``)."""
    return b if b > a else a


@njit
def _py_min(a: float, b: float) -> float:
    """Python's ``min(a, b)`` for floats, to the bit (the first of equals)."""
    return b if b < a else a


@njit
def means3(v: float, gap: float, v_lead: float, a_lead: float, a_prev: float,
           m: ModelNumbers) -> tuple[float, float, float]:
    """:meth:`DriverModel.behaviour_means_scalar` compiled (``m``: :attr:`DriverModel.numbers`;
    ``a_prev`` NaN for ``None``, which the plain form's comparisons treat alike): the same
    operations in the same order, so the same floats (tested)."""
    c = (m[0], m[1], m[2], m[3], m[4], m[5])
    if m[6] != 0.0:
        safe = idm_cah_scalar(v, v_lead, gap, a_lead, c, m[7])
    else:
        safe = idm_scalar(v, v_lead, gap, c)
    blind = idm_scalar(v, v, math.inf, c)
    brake = m[9]
    jerk_max, step_length = m[8], m[12]
    if not math.isnan(a_prev) and jerk_max < math.inf:
        floor = a_prev - jerk_max * step_length
        safe, blind, brake = _py_max(safe, floor), _py_max(blind, floor), _py_max(brake, floor)
    lo = _py_max(-m[10], -v / step_length)
    hi = m[11]
    return (_py_min(_py_max(safe, lo), hi), _py_min(_py_max(blind, lo), hi),
            _py_min(_py_max(brake, lo), hi))


@njit
def _driver_action(v: float, gap: float, v_lead: float, a_lead: float, a_prev: float,
                   behaviour: int, noise: float, m: ModelNumbers) -> float:
    """:meth:`GroundTruthDriver.act` without the AEB: the behaviour's mean plus ``noise``,
    clipped to the vehicle limits and the speed floor, as the plain form computes it."""
    means = means3(v, gap, v_lead, a_lead, a_prev, m)
    a = means[behaviour] + noise
    lo = _py_max(a, -m[10])
    return _py_min(_py_max(lo, -v / m[12]), m[11])


NOISE_BLOCK = 128
"""How many action-noise draws the ground-truth driver takes from its stream at once (one
``standard_normal(n)`` gives the same numbers in the same order as n single draws)."""


UNIFORM_BLOCK = 32
"""How many transition uniforms the ground-truth driver takes from its stream at once (the
same numbers in the same order as single draws)."""


def spawn(rng: np.random.Generator | np.random.SeedSequence, n: int
          ) -> list[np.random.Generator]:
    """``rng.spawn(n)``: the same children (its seed sequence's next ``n``, each seeding a bit
    generator of ``rng``'s kind), built directly (numpy's method costs 28 us for two, this
    17 us: an episode spawns twice). A :class:`~numpy.random.SeedSequence` stands for the
    generator ``default_rng`` would build on it (its children's the same)."""
    kind = _kind(rng)
    return [np.random.Generator(kind(s)) for s in _seeds(rng).spawn(n)]


def _kind(rng: np.random.Generator | np.random.SeedSequence) -> type[np.random.BitGenerator]:
    """The bit generator's kind of ``rng`` (``default_rng``'s for a seed sequence)."""
    return np.random.PCG64 if isinstance(rng, np.random.SeedSequence) else \
        type(rng.bit_generator)


def _seeds(rng: np.random.Generator | np.random.SeedSequence) -> np.random.SeedSequence:
    """The seed sequence of ``rng`` (itself when it is one)."""
    if isinstance(rng, np.random.SeedSequence):
        return rng
    return rng.bit_generator.seed_seq  # type: ignore[return-value]


def _ahead(draws: np.ndarray, at: int, n: int, block: int,
           draw: Callable[[int], np.ndarray]) -> tuple[np.ndarray, int]:
    """``draws`` from ``at`` on with at least ``n`` of them, and the index of the first: the
    unused ones, then as many further blocks of ``draw(block)`` as it takes."""
    left = len(draws) - at
    if left >= n:
        return draws, at
    blocks = -(-(n - left) // block)
    return np.concatenate([draws[at:], *(draw(block) for _ in range(blocks))]), 0


def gaussian_loglik(a: float | np.ndarray, means: np.ndarray, sigma: float) -> np.ndarray:
    """``log pi(a | mode)`` for a Gaussian of std ``sigma`` around each mean (broadcasts);
    ``-inf`` where it underflows (the estimator counts a belief that has no finite weight)."""
    with np.errstate(over="ignore"):
        z = (np.asarray(a, dtype=float) - means) / sigma
        return -0.5 * z * z - np.log(sigma) - LOG_SQRT_2PI


class GroundTruthDriver:
    """The simulated human: one mode, its own ``T_D``/``T_R``, noise and transition draws.

    Random streams are split from the given generator: noise and warning responses come from
    separate streams and one uniform is drawn at every decision whatever the warning, so two
    methods run with the same seed see the same noise and the same "luck" at each decision
    (common random numbers, for comparisons paired by seed).
    """

    def __init__(self, model: DriverModel, transition: TransitionModel, mode: Mode,
                 noise_sigma: float, rng: np.random.Generator | np.random.SeedSequence
                 ) -> None:
        self.model = model
        self.transition = transition
        self.space = transition.space
        self.mode = mode
        self.noise_sigma = noise_sigma
        self._rng_noise, self._rng_transition = spawn(rng, 2)
        self._noise = np.zeros(0)  # draws of the noise stream not used yet, from _noise_at
        self._noise_at = 0
        self._uniforms = np.zeros(0)  # the same for the transition stream's uniforms
        self._uniform_at = 0
        self.aeb: np.ndarray | None = None  # the AEB's parameters when a take-over is AEB
        self.aeb_active = False
        self.braking: np.ndarray = np.zeros(0)  # the parameters of the AEB braking now
        self.by_layer = False  # whether the independent layer engaged it
        self.a_prev = 0.0
        self.responds = True  # False: a non-responder, whom text, voice and alarm never reach
        self.T_D = math.nan  # this driver's reaction delay and reflex brake, s (from_config)
        self.T_R = math.nan

    @classmethod
    def from_config(cls, cfg: Config, model: DriverModel,
                    rng: np.random.Generator | np.random.SeedSequence) -> GroundTruthDriver:
        """Draw this driver from the configured population (``cfg`` is the simulated
        drivers' configuration, :attr:`Config.truth_config`; ``model`` built from it): its
        ``T_D`` and ``T_R``, whether it responds to warnings, its BRAKE deceleration. A seed
        sequence ``rng`` gives the driver of ``default_rng(rng)`` (without building it: the
        episode's, :func:`spawn`)."""
        kind = _kind(rng)
        pop_seq, rest_seq = _seeds(rng).spawn(2)
        d = cfg.driver
        # the population's stream: none where nothing it draws matters (fixed delays, no
        # non-responders: its one uniform is >= 0 whatever it is, no BRAKE deceleration to
        # draw), and no other stream depends on it
        drawn = not (d.T_D.dist == "fixed" and d.T_R.dist == "fixed"
                     and d.non_responder_share <= 0.0 and d.brake_decel is None)
        rng_pop = np.random.Generator(kind(pop_seq)) if drawn else None
        # the second only spawns: its seed sequence stands for its generator (of the default
        # kind, which spawn gives its children)
        rng_rest = rest_seq if kind is np.random.PCG64 else np.random.Generator(kind(rest_seq))
        T_D = d.T_D.sample(rng_pop)
        T_R = d.T_R.sample(rng_pop)
        responds = (float(rng_pop.random()) >= d.non_responder_share if rng_pop is not None
                    else True)
        if d.brake_decel is not None:
            model = dataclasses.replace(model, a_decelerate=-d.brake_decel.sample(rng_pop))
        space = ModeSpace.cached(seconds_to_steps(T_D, model.step_length),
                                 seconds_to_steps(T_R, model.step_length))
        mode = BLIND if d.initial_mode.value == "blind" else SAFE
        driver = cls(model, TransitionModel.cached(cfg.transition, space), mode,
                     d.action_noise_sigma, rng_rest)
        driver.T_D, driver.T_R = T_D, T_R
        driver.responds = responds
        if cfg.takeover.model.value == "aeb":
            driver.aeb = np.array(cfg.takeover.vector(model.decel_max, model.step_length))
        return driver

    @property
    def label(self) -> str:
        """What drives the ego now: ``AEB`` while the system brakes, else the mode's label."""
        return "AEB" if self.aeb_active else self.mode.label

    def warn(self, warning: WarningLevel) -> Mode:
        """Apply a warning at a decision instant: sample the new mode from T(mode, w). With
        the AEB, a take-over starts it (the driver is SAFE when it hands back) and warnings
        while it brakes reach nobody; one uniform is drawn either way (common random
        numbers)."""
        i = self._uniform_at
        if i >= len(self._uniforms):
            self._uniforms, i = self._rng_transition.random(UNIFORM_BLOCK), 0
        self._uniform_at = i + 1
        u = float(self._uniforms[i])
        if self.aeb_active:
            return self.mode
        if self.aeb is not None and warning is WarningLevel.takeover:
            self.engage(self.aeb)
            return self.mode
        if not self.responds and warning is not WarningLevel.takeover:
            return self.mode
        self.mode = self.transition.sample(self.mode, warning, u)
        return self.mode

    def engage(self, params: np.ndarray, layer: bool = False) -> None:
        """The AEB takes over with the parameter vector ``params``
        (:data:`warnsim.aeb.AEB_PARAMS`) and brakes until it hands back, to a SAFE driver (its
        braking has the driver's eyes on the road). A take-over (``layer`` false) sets the mode
        to SAFE at once (its braking ignores the driver). The independent layer (``layer``)
        keeps the driver's mode while it brakes, never brakes less than the driver does, and
        makes the driver SAFE when it hands back."""
        self.braking = params
        self.aeb_active = True
        self.by_layer = layer
        if not layer:
            self.mode = SAFE  # once handed back

    def act(self, v: float, gap: float, v_lead: float, a_lead: float = 0.0,
            seen: tuple[float, float, float] | None = None) -> float:
        """This step's acceleration (m/s^2): the mode's mean plus noise, clipped; while the AEB
        brakes, its command (no noise: a controller; ``a_lead`` is the acceleration of the
        vehicle ahead over the last step), until it hands back. ``gap``, ``v_lead``,
        ``a_lead`` are what the driver sees (the true scene); ``seen`` (gap, lead speed, lead
        acceleration) is what the car's sensors see, which the independent layer's AEB brakes
        and hands back on (default: the true ones)."""
        m = self.model
        i = self._noise_at
        if i >= len(self._noise):
            self._noise, i = self._rng_noise.standard_normal(NOISE_BLOCK), 0
        self._noise_at = i + 1
        noise = self.noise_sigma * float(self._noise[i])
        if not self.aeb_active:  # the driver drives: one compiled call
            self.a_prev = _driver_action(v, gap, v_lead, a_lead, self.a_prev,
                                         int(self.mode.behaviour), noise, m.numbers)
            return self.a_prev
        layer = self.aeb_active and self.by_layer
        sg, sv, sa = seen if (layer and seen is not None) else (gap, v_lead, a_lead)
        if self.aeb_active and aeb_released(v, sg, sv, float(self.braking[RELEASE_THW])):
            self.aeb_active = False
            if layer:
                self.mode = SAFE
                layer = False
        if self.aeb_active:
            a = aeb_accel(self.a_prev, v, sg, sv, sa, self.braking)
            if layer:  # never less than the driver brakes
                a = min(a, m.behaviour_means_scalar(v, gap, v_lead, a_lead, self.a_prev)[
                    int(self.mode.behaviour)] + noise)
        else:
            a = m.behaviour_means_scalar(v, gap, v_lead, a_lead, self.a_prev)[
                int(self.mode.behaviour)] + noise
        self.a_prev = min(max(a, -m.decel_max, -v / m.step_length), m.accel_max)
        return self.a_prev

    def noise_ahead(self, n: int) -> tuple[np.ndarray, int]:
        """The noise draws and the index of the next one to use, with at least ``n`` left:
        further blocks drawn onto the unused ones when fewer are (the same numbers in the
        same order as :meth:`act`'s draws one block at a time). :meth:`used_noise` says how
        far they were used (the compiled loop's, :mod:`warnsim.sumo.segment`)."""
        self._noise, self._noise_at = _ahead(self._noise, self._noise_at, n, NOISE_BLOCK,
                                             self._rng_noise.standard_normal)
        return self._noise, self._noise_at

    def used_noise(self, at: int) -> None:
        """The draws of :meth:`noise_ahead` were used up to ``at`` (the next one's index)."""
        self._noise_at = at

    def uniforms_ahead(self, n: int) -> tuple[np.ndarray, int]:
        """:meth:`noise_ahead` for the transition stream's uniforms (:meth:`warn`'s draws)."""
        self._uniforms, self._uniform_at = _ahead(self._uniforms, self._uniform_at, n,
                                                  UNIFORM_BLOCK, self._rng_transition.random)
        return self._uniforms, self._uniform_at

    def used_uniforms(self, at: int) -> None:
        """The uniforms of :meth:`uniforms_ahead` were used up to ``at``."""
        self._uniform_at = at

    def advance(self) -> None:
        """Let the mode's clock run one step."""
        self.mode = self.mode.advance(self.space.T_R_steps)
