"""A plain reference of the paper's searcher: loops, one branch at a time, written for clarity.

It shares no code with the compiled kernels beyond the models it searches over (the
vectorised numpy driver model, the integrator, the reward, the transition table, the
prediction's own leader lookup), so agreement is evidence that the fast search computes
eq. 10 on the tree of Fig. 4.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from warnsim import dynamics
from warnsim.aeb import RELEASE_THW, aeb_accel, aeb_released
from warnsim.config import Config
from warnsim.driver import DriverModel
from warnsim.modes import Kind, Mode
from warnsim.planner.prediction import Prediction
from warnsim.rewards import trajectory_reward
from warnsim.transition import TransitionModel
from warnsim.warning import WarningLevel

AEB = "AEB"
"""The system braking after a take-over (``takeover.model: aeb``): not a driver mode."""


class ReferenceSearch:
    def __init__(self, cfg: Config, model: DriverModel, transition: TransitionModel,
                 every: int) -> None:
        self.cfg = cfg
        self.model = model
        self.transition = transition
        self.space = transition.space
        self.every = every
        self.H = cfg.planner.horizon
        self.K = self.H * every
        self.gamma = cfg.planner.discount
        self.penalty = cfg.planner.collision_penalty
        self.cost = {w: cfg.reward.warning_cost.of(w.name) for w in WarningLevel}
        if cfg.planner.takeover_cost is not None:
            self.cost[WarningLevel.takeover] = cfg.planner.takeover_cost
        self.aeb = cfg.takeover.model.value == "aeb"
        self.aeb_params = np.array(cfg.takeover.vector(model.decel_max, model.step_length))

    def dist(self, mode, w: WarningLevel) -> dict:
        """T(mode, w); with the AEB a take-over leads to the system braking (``AEB``)."""
        if mode == AEB:
            return {AEB: 1.0}
        if self.aeb and w is WarningLevel.takeover:
            return {AEB: 1.0}
        return self.transition.distribution(mode, w)

    def branch(self, mode, x: float, v: float, k0: int, pred: Prediction, a: float = 0.0):
        """One branch without warnings from simulation step k0: its rewards per planner step,
        its first contact step (or None) and its states (x, v, last applied a) at every step
        from k0. ``AEB`` brakes by the AEB law until it hands back, then acts SAFE."""
        rewards = [0.0] * self.H
        states = [(x, v, a)]
        contact = None
        dt = self.model.step_length
        m = self.model
        for k in range(k0, self.K):
            gap, v_lead = pred.leader_at(k, x)
            if mode == AEB and aeb_released(v, gap, v_lead, float(self.aeb_params[RELEASE_THW])):
                mode = Mode(Kind.SAFE)
            if mode == AEB:
                cmd = aeb_accel(a, v, gap, v_lead, pred.leader_accel_at(k, x), self.aeb_params)
                cmd = min(max(cmd, -m.decel_max, -v / dt), m.accel_max)
            else:
                with np.errstate(invalid="ignore"):
                    means = m.behaviour_means(v, gap, v_lead, pred.leader_accel_at(k, x), a)
                cmd = float(means[int(mode.behaviour)])
            x_new, v_new, applied = (float(q) for q in dynamics.step(x, v, cmd, dt))
            if contact is None:
                rewards[k // self.every] += float(trajectory_reward(v, applied,
                                                                    self.cfg.reward))
            x, v, a = x_new, v_new, applied
            states.append((x, v, a))
            if mode != AEB:
                mode = mode.advance(self.space.T_R_steps)
            if contact is None and pred.leader_at(k + 1, x)[0] < 0.0:
                contact = k
        return rewards, contact, states

    def returns_from(self, rewards, contact, t0: int) -> float:
        g = sum(self.gamma ** (t - t0) * rewards[t] for t in range(t0, self.H))
        if contact is not None:
            g -= self.penalty * self.gamma ** (contact // self.every - t0)
        return g

    def tree(self, root: Mode, x0: float, v0: float, pred: Prediction, a0: float = 0.0):
        """Spine, spine modes per planner step, and G(t, outcome) for every branch-off."""
        spine_rew, spine_contact, states = self.branch(root, x0, v0, 0, pred, a0)
        modes = [root]
        m = root
        for _ in range(self.K):
            m = m.advance(self.space.T_R_steps)
            modes.append(m)
        spine_modes = [modes[t * self.every] for t in range(self.H)]
        rollouts = {}
        for t, m_t in enumerate(spine_modes):
            x, v, a = states[t * self.every]
            for w in WarningLevel:
                for outcome in self.dist(m_t, w):
                    if outcome != m_t and (t, outcome) not in rollouts:
                        rew, contact, _ = self.branch(outcome, x, v, t * self.every, pred, a)
                        rollouts[(t, outcome)] = self.returns_from(rew, contact, t)
        return spine_rew, spine_contact, spine_modes, rollouts

    def alive(self, spine_contact, t: int) -> bool:
        return spine_contact is None or spine_contact >= t * self.every

    def q_values(self, root: Mode, x0: float, v0: float, pred: Prediction, a0: float = 0.0
                 ) -> np.ndarray:
        spine_rew, contact, modes, rollouts = self.tree(root, x0, v0, pred, a0)

        def r_spine(t: int) -> float:
            r = spine_rew[t]
            if contact is not None and contact // self.every == t:
                r -= self.penalty
            return r

        def q(t: int, w: WarningLevel) -> float:
            total = self.cost[w]
            for outcome, p in self.dist(modes[t], w).items():
                if outcome == modes[t]:
                    total += p * (r_spine(t) + self.gamma * value(t + 1))
                else:
                    total += p * rollouts[(t, outcome)]
            return total

        memo: dict[int, float] = {}

        def value(t: int) -> float:
            if t == self.H or not self.alive(contact, t):
                return 0.0
            if t not in memo:
                memo[t] = max(q(t, w) for w in WarningLevel)
            return memo[t]

        if not self.alive(contact, 0):
            return np.zeros(len(WarningLevel))
        return np.array([q(0, w) for w in WarningLevel])

    def exhaustive(self, root: Mode, x0: float, v0: float, pred: Prediction) -> np.ndarray:
        """max over every warning sequence on the spine (5^H of them), grouped by w_0, of the
        expected return under the same simplification (branch-offs warn no more)."""
        spine_rew, contact, modes, rollouts = self.tree(root, x0, v0, pred)
        best = np.full(len(WarningLevel), -math.inf)
        for seq in itertools.product(list(WarningLevel), repeat=self.H):
            reach, total = 1.0, 0.0
            for t, w in enumerate(seq):
                if not self.alive(contact, t):
                    break
                dist = self.dist(modes[t], w)
                stay = dist.get(modes[t], 0.0)
                r_t = spine_rew[t] - (self.penalty if contact is not None
                                      and contact // self.every == t else 0.0)
                step = self.cost[w] + stay * r_t + sum(
                    p * rollouts[(t, o)] for o, p in dist.items() if o != modes[t])
                total += self.gamma ** t * reach * step
                reach *= stay
            best[seq[0]] = max(best[seq[0]], total)
        return best


def exhaustive_unobserved(ref: ReferenceSearch, worlds: list[tuple[Mode, float]], x0: float,
                          v0: float, pred: Prediction, sequences: list | None = None,
                          a0: float = 0.0) -> np.ndarray:
    """The delay-aware spine by brute force: for every warning sequence, every world is
    simulated on its own. A world hears the warnings (and pays their cost) while no
    reaction has been observed in it -- while every action it took since the decision was
    blind -- and warns no more afterwards. Returns max over sequences, grouped by w_0
    (over the given ``sequences`` only, when given; -inf for a w_0 none starts with)."""
    every, H, gamma = ref.every, ref.H, ref.gamma
    dt = ref.model.step_length
    memo: dict = {}

    def step(mode, x: float, v: float, a: float, t: int):
        """One planner step of one world: (mode, x, v, a, reward, contact, all blind); the
        AEB (after a take-over) brakes by its law until it hands back, then acts SAFE."""
        reward, blind_all = 0.0, True
        m = ref.model
        for k in range(t * every, (t + 1) * every):
            gap, v_lead = pred.leader_at(k, x)
            if mode == AEB and aeb_released(v, gap, v_lead, float(ref.aeb_params[RELEASE_THW])):
                mode = Mode(Kind.SAFE)
            if mode == AEB:
                blind_all = False
                cmd = min(max(aeb_accel(a, v, gap, v_lead, pred.leader_accel_at(k, x),
                                        ref.aeb_params), -m.decel_max, -v / dt), m.accel_max)
            else:
                blind_all &= mode.behaviour is Kind.BLIND
                with np.errstate(invalid="ignore"):
                    cmd = float(m.behaviour_means(v, gap, v_lead, pred.leader_accel_at(k, x),
                                                  a)[int(mode.behaviour)])
            x2, v2, applied = (float(q) for q in dynamics.step(x, v, cmd, dt))
            reward += float(trajectory_reward(v, applied, ref.cfg.reward))
            x, v, a = x2, v2, applied
            if mode != AEB:
                mode = mode.advance(ref.space.T_R_steps)
            if pred.leader_at(k + 1, x)[0] < 0.0:
                return mode, x, v, a, reward, True, blind_all
        return mode, x, v, a, reward, False, blind_all

    def world_return(mode, x: float, v: float, a: float, t: int, unobserved: bool,
                     seq: tuple):
        """Discounted return from node t of one world under the rest of the sequence."""
        if t == H:
            return 0.0
        key = (mode, x, v, a, t, unobserved, seq[t:] if unobserved else ())
        if key in memo:
            return memo[key]
        total = 0.0
        if unobserved:
            total += gamma ** t * ref.cost[seq[t]]
            outcomes = ref.dist(mode, seq[t])
        else:
            outcomes = {mode: 1.0}
        for m, p in outcomes.items():
            m2, x2, v2, a2, r, contact, blind_all = step(m, x, v, a, t)
            g = gamma ** t * r
            if contact:
                g -= gamma ** t * ref.penalty
            else:
                g += world_return(m2, x2, v2, a2, t + 1, unobserved and blind_all, seq)
            total += p * g
        memo[key] = total
        return total

    best = np.full(len(WarningLevel), -math.inf)
    for seq in sequences if sequences is not None else itertools.product(list(WarningLevel),
                                                                         repeat=H):
        total = sum(p * world_return(m, x0, v0, a0, 0, True, seq) for m, p in worlds)
        best[seq[0]] = max(best[seq[0]], total)
    return best
