"""The optimal warning searcher of paper section V (algorithms 1-3, eq. 10), fast.

For a root mode, the *spine* is the branch on which the driver keeps that mode (did not
notice; a clocked mode's clock runs); at every spine step each other outcome of
``T(mode, w)`` becomes one rollout to the horizon with no further warning. All spines and
rollouts of a decision -- for every root mode of a POMDP decision at once -- are simulated
in one compiled call (:mod:`warnsim.planner.kernel`), then eq. 10 is propagated back along
each spine. The structure of a root's tree (which rollouts, with which probabilities under
which warning) depends only on the root mode and is cached.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from warnsim.config import Config
from warnsim.driver import DriverModel
from warnsim.modes import AEB_B, BRAKE_B, ModeSpace
from warnsim.planner import kernel
from warnsim.planner.prediction import Prediction
from warnsim.transition import TransitionModel
from warnsim.warning import WARNINGS

N_W = len(WARNINGS)


@dataclass(frozen=True)
class TreeStructure:
    """What a root mode's tree is made of (no scene in it: cacheable)."""

    spine_sched: np.ndarray  # (K,) behaviour per simulation step
    spine_modes: np.ndarray  # (H,) mode index on the spine at each planner step
    roll_step: np.ndarray  # (B,) planner step at which each rollout branches off
    roll_mode: np.ndarray  # (B,) its mode index at that step
    roll_sched: np.ndarray  # (B, K) behaviours from its own start
    roll_prob: np.ndarray  # (B, W) probability of its outcome under each warning
    stay_prob: np.ndarray  # (H, W) probability that the spine's mode is unchanged
    roll_parent: np.ndarray  # (B,) the branch whose first steps it repeats: -1 the spine,
    # else an earlier rollout from the same step (kernel.Branches')
    roll_shared: np.ndarray  # (B,) how many steps from its start it repeats them


@dataclass(frozen=True)
class RootBatch:
    """The trees of a set of root modes, stacked as the kernel takes them."""

    spine_sched: np.ndarray  # (R, K)
    roll_root: np.ndarray  # (B,) the root row each rollout belongs to
    roll_step: np.ndarray  # (B,)
    roll_sched: np.ndarray  # (B, K)
    roll_prob: np.ndarray  # (B, W)
    stay_prob: np.ndarray  # (R, H, W)
    spine_same: np.ndarray  # (R,) an earlier row of the same mode whose spine never brakes
    roll_same: np.ndarray  # (B,) that row's same rollout, where neither it nor its spine
    # before it brakes (the rows then differ only in a deceleration they never use), or -1
    roll_parent: np.ndarray  # (B,) the structures' roll_parent, as rows of the batch
    roll_shared: np.ndarray  # (B,)

    @cached_property
    def branches(self) -> kernel.Branches:
        """The schedules as the kernels take them (built once per batch)."""
        return kernel.Branches(self.spine_sched, self.roll_root, self.roll_step,
                               self.roll_sched, self.spine_same, self.roll_same,
                               self.roll_parent, self.roll_shared)

    @cached_property
    def outcomes(self) -> kernel.Outcomes:
        """The warnings' probabilities as the kernels take them (built once per batch)."""
        return kernel.Outcomes(self.roll_prob, self.stay_prob)


def _repeats(spine_sched: np.ndarray, start: np.ndarray, roll_sched: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray]:
    """Which branch each rollout repeats over its first steps, and for how many: its spine
    (-1) or an earlier rollout from the same step (its index), whichever shares the longer
    run of behaviours from the rollout's start (the same behaviours from the same state:
    the same steps), never through an ``AEB_B`` step (a rollout's AEB starts afresh)."""
    n_k = spine_sched.shape[0]
    parent = np.full(len(start), -1, dtype=np.int64)
    shared = np.zeros(len(start), dtype=np.int64)
    for b, s0 in enumerate(start.tolist()):
        own = roll_sched[b, :n_k - s0]
        candidates = [(-1, spine_sched[s0:])] + [
            (c, roll_sched[c, :n_k - s0]) for c in range(b) if start[c] == s0]
        for c, other in candidates:
            same = (own == other) & (own != AEB_B)
            n = int(np.argmin(same)) if not same.all() else len(own)
            if n > shared[b]:
                parent[b], shared[b] = c, n
    return parent, shared


