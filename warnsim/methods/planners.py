"""The searcher as warning methods: ``mdp`` and ``pomdp`` (the paper's), ``mdp_true`` (an
upper bound told the true mode) and ``pomdp_delay`` (delay-aware, beyond the paper)."""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from warnsim.config import Config
from warnsim.driver import DriverModel, seconds_to_steps
from warnsim.estimator import BeliefFilter
from warnsim.methods.base import EpisodeContext, Observation, WarningMethod
from warnsim.modes import BLIND, Kind, Mode, ModeSpace
from warnsim.planner.delay import DelayAwareSearch, check_delay_lag
from warnsim.planner.prediction import Prediction, Predictor
from warnsim.planner.predictors import make_predictor
from warnsim.planner.search import TreeSearch
from warnsim.scenario import Scenario
from warnsim.scene import Scene
from warnsim.transition import TransitionModel
from warnsim.warning import WARNINGS, WarningLevel


def tree_search(cfg: Config, model: DriverModel, every: int) -> TreeSearch:
    """One searcher per (configuration, driver model, decision period): its tree structures
    are cached across the episodes of a process (found by the objects' identities first:
    hashing a configuration walks all of it, once an episode)."""
    key = (id(cfg), id(model), every)
    hit = _SEARCHES.get(key)
    if hit is not None and hit[0] is cfg and hit[1] is model:
        return hit[2]
    search = _tree_search(cfg, model, every)
    if len(_SEARCHES) >= 64:
        _SEARCHES.clear()
    _SEARCHES[key] = (cfg, model, search)
    return search


_SEARCHES: dict[tuple[int, int, int], tuple[Config, DriverModel, TreeSearch]] = {}


@functools.lru_cache(maxsize=16)
def _tree_search(cfg: Config, model: DriverModel, every: int) -> TreeSearch:
    """:func:`tree_search` by the objects' values."""
    dt = model.step_length
    space = ModeSpace.cached(seconds_to_steps(cfg.driver.T_D.nominal, dt),
                             seconds_to_steps(cfg.driver.T_R.nominal, dt))
    return TreeSearch(cfg, model, space, TransitionModel.cached(cfg.model_transition, space), every)


def choose(q: np.ndarray, risk: np.ndarray, bound: float | None) -> WarningLevel:
    """The decision rule: the warning of highest ``q`` (the first maximum: the less severe
    warning) among those whose collision probability ``risk`` is at most ``bound``, and a
    take-over when none is; ``bound`` ``None``: the paper's cost-only rule (highest ``q``)."""
    if bound is None:
        return WarningLevel(int(np.argmax(q)))
    allowed = risk <= bound
    if not allowed.any():
        return WarningLevel.takeover
    return WarningLevel(int(np.argmax(np.where(allowed, q, -np.inf))))


_Q_KEYS = tuple(f"q_{w}" for w in WARNINGS)
_RISK_KEYS = tuple(f"risk_{w}" for w in WARNINGS)


def _fmt_roots(labels: list[str], weights: np.ndarray | list[float]) -> str:
    return ";".join(f"{label}:{w:.6g}" for label, w in zip(labels, weights, strict=True))


def log_row(labels: list[str], weights: np.ndarray | list[float], q: np.ndarray | list[float],
            plan: str, risk: np.ndarray | list[float], chosen: WarningLevel, bound: float | None,
            decel: tuple[float, float] | None, hypotheses: str) -> dict[str, Any]:
    """A decision's row of the decision log: the roots and their weights, ``Q`` per warning,
    the plan; with a risk ``bound``, the risk per warning and whether the bound chose
    otherwise than ``Q``; with a ``decel`` summary (mean, sd), its columns; and what the
    predictor believes (``hypotheses``, where it says something)."""
    log: dict[str, Any] = {"roots": _fmt_roots(labels, weights)}
    log.update(zip(_Q_KEYS, map(float, q), strict=True))
    log["plan"] = plan
    if bound is not None:  # (pomdp_delay's risk is computed only then)
        log.update(zip(_RISK_KEYS, map(float, risk), strict=True))
        log["bound_binding"] = int(chosen != int(np.argmax(q)))
    if decel is not None:
        mean, sd = decel
        log.update(decel_mean=mean, decel_sd=sd)
    if hypotheses:
        log["hypotheses"] = hypotheses
    return log


