"""Methods without a model: ``none`` (never warns) and ``schedule`` (given warnings)."""

from __future__ import annotations

import math

from warnsim.config import Config, ConfigError
from warnsim.estimator import BeliefFilter
from warnsim.methods.base import EpisodeContext, Observation, WarningMethod
from warnsim.scenario import Scenario
from warnsim.warning import WarningLevel

TIME_TOL = 1e-6


class NoWarning(WarningMethod):
    """Never warns: what an unassisted driver experiences."""

    name = "none"

    def decide(self, obs: Observation, belief: BeliefFilter) -> WarningLevel:
        return WarningLevel.none

    def never_warns(self) -> bool:
        """True, unless a subclass (or the instance) decides or logs otherwise."""
        cls = type(self)
        return (cls.decide is NoWarning.decide and cls.last_decision is WarningMethod.last_decision
                and "decide" not in vars(self) and "last_decision" not in vars(self))


class Schedule(WarningMethod):
    """Issues given warnings at given times, for tests and what-if studies.

    Each time must be a decision instant (a multiple of ``planner.dt``) within the episode.
    """

    name = "schedule"

    def __init__(self, items: list[tuple[float, WarningLevel]]) -> None:
        self.items = sorted(items)

    @staticmethod
    def parse(text: str) -> list[tuple[float, WarningLevel]]:
        """``"0:takeover,1.5:voice"`` -> [(0.0, takeover), (1.5, voice)]; a bad entry, a
        time that is not a finite number >= 0 or a time given twice is a
        :class:`~warnsim.config.ConfigError` naming ``--schedule``."""
        out: list[tuple[float, WarningLevel]] = []
        for part in filter(None, (p.strip() for p in text.split(","))):
            t_text, sep, w = part.partition(":")
            try:
                t = float(t_text)
                level = WarningLevel.parse(w.strip())
            except ValueError as exc:
                raise ConfigError("--schedule", part, "expected TIME:WARNING with TIME in s and "
                                  "WARNING one of none, text, voice, alarm, takeover "
                                  f"({exc})") from None
            if not sep or not math.isfinite(t) or t < 0:
                raise ConfigError("--schedule", part, "TIME must be a finite number of seconds "
                                  ">= 0")
            if any(abs(t - t0) < TIME_TOL for t0, _ in out):
                raise ConfigError("--schedule", part, f"time {t:g} s is given twice: one warning "
                                  "per decision instant")
            out.append((t, level))
        return out

    def check(self, cfg: Config, scenario: Scenario) -> None:
        """Every time must be a decision instant of the episode (the last one is the last
        multiple of ``planner.dt`` before the episode's end)."""
        period = cfg.planner.dt
        every = round(period / scenario.step_length)
        last = ((scenario.n_steps - 1) // max(every, 1)) * every * scenario.step_length
        for t, w in self.items:
            k = t / period
            if abs(k - round(k)) > TIME_TOL or t > last + TIME_TOL:
                raise ConfigError("--schedule", f"{t:g}:{w.name}", f"time {t:g} s is not a "
                                  f"decision instant: a multiple of planner.dt = {period:g} s "
                                  f"from 0 to {last:g} s (the {scenario.duration:g} s "
                                  "episode's last decision)")

    def reset(self, ctx: EpisodeContext) -> None:
        period = ctx.decision_steps * ctx.step_length
        self._pending = {round(t / period): w for t, w in self.items}
        self._period = period

    def decide(self, obs: Observation, belief: BeliefFilter) -> WarningLevel:
        return self._pending.get(round(obs.t / self._period), WarningLevel.none)
