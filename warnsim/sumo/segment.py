"""The closed loop's steps between two decisions in one compiled call: an episode's binding.

Between two decisions an episode's step is a dozen small calls -- the leader and its TTC,
the driver's action, the scripted vehicles' commands, SUMO's step and the scene's read, the
estimator's correction, the reward -- each cheap, together about 25 us of Python a step
against SUMO's 10 (``warnsim bench episode``). The kernel
(:func:`~warnsim.sumo.segment_kernel.run_steps`) makes them in one numba call, with the same
kernels and the same C++ functions as the Python loop, so an episode gives the same bytes
either way (tested: ``tests/test_segment.py`` runs episodes of every kind both ways);
:class:`CompiledSteps` binds an episode's world, driver, estimator and scripts to it.

It serves an episode whose every step the kernel can make (:meth:`CompiledSteps.of`): the
direct read (no SUMO traffic of its own, libsumo in this process), exact perception, no
driver-monitoring camera, no independent AEB layer, a method without a per-step ``observe``,
the paper's filter (no belief over the driver's BRAKE deceleration); and it runs while the
AEB does not brake. A step whose belief has no finite weight (the estimator's fallback) it
hands back to the Python loop after SUMO's step, with what that step's rest needs; a call
SUMO refused or a vehicle it lost ends the episode with the Python loop's error
(:meth:`CompiledSteps.raise_for`).

Decisions stay the Python loop's except two kinds, which the kernel makes too: a method that
never warns (``none``), and the paper's ``pomdp`` and ``mdp`` with the oracle
(:meth:`~warnsim.methods.planners.PlannerMethod.compiled_planning`,
:func:`~warnsim.planner.decision_kernel.decide`), whose log rows Python writes after the call
(:meth:`CompiledSteps.decisions_made`); a take-over that starts the AEB it leaves to Python
(:data:`DECIDE`). ``WARNSIM_LOOP=python`` (or :func:`switched_off`) runs every step and
decision in Python.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from warnsim import _jit
from warnsim.estimator import PAIRWISE_BLOCK
from warnsim.planner import decision_kernel as dk
from warnsim.planner import oracle_kernel as ok
from warnsim.script import ScriptState
from warnsim.sumo import direct
from warnsim.sumo.segment_kernel import (
    COLLIDED,
    DECIDE,
    DONE,
    HANDED_BACK,
    LOST,
    REFUSED,
    ROW_FIELDS,
    c_pow_address,
    run_steps,
)
from warnsim.warning import WarningLevel

if TYPE_CHECKING:
    from warnsim.driver import GroundTruthDriver
    from warnsim.estimator import BeliefFilter
    from warnsim.sumo.world import SumoWorld

__all__ = ["COLLIDED", "DECIDE", "DONE", "HANDED_BACK", "LOOPS", "LOST", "REFUSED",
           "CompiledSteps", "KernelDecisions", "available", "enabled", "switched_off"]

LOOPS = ("compiled", "python")
"""What ``WARNSIM_LOOP`` may ask for (unset: ``compiled`` wherever it serves)."""

_switched_off = False


@contextlib.contextmanager
def switched_off() -> Iterator[None]:
    """Within: every episode runs its steps in Python (as ``WARNSIM_LOOP=python``)."""
    global _switched_off
    saved = _switched_off
    _switched_off = True
    try:
        yield
    finally:
        _switched_off = saved


def enabled() -> bool:
    """Whether episodes may run their steps in the compiled loop here: numba compiles
    (:data:`warnsim._jit.JIT_ENABLED`), ``WARNSIM_LOOP`` does not ask for ``python``."""
    asked = os.environ.get("WARNSIM_LOOP", "")
    if asked not in ("", *LOOPS):
        from warnsim.config import ConfigError

        raise ConfigError("the environment", "WARNSIM_LOOP",
                          f"is {asked!r}; allowed: {', '.join(LOOPS)} (or unset)")
    return _jit.JIT_ENABLED and asked != "python" and not _switched_off


def available() -> bool:
    """Whether episodes here may run their steps in the compiled loop: :func:`enabled`, the
    direct read (:func:`warnsim.sumo.direct.status`) and a libsumo whose collisions the
    library reads."""
    return enabled() and direct.status() == "direct" and _collisions_readable()


def _collisions_readable() -> bool:
    """Whether ``_direct.cpp``'s copy of ``libsumo::TraCICollision`` is this libsumo's: the
    layout of SUMO 1.28's ``TraCIDefs.h`` (which pyproject pins; a function's mangled name
    does not say what it returns, so another version's would go unnoticed)."""
    import libsumo

    return str(getattr(libsumo, "__version__", "")).startswith("1.28")


