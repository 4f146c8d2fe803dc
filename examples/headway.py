"""A complete warning method outside warnsim: warn on a short time headway while closing.

Run it beside the built-in methods::

    warnsim run sumo_scenarios/hard_brake/scenario.yaml \
        --method examples/headway.py:HeadwayWarning --out out/headway
    warnsim sweep examples/experiment.yaml --out out/examples && warnsim report out/examples

What a method sees and may do is the public API of :class:`warnsim.methods.WarningMethod`
(README, "Add your own method"): ``reset`` once per episode with the configuration and the
scenario, ``observe`` every 0.1 s step with the scene, ``decide`` every ``planner.dt`` with an
:class:`~warnsim.methods.Observation` (gap, speeds, TTC, the scene; never the driver's true
mode) and the estimator's belief, ``last_decision`` for a row of ``decisions.csv``.
"""

from __future__ import annotations

import math
from typing import Any

from warnsim.estimator import BeliefFilter
from warnsim.methods import EpisodeContext, Observation, WarningMethod
from warnsim.warning import WarningLevel


class HeadwayWarning(WarningMethod):
    """Time headway ``gap / v`` to the vehicle in the ego's path, while the ego closes in on
    it: text below 2.0 s, voice below 1.5 s, alarm below 1.0 s, take-over below 0.5 s. Each
    level is issued once, as it is reached (escalating, like the ``ttc`` baseline); a
    headway that opens again re-arms it. The thresholds are illustrative (a 2 s headway is the
    common following rule; the others halve it towards contact)."""

    name = "headway"
    LEVELS = ((0.5, WarningLevel.takeover), (1.0, WarningLevel.alarm),
              (1.5, WarningLevel.voice), (2.0, WarningLevel.text))

    def reset(self, ctx: EpisodeContext) -> None:
        self.issued = WarningLevel.none
        self._log: dict[str, Any] | None = None

    def decide(self, obs: Observation, belief: BeliefFilter) -> WarningLevel:
        v = obs.scene.ego_v
        closing = obs.leader_index >= 0 and v > obs.v_lead
        thw = obs.gap / v if closing and v > 0 else math.inf
        level = next((w for limit, w in self.LEVELS if thw < limit), WarningLevel.none)
        if level is WarningLevel.none:
            self.issued = WarningLevel.none  # the headway opened: re-arm
        warn = level if level > self.issued else WarningLevel.none
        self.issued = max(self.issued, level)
        self._log = {"thw": thw, "level": level.name}
        return warn

    def last_decision(self) -> dict[str, Any] | None:
        return self._log