MAX_BATCHES = 4096
"""Root sets whose stacked trees a searcher keeps (then it starts afresh)."""


class TreeSearch:
    """Searcher for one episode's models: a mode space, a transition model, a driver model.

    ``q_values(scene_x, scene_v, prediction, roots)`` returns ``Q`` of every warning at
    every root mode (rows) and the warning sequences along each spine.
    """

    def __init__(self, cfg: Config, model: DriverModel, space: ModeSpace,
                 transition: TransitionModel, every: int) -> None:
        p = cfg.planner
        self.space = space
        self.transition = transition
        self.every = every
        self.dt = model.step_length
        self.horizon = p.horizon
        self.n_steps = p.horizon * every
        self.gamma = p.discount
        self.penalty = p.collision_penalty
        self.costs = np.array([cfg.reward.warning_cost.of(w) for w in WARNINGS])
        if p.takeover_cost is not None:
            self.costs[-1] = p.takeover_cost
        idm = model.idm
        rw = cfg.reward
        self.aeb = cfg.takeover.model.value == "aeb"
        row = {"v0": idm.v0, "T": idm.T, "s0": idm.s0, "a": idm.a, "b": idm.b,
               "delta": idm.delta, "a_decelerate": model.a_decelerate,
               "accel_max": model.accel_max, "decel_max": model.decel_max,
               "dt": model.step_length, "w_v": rw.w_v, "w_acc": rw.w_acc,
               "v_desire": rw.v_desire,
               **dict(zip(kernel.AEB_FIELDS, cfg.takeover.vector(model.decel_max,
                                                                 model.step_length),
                          strict=True)),
               **dict(zip(kernel.CF_FIELDS, model.vector, strict=True))}
        if set(row) != set(kernel.PARAM_FIELDS):
            raise AssertionError(f"parameter row {sorted(row)} is not kernel.PARAM_FIELDS")
        self.params = np.array([row[f] for f in kernel.PARAM_FIELDS], dtype=float)
        # the numbers every decision's kernels take
        self.settings = kernel.SearchSettings(self.every, self.horizon, self.gamma,
                                              self.penalty, self.costs)
        self._structures: dict[int, TreeStructure] = {}
        self._batches: dict[tuple[int, ...], RootBatch] = {}
        self._rows: dict[tuple[int, tuple[float, ...] | None], np.ndarray] = {}

    def param_rows(self, n: int, brake: Sequence[float] | None = None) -> np.ndarray:
        """``(n, P)``: the parameter row of each of ``n`` spines, with ``brake[r]`` as row
        ``r``'s BRAKE acceleration (``None``: the driver model's ``a_decelerate``)."""
        key = (n, None if brake is None else tuple(brake))
        rows = self._rows.get(key)
        if rows is None:
            if len(self._rows) >= MAX_BATCHES:
                self._rows.clear()
            rows = np.tile(self.params, (n, 1))
            if brake is not None:
                rows[:, kernel.P_A_DECELERATE] = brake
            self._rows[key] = rows
        return rows

    @property
    def n_modes(self) -> int:
        """Modes of the planner's model: the mode space's, and with the AEB one more, the
        pseudo-mode ``AEB`` (index ``len(space)``) that a take-over sends every mode to."""
        return len(self.space) + int(self.aeb)

    @cached_property
    def matrices(self) -> np.ndarray:
        """``(W, n_modes, n_modes)``: the transition table, with the AEB the take-over row
        redirected to the AEB pseudo-mode (which every warning leaves as it is)."""
        mats = self.transition.matrices
        if not self.aeb:
            return mats
        n = len(self.space)
        out = np.zeros((mats.shape[0], n + 1, n + 1))
        out[:, :n, :n] = mats
        out[-1, :, :] = 0.0  # takeover
        out[-1, :, n] = 1.0
        out[:, n, :] = 0.0
        out[:, n, n] = 1.0
        return out

    @cached_property
    def mode_after(self) -> np.ndarray:
        """``(n, K + 1)``: index of mode ``i`` after ``k`` simulation steps on its own."""
        n = len(self.space)
        advance = np.append(self.space.advance, n) if self.aeb else self.space.advance
        out = np.empty((self.n_modes, self.n_steps + 1), dtype=np.intp)
        out[:, 0] = np.arange(self.n_modes)
        for k in range(self.n_steps):
            out[:, k + 1] = advance[out[:, k]]
        return out

    @cached_property
    def schedules(self) -> np.ndarray:
        """``(n_modes, K)``: behaviour of mode ``i`` at each step of its own trajectory (the
        AEB pseudo-mode: ``AEB_B`` throughout; the kernel hands back to SAFE)."""
        behaviour = np.append(self.space.behaviour, AEB_B) if self.aeb \
            else self.space.behaviour
        return behaviour[self.mode_after[:, :-1]].astype(np.int8)

    def structure(self, root: int) -> TreeStructure:
        s = self._structures.get(root)
        if s is None:
            s = self._structures[root] = self._build(root)
        return s

    def _build(self, root: int) -> TreeStructure:
        mats = self.matrices
        spine_modes = self.mode_after[root, :: self.every][: self.horizon]
        steps, modes, probs = [], [], []
        stay = np.empty((self.horizon, N_W))
        for t, m in enumerate(spine_modes):
            rows = mats[:, m, :]  # (W, n)
            stay[t] = rows[:, m]
            for j in np.flatnonzero(rows.any(axis=0)):
                if j != m:
                    steps.append(t)
                    modes.append(j)
                    probs.append(rows[:, j])
        roll_sched = np.zeros((len(steps), self.n_steps), dtype=np.int8)
        for b, (t, j) in enumerate(zip(steps, modes, strict=True)):
            n = self.n_steps - t * self.every
            roll_sched[b, :n] = self.schedules[j, :n]
        spine_sched = self.schedules[root].copy()
        parent, shared = _repeats(spine_sched, np.array(steps, dtype=np.int64) * self.every,
                                  roll_sched)
        return TreeStructure(
            spine_sched=spine_sched, spine_modes=spine_modes,
            roll_step=np.array(steps, dtype=np.int64), roll_mode=np.array(modes, dtype=np.intp),
            roll_sched=roll_sched, roll_prob=np.array(probs).reshape(len(steps), N_W),
            stay_prob=stay, roll_parent=parent, roll_shared=shared)

    @cached_property
    def every_tree(self) -> tuple[np.ndarray, ...]:
        """Every root mode's tree, stacked as :class:`~warnsim.planner.decision_kernel.Planning`
        takes them: ``(spine_sched (m, K), roll_start (m + 1,), roll_step, roll_sched,
        roll_prob, stay_prob (m, H, W), roll_parent, roll_shared)``; mode ``i``'s rollouts are
        rows
        ``roll_start[i]:roll_start[i + 1]``, in :meth:`structure`'s order (a batch of roots
        is these rows, one root after another)."""
        structs = [self.structure(r) for r in range(len(self.space))]
        start = np.cumsum([0, *(len(s.roll_step) for s in structs)], dtype=np.int64)
        return (np.stack([s.spine_sched for s in structs]), start,
                np.concatenate([s.roll_step for s in structs]).astype(np.int64),
                np.concatenate([s.roll_sched for s in structs]),
                np.concatenate([s.roll_prob for s in structs]),
                np.stack([s.stay_prob for s in structs]),
                np.concatenate([s.roll_parent for s in structs]).astype(np.int64),
                np.concatenate([s.roll_shared for s in structs]).astype(np.int64))

    def batch(self, roots: Sequence[int]) -> RootBatch:
        """The trees of ``roots`` stacked for the kernel (cached per root set: a POMDP's set
        of modes above the belief floor recurs from decision to decision)."""
        key = tuple(roots)
        b = self._batches.get(key)
        if b is None:
            if len(self._batches) >= MAX_BATCHES:
                self._batches.clear()
            structs = [self.structure(r) for r in roots]
            spine_same, roll_same = self._same(roots, structs)
            start = np.cumsum([0] + [len(s.roll_step) for s in structs])
            roll_parent = np.concatenate([np.where(s.roll_parent >= 0, s.roll_parent + start[i],
                                                   -1) for i, s in enumerate(structs)])
            b = self._batches[key] = RootBatch(
                spine_sched=np.stack([s.spine_sched for s in structs]),
                roll_root=np.concatenate([np.full(len(s.roll_step), i, dtype=np.int64)
                                          for i, s in enumerate(structs)]),
                roll_step=np.concatenate([s.roll_step for s in structs]),
                roll_sched=np.concatenate([s.roll_sched for s in structs]),
                roll_prob=np.concatenate([s.roll_prob for s in structs]),
                stay_prob=np.stack([s.stay_prob for s in structs]),
                spine_same=spine_same, roll_same=roll_same,
                roll_parent=roll_parent.astype(np.int64),
                roll_shared=np.concatenate([s.roll_shared for s in structs]))
        return b

    def _same(self, roots: Sequence[int], structs: list[TreeStructure]
              ) -> tuple[np.ndarray, np.ndarray]:
        """Which rows of a batch repeat an earlier row's trajectories: a root mode planned once
        per BRAKE deceleration has, in its later rows, the same spine where the spine never
        brakes, and the same rollout where neither the rollout nor its spine before it does."""
        spine_same = np.full(len(roots), -1, dtype=np.int64)
        roll_same = np.full(sum(len(s.roll_step) for s in structs), -1, dtype=np.int64)
        first: dict[int, int] = {}
        start = np.cumsum([0] + [len(s.roll_step) for s in structs])
        for row, (mode, s) in enumerate(zip(roots, structs, strict=True)):
            if mode not in first:
                first[mode] = row
                continue
            src = first[mode]
            spine_brakes = s.spine_sched == BRAKE_B
            if not spine_brakes.any():
                spine_same[row] = src
            before = np.concatenate([[0], np.cumsum(spine_brakes)])
            for j, t in enumerate(s.roll_step):
                if not before[t * self.every] and not (s.roll_sched[j] == BRAKE_B).any():
                    roll_same[start[row] + j] = start[src] + j
        return spine_same, roll_same

    def _check(self, pred: Prediction) -> None:
        if pred.steps < self.n_steps:
            raise ValueError(f"prediction covers {pred.steps} steps, the horizon needs "
                             f"{self.n_steps}")

    def simulate(self, x0: float, v0: float, pred: Prediction, roots: list[int],
                 a0: float = 0.0
                 ) -> tuple[list[TreeStructure], tuple[np.ndarray, ...], np.ndarray]:
        """Simulate every spine and rollout of ``roots``; returns the structures, the kernel's
        outputs and each rollout's root row."""
        self._check(pred)
        b = self.batch(roots)
        out = kernel.simulate_tree(float(x0), float(v0), float(a0), tuple(b.branches),
                                   tuple(pred.arrays), self.param_rows(len(roots)),
                                   tuple(self.settings))
        return [self.structure(r) for r in roots], out, b.roll_root

    def q_values(self, x0: float, v0: float, pred: Prediction, roots: list[int],
                 a0: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """``(Q (R, W), warning sequences (R, H))`` for the root modes ``roots``; ``a0`` is
        the ego's acceleration of the last step (where an AEB branch's jerk limit starts).
        One compiled call (:func:`kernel.search_tree`)."""
        return self.evaluate(x0, v0, pred, roots, a0)[:2]

    def evaluate(self, x0: float, v0: float, pred: Prediction, roots: list[int],
                 a0: float = 0.0, brake: Sequence[float] | None = None
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`q_values`, the risk ``(R, W)`` (the probability of a collision within the
        horizon when ``w`` is issued and the best warnings without a take-over follow) and
        those warnings ``(R, H)``, with ``brake[r]`` the BRAKE acceleration of root row ``r``
        (a root mode may come once per point of the driver's deceleration; ``None``: the
        model's)."""
        self._check(pred)
        b = self.batch(roots)
        return kernel.search_tree(float(x0), float(v0), float(a0), tuple(b.branches),
                                  tuple(b.outcomes), tuple(pred.arrays),
                                  self.param_rows(len(roots), brake), tuple(self.settings))
