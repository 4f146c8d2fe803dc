"""A delay-aware search (beyond the paper): the spine means "no reaction observed yet".

The paper's tree puts one root mode on its spine, so a planner reasoning about a BLIND root
assumes that at every later step it will *know* the driver is still blind, and that a
reaction to a warning shows one step later. With a reaction delay ``T_D`` it does not: for
``T_D`` after a warning a noticing driver acts exactly like a blind one. Planned this way,
the paper's MDP stops warning as soon as the belief moves to the delayed reactions, and
learns that the driver stayed blind only when ``T_D`` has passed (the reference run's mdp
collides at cut_in 8.5 m this way: results/paper/README.md, "What the comparison shows").

Here the spine carries the belief over every world in which no reaction has been observed:
the BLIND mass, every unexpired ``DELAY(BLIND -> .)`` packet, and the packets whose delay
expired exactly at a decision instant (their first reacting action is still to come). A
warning on the spine is issued in all of those worlds (its cost is weighted by their total
mass). The BLIND mass splits by ``T(BLIND, w)``; a new delay packet stays on the spine until
its reaction can be seen; a packet's trajectory is its rollout (blind, then its target),
changed only by what the transition table lets a warning do to a pending reaction (take-over
turns it into BRAKE at once) or to a just-expired target (e.g. a reflex brake of a startled,
now attentive driver). Observed worlds warn no more (the paper's simplification).

The optimum over warning sequences on this spine is found exactly by dynamic programming:
after the root's own packets have left the spine, the value is linear in the BLIND mass at
``t - L`` given the last ``L = floor(T_D / dt)`` warnings, so the state is those ``L``
warnings (``5^L`` states); the first steps, where the root's packets still are on the spine,
are enumerated. An exhaustive search over warning sequences in the tests confirms it.
"""

from __future__ import annotations

import numpy as np

from warnsim.config import MAX_DELAY_LAG, ConfigError
from warnsim.modes import BLIND, SAFE, Kind, ModeSpace
from warnsim.planner import kernel
from warnsim.planner.delay_kernel import (
    DelayModel,
    SpineValues,
    Unobserved,
    delay_dp,
    sequence_value,
)
from warnsim.planner.prediction import Prediction
from warnsim.planner.search import N_W, TreeSearch

NO_TAKEOVER = 1e200
"""The cost that keeps a later take-over out of the plans a risk is counted on (finite, so
that a zero mass times it is zero)."""


def check_delay_lag(T_D_steps: int, every: int) -> None:
    """The dynamic program's size: ``floor(T_D / planner.dt)`` at most
    :data:`~warnsim.config.MAX_DELAY_LAG` (it has ``5 ** lag`` states), else a
    :class:`ConfigError` naming ``driver.T_D``."""
    lag = T_D_steps // max(every, 1)
    if lag > MAX_DELAY_LAG:
        raise ConfigError("config", "driver.T_D", f"pomdp_delay needs floor(T_D / planner.dt) "
                          f"<= {MAX_DELAY_LAG} (its dynamic program has 5^that states); "
                          f"T_D = {T_D_steps} steps and dt = {every} steps give {lag}")


