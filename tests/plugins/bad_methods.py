"""Plug-in methods for the tests: one good, and one of each way a plug-in can be wrong."""

from __future__ import annotations

from warnsim.methods import WarningMethod
from warnsim.warning import WarningLevel


class Quiet(WarningMethod):
    """A working plug-in: a text warning at t = 0, then nothing."""

    name = "quiet_text"

    def decide(self, obs, belief):
        return WarningLevel.text if obs.t == 0.0 else WarningLevel.none


class NotAMethod:
    name = "not_a_method"


class NoName(WarningMethod):
    def decide(self, obs, belief):
        return WarningLevel.none


class Abstract(WarningMethod):
    name = "abstract"


class Builtin(Quiet):
    name = "pomdp"


class Twin(Quiet):
    """Another class with Quiet's name."""


def not_a_class():
    return Quiet()
