"""The searcher as warning methods: ``mdp`` and ``pomdp`` (the paper's), ``mdp_true`` (an
upper bound told the true mode) and ``pomdp_delay`` (delay-aware, beyond the paper)."""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from warnsim.config import Config
from warnsim.driver import DriverModel, seconds_to_steps
from warnsim.estimator import BeliefFilter
from warnsim.methods.base import EpisodeContext, Observation, WarningMethod
from warnsim.modes import BLIND, Kind, Mode, ModeSpace
from warnsim.planner.prediction import Predictor, make_predictor
from warnsim.planner.search import TreeSearch
from warnsim.transition import TransitionModel
from warnsim.warning import WARNINGS, WarningLevel


@functools.lru_cache(maxsize=16)
def tree_search(cfg: Config, model: DriverModel, every: int) -> TreeSearch:
    """One searcher per (configuration, driver model, decision period): its tree structures
    are cached across the episodes of a process."""
    dt = model.step_length
    space = ModeSpace.cached(seconds_to_steps(cfg.driver.T_D.nominal, dt),
                             seconds_to_steps(cfg.driver.T_R.nominal, dt))
    return TreeSearch(cfg, model, space, TransitionModel.cached(cfg.transition, space), every)


def _fmt_roots(space: ModeSpace, roots: list[int], weights: np.ndarray) -> str:
    return ";".join(f"{space.modes[r].label}:{w:.6g}" for r, w in zip(roots, weights,
                                                                      strict=True))


class PlannerMethod(WarningMethod):
    """Shared machinery: the prediction, the search over root modes, the decision log."""

    def reset(self, ctx: EpisodeContext) -> None:
        self.search = tree_search(ctx.cfg, ctx.model, ctx.decision_steps)
        self.space = self.search.space
        self.predictor: Predictor = make_predictor(ctx.cfg.planner.predictor.value,
                                                   ctx.scenario)
        self.cfg = ctx.cfg
        self._log: dict[str, Any] | None = None

    def roots(self, obs: Observation, belief: BeliefFilter) -> tuple[list[int], np.ndarray]:
        raise NotImplementedError

    def q_values(self, obs: Observation, belief: BeliefFilter
                 ) -> tuple[np.ndarray, list[int], np.ndarray, np.ndarray]:
        pred = self.predictor.predict(obs.scene, obs.t, self.search.n_steps, self.search.dt)
        roots, weights = self.roots(obs, belief)
        q, seq = self.search.q_values(obs.scene.ego_s, obs.scene.ego_v, pred, roots)
        return weights @ q / weights.sum(), roots, weights, seq

    def decide(self, obs: Observation, belief: BeliefFilter) -> WarningLevel:
        q, roots, weights, seq = self.q_values(obs, belief)
        chosen = WarningLevel(int(np.argmax(q)))  # first maximum: the less severe warning
        self._log = {"roots": _fmt_roots(self.space, roots, weights),
                     **{f"q_{w}": float(v) for w, v in zip(WARNINGS, q, strict=True)},
                     "plan": " ".join(WARNINGS[i] for i in seq[int(np.argmax(weights))])}
        return chosen

    def last_decision(self) -> dict[str, Any] | None:
        return self._log


class EstimatedStateMDP(PlannerMethod):
    """Paper V-A: the MDP on the root mode of eq. 9 (BLIND if b(BLIND) > Th_safety)."""

    name = "mdp"

    def roots(self, obs: Observation, belief: BeliefFilter) -> tuple[list[int], np.ndarray]:
        b = belief.belief
        i_blind = self.space.index[BLIND]
        root = i_blind if b[i_blind] > self.cfg.planner.Th_safety else int(np.argmax(b))
        return [root], np.ones(1)


class TrueStateMDP(PlannerMethod):
    """The MDP told the ground-truth mode: an upper bound showing what estimation costs.

    The true mode's clock is expressed in the planner's nominal mode space (clipped to it
    when the driver's own ``T_D``/``T_R`` are longer than the nominal ones)."""

    name = "mdp_true"
    oracle = True

    def roots(self, obs: Observation, belief: BeliefFilter) -> tuple[list[int], np.ndarray]:
        return [self.space.index[self._nominal(obs.true_mode)]], np.ones(1)

    def _nominal(self, m: Mode) -> Mode:
        if m.kind is Kind.BRAKE:
            return Mode(Kind.BRAKE, min(m.clock, self.space.T_R_steps)) \
                if self.space.T_R_steps else self.space.modes[0]
        if m.kind is Kind.DELAY:
            if self.space.T_D_steps == 0:
                return self.space.fresh_delay(m.before, m.after)  # type: ignore[arg-type]
            return Mode(Kind.DELAY, min(m.clock, self.space.T_D_steps), m.before, m.after)
        return m


class ApproximatePOMDP(PlannerMethod):
    """Paper V-B: the warning maximising the belief-weighted Q over every mode whose belief
    is at least ``planner.belief_floor`` (the weights renormalised over those)."""

    name = "pomdp"

    def roots(self, obs: Observation, belief: BeliefFilter) -> tuple[list[int], np.ndarray]:
        b = belief.belief
        keep = np.flatnonzero(b >= self.cfg.planner.belief_floor)
        if keep.size == 0:
            keep = np.array([int(np.argmax(b))])
        return [int(i) for i in keep], b[keep]
