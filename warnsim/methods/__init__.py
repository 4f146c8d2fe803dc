"""Warning methods by name. ``make_method`` is the one way the CLI and sweeps build them."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from warnsim.methods.base import EpisodeContext, Observation, WarningMethod
from warnsim.methods.baselines import RuleReissue, RuleWarning, TtcReissue, TtcWarning
from warnsim.methods.planners import (
    ApproximatePOMDP,
    DelayAwarePOMDP,
    EstimatedStateMDP,
    TrueStateMDP,
)
from warnsim.methods.simple import NoWarning, Schedule

Factory = Callable[..., WarningMethod]

METHODS: dict[str, Factory] = {
    "none": lambda **_: NoWarning(),
    "schedule": lambda schedule="", **_: Schedule(
        Schedule.parse(schedule) if isinstance(schedule, str) else list(schedule)),
    "mdp": lambda **_: EstimatedStateMDP(),
    "pomdp": lambda **_: ApproximatePOMDP(),
    "mdp_true": lambda **_: TrueStateMDP(),
    "pomdp_delay": lambda **_: DelayAwarePOMDP(),
    "ttc": lambda **_: TtcWarning(),
    "rule": lambda **_: RuleWarning(),
    "ttc_reissue": lambda **_: TtcReissue(),
    "rule_reissue": lambda **_: RuleReissue(),
}


class UnknownMethodError(ValueError):
    pass


def make_method(name: str, **options: Any) -> WarningMethod:
    """A fresh method instance; an unknown name is an error listing the known ones."""
    if name not in METHODS:
        raise UnknownMethodError(f"unknown method {name!r}; available: {', '.join(METHODS)}")
    return METHODS[name](**options)


__all__ = ["METHODS", "EpisodeContext", "Observation", "UnknownMethodError", "WarningMethod",
           "make_method"]