def _scripts_of(world: SumoWorld) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The kernel's rows of the world's scripts (:class:`ScriptSet`'s ``man``, ``n_man``,
    ``owner``): their triggers' targets as scene indices; kept per scenario object (a
    scenario is immutable; its vehicles are the direct read's, in its order)."""
    sc = world.sc
    hit = _SCRIPTS.get(id(sc))
    if hit is not None and hit[0] is sc:
        return hit[1]
    runners = world.scripts.runners
    scene = {vid: j for j, vid in enumerate(world._ids)}  # the scene's indices (the ego apart)
    man, n_man = ok.script_rows([ok.encode(r.manoeuvres) for r in runners], scene)
    owner = np.array([scene[r.vid] + 1 for r in runners], dtype=np.int64)  # the binding's
    if len(_SCRIPTS) >= 64:
        _SCRIPTS.clear()
    _SCRIPTS[id(sc)] = (sc, (man, n_man, owner))
    return man, n_man, owner


_SCRIPTS: dict[int, tuple[Any, tuple[np.ndarray, np.ndarray, np.ndarray]]] = {}
_POW = [c_pow_address()]


def _no_plan() -> tuple:
    """A :class:`~warnsim.planner.decision_kernel.Planning`'s fields of the kernel's types
    for an episode whose decisions are Python's (the kernel never reads it)."""
    f, i = np.zeros((1, 1)), np.zeros(1, dtype=np.int64)
    return (0, 0.0, 0, 0.0, np.zeros((1, 1), dtype=np.int8), i, i,
            np.zeros((1, 1), dtype=np.int8), f, np.zeros((1, 1, 1)), i, i, f, 1, 1, 1.0, 0.0,
            np.zeros(1), 1, 1.0, i, i, np.zeros((1, 1, 1)), i, f, 0, 0.0,
            dk.batch_buffers(np.zeros((1, 1), dtype=np.int8), np.zeros((1, 1), dtype=np.int8),
                             f, np.zeros((1, 1, 1))))


_NO_PLAN = _no_plan()
_BUFFERS: dict[tuple, tuple[np.ndarray, ...]] = {}


def _decision_buffers(times: tuple[float, ...], n_dec: int, m: int, horizon: int
                      ) -> tuple[np.ndarray, ...]:
    """:class:`~warnsim.sumo.segment_kernel.Decisions`' arrays from ``times`` to
    ``scratch``, for ``n_dec`` decisions over ``m`` modes: one set per shape in a process
    (episodes run one after another; the kernel writes a decision's numbers before they
    are read, and its count starts at 0 here)."""
    key = (times, n_dec, m, horizon)
    out = _BUFFERS.get(key)
    if out is None:
        n_w = len(WarningLevel)
        if len(_BUFFERS) >= 16:
            _BUFFERS.clear()
        out = _BUFFERS[key] = (
            np.array(times, dtype=float), np.zeros(n_dec, dtype=np.int64),
            np.zeros(n_dec, dtype=np.int64), np.zeros(n_dec, dtype=np.int64),
            np.zeros((n_dec, n_w)), np.zeros((n_dec, n_w)), np.zeros((n_dec, m), dtype=np.int64),
            np.zeros((n_dec, m)), np.zeros((n_dec, horizon), dtype=np.int64),
            np.zeros(n_dec, dtype=np.int64), np.zeros(1, dtype=np.int64), np.zeros(n_w))
    out[10][0] = 0  # made
    return out


class KernelDecisions(NamedTuple):
    """The decisions a call of the kernel made, one entry per decision: its step, its warning
    (an index of :class:`~warnsim.warning.WarningLevel`) and its time (ms), as lists; the
    log's numbers as arrays of their own (copies, one row per decision: the roots and their
    weights are the first ``n_roots`` of a row), read when the log is
    (:func:`~warnsim.methods.planners.kernel_rows`)."""

    k: list[int]
    chosen: list[int]
    n_roots: np.ndarray
    roots: np.ndarray
    weights: np.ndarray
    q: np.ndarray
    risk: np.ndarray
    plans: np.ndarray
    wall_ms: list[float]


