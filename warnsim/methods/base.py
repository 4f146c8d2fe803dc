"""The interface every warning method implements: warnsim's public API for plug-ins.

A method outside warnsim subclasses :class:`WarningMethod`, sets ``name`` and implements
``decide`` (``docs/methods.md``, "Add your own method"; ``examples/headway.py`` is a complete
one). It is named ``file.py:Class``, ``module:Class`` or by an entry point of the group
``warnsim.methods`` (:mod:`warnsim.methods`). What it may rely on: the hooks below are called
in the order documented, one instance serves one episode at a time, the observation never
holds the driver's true mode unless the class sets ``oracle = True``, and whatever
``last_decision`` returns becomes a row of ``decisions.csv``.
"""

from __future__ import annotations

import traceback
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from types import TracebackType
from typing import Any, ClassVar

from warnsim.config import Config
from warnsim.driver import DriverModel
from warnsim.estimator import BeliefFilter
from warnsim.modes import Mode
from warnsim.scenario import Scenario
from warnsim.scene import Scene
from warnsim.warning import WarningLevel


@dataclass(frozen=True)
class Observation:
    """What a warning method sees at a decision instant: the scene as the car's sensors
    perceive it (``cfg.sensors``; the true scene itself with ideal sensors) and its leader,
    gap, lead speed and TTC on that scene.

    ``true_mode`` is the ground-truth driver's mode for methods that declare
    ``oracle = True`` (upper bounds such as ``mdp_true``) and ``None`` for every other method:
    the episode loop never hands it to them.
    """

    t: float
    scene: Scene
    leader_index: int
    gap: float
    v_lead: float
    ttc: float
    true_mode: Mode | None


_new = object.__new__
_set = object.__setattr__


def make_observation(t: float, scene: Scene, leader_index: int, gap: float, v_lead: float,
                     ttc: float, true_mode: Mode | None) -> Observation:
    """``Observation(...)`` built without the frozen dataclass's ``__init__`` (one
    ``object.__setattr__`` per field; the closed loop builds one at every decision): the
    same object."""
    obs = _new(Observation)
    _set(obs, "__dict__", {"t": t, "scene": scene, "leader_index": leader_index, "gap": gap,
                           "v_lead": v_lead, "ttc": ttc, "true_mode": true_mode})
    return obs


@dataclass(frozen=True)
class EpisodeContext:
    """Everything fixed for one episode, handed to :meth:`WarningMethod.reset`."""

    cfg: Config
    scenario: Scenario
    model: DriverModel
    step_length: float
    decision_steps: int
    extras: dict[str, Any] = field(default_factory=dict)


class WarningMethod(ABC):
    """Decides a warning every planner ``dt``; one instance serves one episode at a time.

    Lifetime of an episode: ``check`` (before SUMO starts; a sweep calls it for every
    combination at load time), ``reset`` once, then per 0.1 s step ``observe`` and, every
    ``planner.dt``, ``decide`` followed by ``last_decision``. A plug-in is built as
    ``ClassName()`` (a constructor that needs arguments is refused when it is named); a hook
    that raises anything but a :class:`~warnsim.config.ConfigError` stops the episode with a
    :class:`MethodError` naming the method and the hook."""

    name: ClassVar[str]
    oracle: ClassVar[bool] = False

    def check(self, cfg: Config, scenario: Scenario) -> None:  # noqa: B027 - optional hook
        """Raise :class:`~warnsim.config.ConfigError` if this method cannot run with ``cfg``
        (resolved) on ``scenario``. Called before SUMO starts, and for every method, grid
        point and scenario when a sweep loads its experiment, so that a bad combination is
        an error at load time rather than a failure in every episode."""

    def reset(self, ctx: EpisodeContext) -> None:  # noqa: B027 - optional hook
        """Called once before an episode's first decision."""

    def observe(self, scene: Scene) -> None:  # noqa: B027 - optional hook
        """The perceived scene at the start of every simulation step, decision or not, in
        order (the one the step's ``decide`` gets): the sensor stream a causal predictor
        filters."""

    def never_warns(self) -> bool:
        """Whether every ``decide`` of this method returns ``none`` whatever it is shown, and
        ``last_decision`` ``None`` (asked after ``reset``): the episode may then make its
        decisions without calling it (in one compiled call, :mod:`warnsim.sumo.segment`).
        ``False`` unless a method says so."""
        return False

    def observes_scenes(self) -> bool:
        """Whether :meth:`observe` does anything in this episode (asked after ``reset``): a
        method whose ``observe`` is the base class's does not, nor one whose override says
        so; the episode then leaves it out, and may run the steps between decisions in one
        compiled call (:mod:`warnsim.sumo.segment`)."""
        return type(self).observe is not WarningMethod.observe

    @abstractmethod
    def decide(self, obs: Observation, belief: BeliefFilter) -> WarningLevel:
        """The warning to issue now: a :class:`WarningLevel` (``WarningLevel.none`` for none)
        or its integer value 0-4; anything else (``True``, ``7``, ``'alarm'``, ``None``,
        ``3.7``) stops the episode with a :class:`MethodError`."""

    def last_decision(self) -> dict[str, Any] | None:
        """Details of the last decision for ``decisions.csv`` (keys: column names other than
        ``t`` and ``chosen``, which warnsim adds), or ``None`` if it logs none."""
        return None


class MethodError(Exception):
    """A warning method failed while warnsim used it: one of its hooks (its constructor,
    ``check``, ``reset``, ``observe``, ``decide``, ``last_decision``) raised, or ``decide``
    returned something that is not a warning. The message is one line naming the method
    (its ``name`` and how it was named: ``file.py:Class``, ``module:Class``, an entry point)
    and the hook; :attr:`user_traceback` holds the frames of the method's own code (none
    of warnsim's) when its code raised.

    A :class:`~warnsim.config.ConfigError` from a hook is not wrapped: it is the documented
    way to refuse a configuration (one line, exit status 2)."""

    def __init__(self, message: str, cause: BaseException | None = None) -> None:
        super().__init__(message)
        self.cause = cause
        tb = cause.__traceback__ if cause is not None else None
        # the first frame is warnsim's, where the hook was called; the rest are the method's
        self.user_traceback: TracebackType | None = tb.tb_next if tb is not None else None

    def format_user_traceback(self) -> str:
        """The method's own traceback (``Traceback (most recent call last): ...``), or ``""``
        when it returned a bad value rather than raised."""
        if self.cause is None:
            return ""
        return "".join(traceback.format_exception(type(self.cause), self.cause,
                                                  self.user_traceback))
