"""Methods without a model: ``none`` (never warns) and ``schedule`` (given warnings)."""

from __future__ import annotations

from warnsim.estimator import BeliefFilter
from warnsim.methods.base import EpisodeContext, Observation, WarningMethod
from warnsim.warning import WarningLevel

TIME_TOL = 1e-6


class NoWarning(WarningMethod):
    """Never warns: what an unassisted driver experiences."""

    name = "none"

    def decide(self, obs: Observation, belief: BeliefFilter) -> WarningLevel:
        return WarningLevel.none


class Schedule(WarningMethod):
    """Issues given warnings at given times, for tests and what-if studies.

    Each time must be a decision instant (a multiple of ``planner.dt``) within the episode.
    """

    name = "schedule"

    def __init__(self, items: list[tuple[float, WarningLevel]]) -> None:
        self.items = sorted(items)

    @staticmethod
    def parse(text: str) -> list[tuple[float, WarningLevel]]:
        """``"0:takeover,1.5:voice"`` -> [(0.0, takeover), (1.5, voice)]."""
        out = []
        for part in filter(None, (p.strip() for p in text.split(","))):
            t, _, w = part.partition(":")
            try:
                out.append((float(t), WarningLevel.parse(w.strip())))
            except ValueError as exc:
                raise ValueError(f"schedule entry {part!r}: expected TIME:WARNING with WARNING "
                                 f"one of none, text, voice, alarm, takeover ({exc})") from None
        return out

    def reset(self, ctx: EpisodeContext) -> None:
        period = ctx.decision_steps * ctx.step_length
        for t, _ in self.items:
            k = t / period
            if t < 0 or abs(k - round(k)) > TIME_TOL or t > ctx.scenario.duration:
                raise ValueError(f"schedule time {t} s is not a decision instant (a multiple of "
                                 f"{period} s within the {ctx.scenario.duration} s episode)")
        self._pending = {round(t / period): w for t, w in self.items}
        self._period = period

    def decide(self, obs: Observation, belief: BeliefFilter) -> WarningLevel:
        return self._pending.get(round(obs.t / self._period), WarningLevel.none)