class CompiledSteps:
    """One episode's binding of :func:`run_steps`: the world's buffers and the driver's, the
    estimator's and the scripts' state as the kernel takes them, read back after each call
    (:meth:`run`)."""

    def __init__(self, world: SumoWorld, driver: GroundTruthDriver, belief: BeliefFilter,
                 n_steps: int, record: bool, reward: tuple[float, float, float], every: int,
                 silent: bool, plan: tuple | None = None,
                 times: tuple[float, ...] = ()) -> None:
        reader = world._direct
        assert reader is not None
        self.world, self.driver, self.belief, self.reader = world, driver, belief, reader
        sc = world.sc
        self._runners = world.scripts.runners
        man, n_man, owner = _scripts_of(world)
        self._states = np.zeros((len(self._runners), len(ok.STATE_FIELDS)))
        m = len(belief.space)
        self._beliefs = np.zeros((2, m))
        self._which = np.zeros(1, dtype=np.int64)
        self._just_expired = np.zeros(m)
        self._state = np.zeros(3, dtype=np.int64)
        self._a_prev = np.zeros(1)
        self.rows = np.zeros((n_steps, len(ROW_FIELDS)))
        """Every step's :data:`ROW_FIELDS` the kernel made."""
        self.modes = np.zeros(n_steps, dtype=np.int64)
        """Every step's driver mode the kernel made (an index into the driver's space)."""
        self.beliefs = np.zeros((n_steps if record else 1, m))
        """With ``record``: every step's belief the kernel made (before its correction)."""
        self.decides = plan is not None and not silent
        """Whether the kernel makes the method's decisions, a call's first too (a paper
        planner's, :meth:`~warnsim.methods.planners.PlannerMethod.compiled_planning`): a call
        then runs to the episode's end, or to a decision it leaves to Python (:data:`DECIDE`)."""
        self.warned = np.full(n_steps, -1, dtype=np.int64)
        """Each step's warning decided in the kernel (-1: none decided there)."""
        tr = driver.transition
        self._decisions: tuple[Any, ...] = (
            plan if self.decides else _NO_PLAN, *_decision_buffers(
                times if self.decides else (0.0,), n_steps // every + 1 if self.decides else 1,
                m, plan[14] if plan is not None and self.decides else 1),
            np.ascontiguousarray(tr._cumulative, dtype=float),
            np.ascontiguousarray(tr._last, dtype=np.int64), bool(driver.responds),
            driver.aeb is not None)
        self._read = 0  # the kernel's decisions read back so far
        self._episode = (*reward, self.rows, self.modes, self.beliefs, record, every,
                         self.decides, silent, self._decisions)
        self._world = (reader.call, _POW[0], float(world.dt), float(sc.lane_width), reader.out,
                       reader.lane, reader.edge, world._len, world._wid, reader.centres,
                       reader.starts)
        space, model = driver.space, driver.model
        if len(model.numbers) != 13 or len(belief._lik) != 4:  # the kernel's tuples' sizes
            raise RuntimeError("the compiled loop's model numbers or likelihood numbers are "
                               "not the kernel's (segment_kernel._numbers, run_steps' lik)")
        self._space = space
        self._driver = (space.behaviour, space.advance, np.array(model.numbers))
        self.every = every
        none = driver.transition.matrices[WarningLevel.none]
        self.silent = silent and bool((none == np.eye(len(none))).all())
        """Whether the kernel makes the decisions after a call's first (the method never
        warns): a call then runs to the episode's end."""
        self._filter = (self._beliefs, self._just_expired, self._which, belief._scratch,
                        belief._work, belief._space_arrays, belief.space.advance_matrix,
                        np.array(belief.model.numbers),
                        np.array([float(belief.sigma), *belief._lik]),
                        belief.transition.matrices)
        self._scripts = (man, n_man, self._states, owner, float(sc.duration) + 1.0,
                         int(sc.ego.lane))
        self._mode = driver.mode  # the driver's mode last read back, and its index
        self._mode_index = space.index[driver.mode]

    @classmethod
    def of(cls, world: SumoWorld, driver: GroundTruthDriver, belief: BeliefFilter,
           n_steps: int, record: bool, reward: tuple[float, float, float], plain: bool,
           every: int, silent: bool, method: Any = None,
           times: tuple[float, ...] = ()) -> CompiledSteps | None:
        """The binding of this episode, or ``None`` where its steps need the Python loop
        (``plain``: exact perception, no camera, no independent AEB layer, no per-step
        ``observe``; the rest is read here: the direct read, the paper's filter); ``every``:
        the steps between two decisions; ``silent``: the method never warns; ``method``:
        whose decisions the kernel makes where it can
        (:meth:`~warnsim.methods.planners.PlannerMethod.compiled_planning`), at the steps'
        times ``times``."""
        if (not available() or not plain or world._direct is None or belief.joint is not None
                or belief._work is None or len(belief.space) > PAIRWISE_BLOCK):
            return None
        plan = None
        planning = getattr(method, "compiled_planning", None)
        if planning is not None and not silent:
            plan = planning(belief, world._ids, tuple(r.vid for r in world.scripts.runners))
        return cls(world, driver, belief, n_steps, record, reward, every, silent, plan, times)

    def decisions_made(self) -> KernelDecisions | None:
        """The decisions the kernel made since the last time this was asked (``None``:
        none); :attr:`warned` is brought up to date."""
        (_, _, ks, chosen, n_roots, q, risk, roots, weights, plans, ns, made,
         *_) = self._decisions
        a, b = self._read, int(made[0])
        self._read = b
        if a == b:
            return None
        self.warned[ks[a:b]] = chosen[a:b]
        return KernelDecisions(ks[a:b].tolist(), chosen[a:b].tolist(), n_roots[a:b].copy(),
                               roots[a:b].copy(), weights[a:b].copy(), q[a:b].copy(),
                               risk[a:b].copy(), plans[a:b].copy(), (ns[a:b] / 1e6).tolist())

    def raise_for(self, how: int) -> None:
        """Raise the error of a call that ended :data:`LOST` (the vehicle SUMO lost, named as
        the Python loop's read names it) or :data:`REFUSED` (the call SUMO refused:
        libsumo's error with SUMO's message, as the same call through libsumo raises it)."""
        world = self.world
        if how == LOST:
            world._direct_scene(1)  # raises
            raise AssertionError("the direct read lost a vehicle it then found")
        if how == REFUSED:
            raise world._lost(world.api.TraCIException(self.reader.error()))

    def run(self, k0: int, k_end: int, first: tuple[int, float, float, float, float],
            a_before: float, total: float, warning: int) -> tuple[int, int, float, float]:
        """Steps ``k0`` .. ``k_end - 1`` in the kernel (:func:`run_steps`; ``first``: step
        ``k0``'s leader, ``a_before``: the acceleration applied in the step before, ``total``:
        the reward so far, ``warning``: the one decided at ``k0``, whose prediction the kernel
        makes, or -1, or :data:`~warnsim.sumo.segment_kernel.DECIDE_FIRST`: the kernel decides
        at ``k0``), the driver, the belief, the scripts and the world's clock brought
        up to date after it: ``(how it ended, the next step, the reward, a_before)``. With
        :data:`HANDED_BACK` the belief is the one the last step's correction starts from."""
        if direct.bound_reader() is not self.reader:  # the buffers ws_call reads into
            raise RuntimeError("a direct read through a reader that is no longer bound")
        driver, belief, state, states = self.driver, self.belief, self._state, self._states
        noise, at = driver.noise_ahead(k_end - k0)
        uniforms, u_at = driver.uniforms_ahead((k_end - k0) // self.every + 1)
        mode = driver.mode
        state[0] = self._mode_index if mode is self._mode else self._space.index[mode]
        state[1], state[2] = at, u_at
        self._a_prev[0] = driver.a_prev
        self._beliefs[0] = belief.belief
        self._which[0] = 0
        for r, runner in enumerate(self._runners):
            s = runner.state
            states[r] = (s.index, 1.0 if s.running else 0.0, s.began, s.speed)
        how, k_next, total, a_before = run_steps(
            k0, k_end, (*first, a_before, total, warning), self._world,
            (state, self._a_prev, noise, float(driver.noise_sigma), *self._driver, uniforms),
            self._filter,
            self._scripts, self._episode)
        self._mode_index = int(state[0])
        driver.mode = self._mode = self._space.modes[self._mode_index]
        driver.used_noise(int(state[1]))
        driver.used_uniforms(int(state[2]))
        driver.a_prev = float(self._a_prev[0])
        belief.belief = self._beliefs[int(self._which[0])].copy()
        # else the Python loop's correction sets it (and a call that made no step left it)
        if how in (DONE, COLLIDED) or (how == DECIDE and k_next > k0):
            belief.just_expired = self._just_expired.copy()
        for r, runner in enumerate(self._runners):
            s = states[r].tolist()
            runner.state = ScriptState(int(s[0]), s[1] > 0.0, s[2], s[3])
        self.world.k = k_next
        return how, k_next, total, a_before
