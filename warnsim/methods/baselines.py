"""The baselines as warning methods: ``ttc``/``ttc_reissue`` and ``rule``/``rule_reissue``."""

from __future__ import annotations

from typing import Any

from warnsim.baselines import LevelPolicy, rule_level, ttc_level
from warnsim.estimator import BeliefFilter
from warnsim.methods.base import EpisodeContext, Observation, WarningMethod
from warnsim.warning import WarningLevel


class _Baseline(WarningMethod):
    reissue = False

    def reset(self, ctx: EpisodeContext) -> None:
        self.params = ctx.cfg.baselines
        self.policy = LevelPolicy(self.reissue)
        self._log: dict[str, Any] | None = None

    def level(self, obs: Observation) -> WarningLevel:
        raise NotImplementedError

    def decide(self, obs: Observation, belief: BeliefFilter) -> WarningLevel:
        level = self.level(obs)
        self._log = {"level": level.name}
        return self.policy(level)

    def last_decision(self) -> dict[str, Any] | None:
        return self._log


class TtcWarning(_Baseline):
    """Classical TTC thresholds (paper VI-A), escalating."""

    name = "ttc"

    def level(self, obs: Observation) -> WarningLevel:
        return ttc_level(obs.ttc, self.params.ttc)


class TtcReissue(TtcWarning):
    """TTC thresholds, the current level re-issued at every decision while it holds."""

    name = "ttc_reissue"
    reissue = True


class RuleWarning(_Baseline):
    """The adaptive rule of eqs. 11-13 (Yang et al. 2020, as the paper uses it), escalating."""

    name = "rule"

    def level(self, obs: Observation) -> WarningLevel:
        p = self.params
        return rule_level(obs.gap, obs.v_lead, obs.scene.ego_v, p.rule_acc_min, p.rule_T_D,
                          p.rule_alpha)


class RuleReissue(RuleWarning):
    """Eqs. 11-13, the current level re-issued at every decision while it holds."""

    name = "rule_reissue"
    reissue = True