def kernel_rows(made: Any, times: tuple[float, ...], state: tuple) -> list[dict[str, Any]]:
    """The decision log's rows (``t``, :func:`log_row`'s columns, ``chosen``) of the decisions
    the compiled loop made (a :class:`~warnsim.sumo.segment.KernelDecisions`), with
    ``state`` :meth:`PlannerMethod._log_state`'s when they were made."""
    return [{"t": times[k], **log, "chosen": WARNINGS[w]}
            for k, w, log in _kernel_logs(made, state)]


def _kernel_logs(made: Any, state: tuple) -> Iterator[tuple[int, int, dict[str, Any]]]:
    """Each decision of ``made``'s step, warning and :func:`log_row` row."""
    labels, bound, decel, hypotheses = state
    for k, w, n, roots, weights, q, risk, plan in zip(
            made.k, made.chosen, made.n_roots.tolist(), made.roots.tolist(),
            made.weights.tolist(), made.q.tolist(), made.risk.tolist(), made.plans.tolist(),
            strict=True):
        key = tuple(plan)
        text = _PLANS.get(key)
        if text is None:
            if len(_PLANS) >= 4096:
                _PLANS.clear()
            text = _PLANS[key] = " ".join([WARNINGS[j] for j in plan])
        yield k, w, log_row([labels[r] for r in roots[:n]], weights[:n], q, text, risk,
                            WarningLevel(w), bound, decel, hypotheses)