class DelayAwareSearch:
    """The delay-aware spine over a :class:`TreeSearch`'s models (same kernels, same tree
    structures for the observed part of the belief)."""

    def __init__(self, search: TreeSearch) -> None:
        self.search = search
        space: ModeSpace = search.space
        check_delay_lag(space.T_D_steps, search.every)
        self.space = space
        self.blind = space.index[BLIND]
        self.safe = space.index[SAFE]
        self.brake = space.index[space.fresh_brake()]
        pairs = [(Kind.BLIND, Kind.SAFE), (Kind.BLIND, Kind.BRAKE)]
        self.delays = np.array([space.index[space.fresh_delay(b, a)] for b, a in pairs],
                               dtype=np.int64) if space.T_D_steps else np.zeros(0, np.int64)
        self.delay_after = np.array([self.safe, self.brake][: len(self.delays)], dtype=np.int64)
        self.u_mask = np.array([m == BLIND or (m.kind is Kind.DELAY and m.before is Kind.BLIND)
                                for m in space.modes])
        H, K = search.horizon, search.n_steps
        # the modes a spine world can be in right after a warning at a spine node: what the
        # BLIND row and the rows of just-expired targets (SAFE, a fresh BRAKE) lead to
        mats = search.matrices
        # what a take-over converts a pending reaction to: BRAKE, or the AEB pseudo-mode
        self.takeover_target = len(space) if search.aeb else self.brake
        needed = {self.safe, self.brake, *self.delays.tolist()}
        for src in (self.blind, self.safe, self.brake):
            needed |= set(np.flatnonzero(mats[:, src, :].any(axis=0)).tolist())
        needed.discard(self.blind)
        self._grid_modes = np.array(sorted(needed), dtype=np.intp)
        steps, modes = np.meshgrid(np.arange(H), self._grid_modes, indexing="ij")
        self._roll_step = steps.ravel().astype(np.int64)
        self._roll_mode = modes.ravel()
        sched = np.zeros((len(self._roll_step), K), dtype=np.int8)
        for b, (t, j) in enumerate(zip(self._roll_step, self._roll_mode, strict=True)):
            n = K - t * search.every
            sched[b, :n] = search.schedules[j, :n]
        self._roll_sched = sched
        self.model = DelayModel(mats, self.blind, self.takeover_target, self.delays,
                                self.delay_after, space.T_D_steps, search.every)
        self._model = tuple(self.model)  # as delay_dp takes it

    def q_values(self, x0: float, v0: float, pred: Prediction, belief: np.ndarray,
                 just_expired: np.ndarray, floor: float, a0: float = 0.0
                 ) -> tuple[np.ndarray, float, np.ndarray]:
        """``(Q_U (W,), total unobserved mass, plans (W, H))`` for the unobserved part of
        ``belief``; ``plans[w]`` is the optimal warning sequence on the spine that starts
        with ``w`` (-1 where the spine has ended in a contact).

        ``just_expired`` is the mass that reached SAFE or BRAKE from a DELAY(BLIND -> .) in
        the estimator's last clock step (not yet corrected by any action).
        """
        return self.evaluate(x0, v0, pred, belief, just_expired, floor, a0)[:3]

    def evaluate(self, x0: float, v0: float, pred: Prediction, belief: np.ndarray,
                 just_expired: np.ndarray, floor: float, a0: float = 0.0,
                 params: np.ndarray | None = None, with_risk: bool = True
                 ) -> tuple[np.ndarray, float, np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`q_values` and the risk ``(W,)``: the collision probability, mass-weighted
        as Q_U is, when ``w`` is issued and the best warnings without a take-over follow on
        the spine (a take-over is not deferred on the model's word that a later one would be
        in time), and those plans ``(W, H)``; ``params`` ``(1, P)``: the parameter row to plan
        with (default: the searcher's); ``with_risk`` false skips the risk (zeros, and the
        plans of :meth:`q_values` in place of those without a take-over). After a first
        take-over no unobserved mass is left on the spine, so what follows it is moot."""
        s = self.search
        sp = self.space
        q0 = float(belief[self.blind]) if belief[self.blind] >= floor else 0.0
        root_idx = [i for i in np.flatnonzero(self.u_mask) if i != self.blind
                    and belief[i] >= floor]
        root_idx += [i for i in np.flatnonzero((just_expired > 0.0) & (just_expired >= floor))
                     if not self.u_mask[i]]
        masses = np.array([belief[i] if self.u_mask[i] else just_expired[i] for i in root_idx])
        total = q0 + float(masses.sum()) if len(root_idx) else q0
        if total <= 0.0:
            none = np.full((N_W, s.horizon), -1, dtype=np.int64)
            return np.zeros(N_W), 0.0, none, np.zeros(N_W), none
        spine_sched = np.array([s.schedules[self.blind]])
        roll_step = np.concatenate([self._roll_step, np.zeros(len(root_idx), np.int64)])
        roll_sched = np.concatenate([self._roll_sched, s.schedules[root_idx].reshape(
            len(root_idx), -1)]) if root_idx else self._roll_sched
        roll_root = np.zeros(len(roll_step), dtype=np.int64)
        no_rows = np.full(len(roll_step), -1, dtype=np.int64)
        tree = kernel.Branches(spine_sched, roll_root, roll_step, roll_sched,
                               np.full(1, -1, dtype=np.int64), no_rows, no_rows,
                               np.zeros(len(roll_step), dtype=np.int64))
        spine_rew, spine_coll, roll_rew, roll_coll = kernel.simulate_tree(
            float(x0), float(v0), float(a0), tuple(tree), tuple(pred.arrays),
            s.param_rows(1) if params is None else params, tuple(s.settings))
        returns = kernel.rollout_returns(roll_rew, roll_coll, roll_step, s.every, s.gamma,
                                         s.penalty)
        H = s.horizon
        n_grid = len(self._roll_step)
        g = np.full((H, s.n_modes), np.nan)  # NaN where no rollout: a use would show at once
        g[:, self._grid_modes] = returns[:n_grid].reshape(H, len(self._grid_modes))
        c = int(spine_coll[0])
        r_b = spine_rew[0].copy()
        if c >= 0:
            r_b[c // s.every] -= s.penalty
        alive = np.array([c < 0 or c >= t * s.every for t in range(H + 1)])
        clocks: list[int] = []
        rows: list[int] = []
        afters: list[int] = []
        for i in root_idx:
            m = sp.modes[i]
            if m.kind is Kind.DELAY:
                clocks.append(m.clock)
                rows.append(int(i))
                afters.append(self.safe if m.after is Kind.SAFE else self.brake)
            else:  # a just-expired target: its reaction is still to be seen
                clocks.append(0)
                rows.append(int(self.delays[0]) if len(self.delays) else int(i))
                afters.append(int(i))
        root = Unobserved(q0, masses.astype(float), np.array(clocks, dtype=np.int64),
                          np.array(rows, dtype=np.int64), np.array(afters, dtype=np.int64),
                          returns[n_grid:].astype(float))
        spine = SpineValues(r_b, alive, g, s.costs, s.gamma)
        q, plans = delay_dp(tuple(spine), self._model, tuple(root))
        if not with_risk:
            return q, total, plans, np.zeros(N_W), plans
        # the best plans without a later take-over, then each one's collision probability:
        # the same spine with 0/-1 collision indicators
        no_takeover = s.costs.copy()
        no_takeover[-1] = -NO_TAKEOVER
        _, warn_plans = delay_dp(tuple(spine._replace(costs=no_takeover)), self._model,
                                 tuple(root))
        hit_b = np.zeros(H)
        if c >= 0:
            hit_b[c // s.every] = -1.0
        hit_g = np.where(np.isnan(g), np.nan, 0.0)
        hit_g[:, self._grid_modes] = -(roll_coll[:n_grid] >= 0).reshape(
            H, len(self._grid_modes)).astype(float)
        hits = tuple(SpineValues(hit_b, alive, hit_g, np.zeros(N_W), 1.0))
        hit_root = tuple(root._replace(credit=-(roll_coll[n_grid:] >= 0).astype(float)))
        risk = np.array([-sequence_value(warn_plans[w], hits, self._model, hit_root)
                         for w in range(N_W)])
        return q, total, plans, risk, warn_plans


__all__ = ["DelayAwareSearch", "check_delay_lag"]
