"""Baseline warning logic of paper section VI-A (eqs. 11-13) and TTC thresholds. Pure.

Both baselines look at the vehicle in the ego's path (a cutting-in vehicle from the moment it
overlaps the ego's lane) and map the scene to a warning *level*; a policy then turns levels
into warnings: *escalating* (a warning only when the level rises above the last one issued
in the episode) or *re-issuing* (the current level again at every decision while it holds).

The logic (pure functions and :class:`LevelPolicy`) comes first, then the warning methods
``ttc``/``ttc_reissue`` and ``rule``/``rule_reissue`` that apply it.
"""

from __future__ import annotations

import math
from typing import Any

from warnsim.config import RuleAlphas, TtcLevels
from warnsim.estimator import BeliefFilter
from warnsim.methods.base import EpisodeContext, Observation, WarningMethod
from warnsim.warning import WarningLevel

LEVELS = (WarningLevel.takeover, WarningLevel.alarm, WarningLevel.voice, WarningLevel.text)
"""Most severe first: a level fires when its own condition holds."""


def ttc_level(ttc: float, thresholds: TtcLevels) -> WarningLevel:
    """The most severe level whose TTC threshold (s) the time-to-collision is below."""
    for level in LEVELS:
        if ttc < getattr(thresholds, level.name):
            return level
    return WarningLevel.none


def rule_d_min(d_gap: float, v_front: float, v_ego: float, acc_min: float, T_D: float
               ) -> float:
    """Eq. 11: the gap left if the front vehicle brakes to a stop at ``acc_min`` now and the
    ego does so after its reaction delay ``T_D`` (m; negative: they would collide)."""
    d_front = v_front**2 / (2.0 * abs(acc_min))
    d_ego = v_ego * T_D + v_ego**2 / (2.0 * abs(acc_min))
    return d_gap + d_front - d_ego


def rule_level(d_gap: float, v_front: float, v_ego: float, acc_min: float, T_D: float,
               alphas: RuleAlphas) -> WarningLevel:
    """Eq. 12: the most severe level with ``d_min <= -alpha_w v_ego T_D``.

    ``alpha_w = 1`` is eq. 13's take-over condition (braking now without delay would still
    collide); ``alpha_w = 0`` fires when braking after the reaction delay would; a negative
    ``alpha_w`` leaves a margin of ``|alpha_w| T_D`` seconds of travel before that.
    No vehicle in the path (``d_gap`` infinite) is no warning.
    """
    if not math.isfinite(d_gap):
        return WarningLevel.none
    d_min = rule_d_min(d_gap, v_front, v_ego, acc_min, T_D)
    for level in LEVELS:
        if d_min <= -getattr(alphas, level.name) * v_ego * T_D:
            return level
    return WarningLevel.none


class LevelPolicy:
    """Turns a level per decision into warnings: escalating or re-issuing."""

    def __init__(self, reissue: bool) -> None:
        self.reissue = reissue
        self.last = WarningLevel.none

    def reset(self) -> None:
        self.last = WarningLevel.none

    def __call__(self, level: WarningLevel) -> WarningLevel:
        if self.reissue:
            return level
        if level > self.last:
            self.last = level
            return level
        return WarningLevel.none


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