class PlannerMethod(WarningMethod):
    """Shared machinery: the prediction, the search over root modes, the decision log."""

    def reset(self, ctx: EpisodeContext) -> None:
        self.search = tree_search(ctx.cfg, ctx.model, ctx.decision_steps)
        self.space = self.search.space
        self.predictor: Predictor = make_predictor(
            ctx.cfg.planner.predictor.value, ctx.scenario, ctx.cfg.causal, ctx.step_length,
            ctx.cfg.planner.belief_floor)
        self.cfg = ctx.cfg
        self._log: dict[str, Any] | None = None
        self._pending: tuple[Any, tuple] | None = None  # kernel_log's last decisions

    def observe(self, scene: Scene) -> None:
        self.predictor.update(scene)

    def observes_scenes(self) -> bool:
        """Only a predictor that filters the scenes (the causal one) needs them, the others'
        ``update`` being the base class's, which does nothing; unless a subclass observes
        for itself."""
        return (type(self).observe is not PlannerMethod.observe
                or type(self.predictor).update is not Predictor.update)

    def roots(self, obs: Observation, belief: BeliefFilter) -> tuple[list[int], np.ndarray]:
        raise NotImplementedError

    def worlds(self, obs: Observation) -> list[tuple[float, Prediction]]:
        """The predictor's weighted predictions, the heaviest first."""
        out = self.predictor.worlds(obs.scene, obs.t, self.search.n_steps, self.search.dt)
        return sorted(out, key=lambda wp: -wp[0])

    def q_values(self, obs: Observation, belief: BeliefFilter
                 ) -> tuple[np.ndarray, list[str], np.ndarray, str, np.ndarray]:
        """(Q per warning, root labels, root weights, the most likely root's spine plan in the
        most likely world, the collision probability per warning). Q and the risk are
        averaged over the predictor's worlds by their weights; with a belief over this
        driver's BRAKE deceleration, each root mode is planned once per kept point, weighted
        by the joint belief."""
        roots, weights = self.roots(obs, belief)
        rows, row_w, brake = self._rows(roots, weights, belief)
        q_sum = np.zeros(len(WARNINGS))
        risk_sum = np.zeros(len(WARNINGS))
        plan = ""
        for i, (w, pred) in enumerate(self.worlds(obs)):
            q, seq, risk, _ = self.search.evaluate(obs.scene.ego_s, obs.scene.ego_v, pred,
                                                   rows, obs.scene.ego_a, brake)
            q_sum += w * (row_w @ q / row_w.sum())
            risk_sum += w * (row_w @ risk / row_w.sum())
            if i == 0:
                plan = " ".join([WARNINGS[j] for j in seq[int(np.argmax(row_w))].tolist()])
        return q_sum, self._labels(roots), weights, plan, risk_sum

    def _rows(self, roots: list[int], weights: np.ndarray, belief: BeliefFilter
              ) -> tuple[list[int], np.ndarray, list[float]]:
        """The root rows to search: each root mode once per deceleration point kept
        (:meth:`_decel_points`; one point, the model's ``a_decelerate``, when the belief
        does not learn it), weighted by its root weight times the point's belief given the
        mode. Returns (rows' modes, their weights, their BRAKE accelerations)."""
        if belief.joint is None:  # one point (the model's): each root once, its own weight
            # (the general form's weight is w * (b_i / b_i) = w, or w * 1 when b_i is 0)
            brake_a = float(belief.brake_grid[0])
            return (list(roots), np.array([float(w) for w in weights]),
                    [brake_a] * len(roots))
        keep = self._decel_points(belief)
        joint, marginal = belief.joint_view()[0], belief.belief
        rows: list[int] = []
        row_w: list[float] = []
        brake: list[float] = []
        for i, w in zip(roots, weights, strict=True):
            given = (joint[keep, i] / marginal[i] if marginal[i] > 0.0
                     else belief.decel_weights[keep])
            if not given.sum() > 0.0:  # the mode's mass lies on points left out
                given = belief.decel_weights[keep]
            for k, c in zip(keep, given, strict=True):
                rows.append(i)
                row_w.append(float(w * c))
                brake.append(float(belief.brake_grid[k]))
        return rows, np.array(row_w), brake

    def _decel_points(self, belief: BeliefFilter) -> np.ndarray:
        """The deceleration points planned for: those with at least ``planner.belief_floor``
        of the belief (at least the most likely one)."""
        keep = np.flatnonzero(belief.decel_weights >= self.cfg.planner.belief_floor)
        return keep if keep.size else np.array([int(np.argmax(belief.decel_weights))])

    def _labels(self, roots: list[int]) -> list[str]:
        return [self.space.modes[r].label for r in roots]

    def decide(self, obs: Observation, belief: BeliefFilter) -> WarningLevel:
        q, labels, weights, plan, risk = self.q_values(obs, belief)
        chosen = choose(q, risk, self.cfg.planner.max_collision_risk)
        self._log = self.log_of(labels, weights, q, plan, risk, chosen, belief)
        self._pending = None
        return chosen

    def log_of(self, labels: list[str], weights: np.ndarray, q: np.ndarray, plan: str,
               risk: np.ndarray, chosen: WarningLevel, belief: BeliefFilter
               ) -> dict[str, Any]:
        """The decision log's row of a decision (:meth:`decide`'s; the compiled loop's
        decisions' are :func:`log_row`'s too, :meth:`kernel_log`)."""
        return log_row(labels, weights, q, plan, risk, chosen, *self._log_state(belief)[1:])

    def _log_state(self, belief: BeliefFilter) -> tuple[tuple[str, ...], float | None,
                                                          tuple[float, float] | None, str]:
        """What a decision's row takes besides the decision's numbers, now: the mode labels,
        the risk bound, the belief's BRAKE deceleration summary (``None``: one point) and what
        the predictor believes."""
        return (self.space.labels, self.cfg.planner.max_collision_risk,
                belief.decel_summary() if belief.learns_driver else None,
                self.predictor.describe())

    def kernel_log(self, made: Any, times: tuple[float, ...], belief: BeliefFilter
                   ) -> Callable[[], list[dict[str, Any]]]:
        """The decision log's rows (``t``, :meth:`log_of`'s columns, ``chosen``) of the
        decisions the compiled loop made (a :class:`~warnsim.sumo.segment.KernelDecisions`),
        made when called: the episode's log formats them when it is read
        (:class:`~warnsim.rows.DecisionLog`; a sweep never reads it). What the rows take
        from this method and the belief is read now, so that a later episode (or a later
        step) cannot change them. The last of them is :meth:`last_decision`'s until the next
        decision."""
        state = self._log_state(belief)
        self._pending = (made, state)
        return functools.partial(kernel_rows, made, times, state)

    def compiled_planning(self, belief: BeliefFilter, ids: tuple[str, ...],
                          runner_vids: tuple[str, ...]) -> tuple | None:
        """The fields of a :class:`~warnsim.planner.decision_kernel.Planning` for an episode
        whose scene vehicles are ``ids`` and whose scripts' runners drive ``runner_vids`` (in
        order), so that the compiled loop makes this method's decisions; ``None`` where it
        cannot: a method other than the paper's ``pomdp`` and ``mdp`` themselves (a subclass
        may decide otherwise), a predictor other than the oracle, a belief over this driver's
        BRAKE deceleration, or one whose mode space is not the searcher's; an instance given
        its own ``decide`` (or another step of one) or a predictor given its own."""
        from warnsim.planner import decision_kernel as dk
        from warnsim.planner.prediction import Oracle

        if (type(self) not in (ApproximatePOMDP, EstimatedStateMDP)
                or any(hook in vars(self) for hook in _DECISION_HOOKS)  # an instance's own
                or type(self.predictor) is not Oracle
                or any(hook in vars(self.predictor) for hook in ("predict", "worlds", "describe"))
                or belief.learns_driver or belief.space is not self.space
                or self.search.n_steps < 1):
            return None
        search, p, oracle = self.search, self.cfg.planner, self.predictor
        brake = float(belief.brake_grid[0])
        key = (type(self), id(search), id(p), id(oracle.sc), ids, runner_vids, brake)
        hit = _PLANNING.get(key)
        if hit is not None and hit[0] is search and hit[1] is p and hit[2] is oracle.sc:
            return hit[3]
        rule, floor = ((dk.POMDP_RULE, p.belief_floor) if type(self) is ApproximatePOMDP
                       else (dk.MDP_RULE, p.Th_safety))
        m = len(self.space)
        params = search.param_rows(m, [brake] * m)
        # the oracle's scripts and IDM rows with every scene vehicle a candidate (triggers'
        # targets as scene indices), and each vehicle's runner
        runner, man, n_man, vtype, _ = oracle._candidates(ids)
        state_of = np.array([runner_vids.index(v) if v in runner_vids else -1 for v in ids],
                            dtype=np.int64)
        out = (rule, float(floor), int(self.space.index[BLIND]),
                math.nan if p.max_collision_risk is None else float(p.max_collision_risk),
                *search.every_tree, params, int(search.every), int(search.horizon),
                float(search.gamma), float(search.penalty), search.costs.astype(float),
                int(search.n_steps), float(search.dt), runner,
                state_of, man, n_man, vtype, int(oracle.sc.ego.lane), float(oracle._lat_rate),
               dk.batch_buffers(*(search.every_tree[i] for i in (0, 3, 4, 5))))
        if len(_PLANNING) >= 64:
            _PLANNING.clear()
        _PLANNING[key] = (search, p, oracle.sc, out)  # (kept: their identities stay theirs)
        return out

    def last_decision(self) -> dict[str, Any] | None:
        if self._pending is not None:  # the compiled loop's last decision (kernel_log's)
            made, state = self._pending
            self._pending = None
            *_, (_, _, self._log) = _kernel_logs(type(made)(*(f[-1:] for f in made)), state)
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
        if obs.true_mode is None:
            raise RuntimeError("mdp_true was not handed the true mode")
        return [self.space.index[self._nominal(obs.true_mode)]], np.ones(1)

    def _nominal(self, m: Mode) -> Mode:
        if m.kind is Kind.BRAKE:
            return Mode(Kind.BRAKE, min(m.clock, self.space.T_R_steps)) \
                if self.space.T_R_steps else self.space.modes[0]
        if m.kind is Kind.DELAY:
            if self.space.T_D_steps == 0:
                return self.space.fresh_delay(m.before, m.after)  # type: ignore[arg-type]  # a DELAY has both
            return Mode(Kind.DELAY, min(m.clock, self.space.T_D_steps), m.before, m.after)
        return m


class ApproximatePOMDP(PlannerMethod):
    """Paper V-B: the warning maximising the belief-weighted Q over every mode whose belief
    is at least ``planner.belief_floor`` (the weights renormalised over those)."""

    name = "pomdp"

    def roots(self, obs: Observation, belief: BeliefFilter) -> tuple[list[int], np.ndarray]:
        b = belief.belief
        keep = (b >= self.cfg.planner.belief_floor).nonzero()[0]  # np.flatnonzero's
        if keep.size == 0:
            keep = np.array([int(np.argmax(b))])
        return keep.tolist(), b[keep]


class DelayAwarePOMDP(ApproximatePOMDP):
    """Beyond the paper: the belief-weighted Q of :class:`ApproximatePOMDP` for the worlds in
    which a reaction has been observed (or never was to be awaited), and the delay-aware
    spine of :mod:`warnsim.planner.delay` for every world in which none has been observed
    yet: BLIND, pending DELAY(BLIND -> .) and reactions that began at this very instant."""

    name = "pomdp_delay"

    def check(self, cfg: Config, scenario: Scenario) -> None:
        """The dynamic program's size: ``floor(T_D / planner.dt)`` at most
        :data:`~warnsim.config.MAX_DELAY_LAG` (nominal ``T_D``)."""
        dt = scenario.step_length
        check_delay_lag(seconds_to_steps(cfg.driver.T_D.nominal, dt),
                        round(cfg.planner.dt / dt))

    def reset(self, ctx: EpisodeContext) -> None:
        super().reset(ctx)
        self.delay = delay_search(self.search)

    def q_values(self, obs: Observation, belief: BeliefFilter
                 ) -> tuple[np.ndarray, list[str], np.ndarray, str, np.ndarray]:
        worlds = self.worlds(obs)
        found = [self._q_world(obs, belief, pred) for _, pred in worlds]
        out = [o for o in found if o is not None]
        if len(out) < len(found):  # nothing above the floor: the most likely mode
            return super().q_values(obs, belief)
        q: Any = 0  # the worlds' weighted sums, added left to right as sum() does
        risk: Any = 0
        for (w, _), o in zip(worlds, out, strict=True):
            q = q + w * o[0]
            risk = risk + w * o[4]
        _, labels, weights, plan, _ = out[0]
        return q, labels, weights, plan, risk

    def _q_world(self, obs: Observation, belief: BeliefFilter, pred: Prediction
                 ) -> tuple[np.ndarray, list[str], np.ndarray, str, np.ndarray] | None:
        """pomdp_delay's Q and risk in one predicted world (``None``: no belief above the
        floor). With a belief over this driver's BRAKE deceleration, the observed worlds and
        the delay-aware spine are planned for each kept point with the belief given that
        point (a mode is kept where its share given the point is at least the floor)."""
        floor = self.cfg.planner.belief_floor
        joint, expired = belief.joint_view()
        rows: list[int] = []
        row_w: list[np.ndarray] = []
        brake: list[float] = []
        q_u = np.zeros(len(WARNINGS))
        risk_u = np.zeros(len(WARNINGS))
        mass_u = 0.0
        plans = None
        heaviest = -1.0
        for k in self._decel_points(belief):  # one point, the model's, without learning
            b, e = joint[k], expired[k]
            floor_k = floor * belief.decel_weights[k]
            observed = np.where(self.delay.u_mask, 0.0, b - e)
            roots_k = [int(i) for i in np.flatnonzero(observed >= floor_k)]
            rows += roots_k
            row_w.append(observed[roots_k])
            brake += [float(belief.brake_grid[k])] * len(roots_k)
            q_k, mass_k, plans_k, risk_k, _ = self.delay.evaluate(
                obs.scene.ego_s, obs.scene.ego_v, pred, b, e, floor_k, obs.scene.ego_a,
                self.search.param_rows(1, [float(belief.brake_grid[k])]),
                with_risk=self.cfg.planner.max_collision_risk is not None)
            q_u += q_k
            risk_u += risk_k
            mass_u += mass_k
            if mass_k > heaviest:
                heaviest, plans = mass_k, plans_k
        weights = np.concatenate(row_w)
        q = np.zeros(len(WARNINGS))
        risk = np.zeros(len(WARNINGS))
        tree_plan = ""
        if rows:
            q_obs, seqs, risk_obs, _ = self.search.evaluate(
                obs.scene.ego_s, obs.scene.ego_v, pred, rows, obs.scene.ego_a, brake)
            q += weights @ q_obs
            risk += weights @ risk_obs
            tree_plan = " ".join(WARNINGS[i] for i in seqs[int(np.argmax(weights))])
        total = float(weights.sum()) + mass_u
        if total <= 0.0:
            return None
        q = (q + q_u) / total
        risk = (risk + risk_u) / total
        # the plan: the optimal spine sequence that starts with the chosen warning
        plan = " ".join(WARNINGS[w] for w in plans[int(np.argmax(q))] if w >= 0) \
            if mass_u > 0.0 and plans is not None else tree_plan
        # the log shows the mode marginal
        marginal = np.where(self.delay.u_mask, 0.0, belief.belief - belief.just_expired)
        roots = [int(i) for i in np.flatnonzero(marginal >= floor)]
        return q, [*self._labels(roots), "UNOBSERVED"], np.append(marginal[roots], mass_u), \
            plan, risk


_DECISION_HOOKS = ("decide", "q_values", "roots", "worlds", "last_decision", "log_of",
                   "_rows", "_labels", "observe")
"""What a decision calls: an instance that sets one of these decides in Python."""
_PLANS: dict[tuple[int, ...], str] = {}
"""A plan's text by its warnings (plans recur: the decision log writes one per decision)."""
_PLANNING: dict[tuple, tuple] = {}
""":meth:`PlannerMethod.compiled_planning`'s tuples by searcher, planner settings, scenario and
vehicles (the objects kept with them, so that an identity is not reused while it is here)."""


@functools.lru_cache(maxsize=16)
def delay_search(search: TreeSearch) -> DelayAwareSearch:
    return DelayAwareSearch(search)
