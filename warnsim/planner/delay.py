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

import math
from typing import NamedTuple

import numpy as np

from warnsim._jit import njit
from warnsim.config import MAX_DELAY_LAG, ConfigError
from warnsim.modes import BLIND, SAFE, Kind, ModeSpace
from warnsim.planner import kernel
from warnsim.planner.prediction import Prediction
from warnsim.planner.search import N_W, TreeSearch


class DelayModel(NamedTuple):
    """The driver model the delay-aware spine plans with (one per searcher)."""

    mats: np.ndarray
    """``(W, n, n)`` float: the transition table ``T(mode, w)`` (with the AEB pseudo-mode when
    the take-over is the AEB: :attr:`TreeSearch.matrices`)."""
    blind: int
    """BLIND's mode index."""
    brake: int
    """What a take-over turns a pending reaction into: a fresh BRAKE's mode index, or the AEB
    pseudo-mode's."""
    delays: np.ndarray
    """``(D,)`` int64: the fresh DELAY(BLIND -> .) modes."""
    delay_after: np.ndarray
    """``(D,)`` int64: their target modes."""
    t_d: int
    """The reaction delay ``T_D`` in simulation steps."""
    every: int
    """Simulation steps per planner step."""


class SpineValues(NamedTuple):
    """What the spine's nodes are worth: the blind spine's rewards, the rollouts' returns, the
    warnings' costs, the discount (or, for a risk, the 0/-1 collision indicators with no costs
    and ``gamma`` 1)."""

    r_b: np.ndarray
    """``(H,)`` float: the blind spine's reward per planner step (penalty included)."""
    alive: np.ndarray
    """``(H + 1,)`` bool: no contact before that node."""
    g: np.ndarray
    """``(H, n)`` float: the rollout return from each node for each mode (NaN where none)."""
    costs: np.ndarray
    """``(W,)`` float: each warning's cost."""
    gamma: float
    """The discount per planner step."""


class Packets(NamedTuple):
    """Delay packets on the spine: the mass of a DELAY(BLIND -> .) world that has not shown a
    reaction yet (arrays ``(P,)``; a packet off the spine has zero mass)."""

    mass: np.ndarray
    """float: its probability mass."""
    te: np.ndarray
    """int64: the spine node at which it left the BLIND mass."""
    clock: np.ndarray
    """int64: simulation steps of blind acting left (0: just expired, reaction not yet
    seen)."""
    row: np.ndarray
    """int64: the DELAY mode whose row of the transition table a warning applies to it."""
    after: np.ndarray
    """int64: its target mode (SAFE or BRAKE)."""
    credit: np.ndarray
    """float: the discounted return credited for it when it entered the spine."""


class Unobserved(NamedTuple):
    """The unobserved part of the belief at the root: the BLIND mass and the root's own
    packets (as :class:`Packets`, all entered at node 0; arrays ``(P0,)``)."""

    blind: float
    """BLIND's mass."""
    mass: np.ndarray
    """float: each root packet's mass."""
    clock: np.ndarray
    """int64: its clock (simulation steps of blind acting left; 0: a just-expired target)."""
    row: np.ndarray
    """int64: its DELAY row mode."""
    after: np.ndarray
    """int64: its target mode."""
    credit: np.ndarray
    """float: its credited return (its rollout's, undiscounted: it starts at node 0)."""


class Credit(NamedTuple):
    """What :func:`_credit` reads besides the packets, and only that: the helpers of the
    innermost loops take no array they do not read (a call that is not inlined copies every
    array of a named tuple argument; measured: one array more here made the dynamic program
    about 15 % slower)."""

    r_b: np.ndarray
    """``(H,)`` float: :attr:`SpineValues.r_b`."""
    cum_b: np.ndarray
    """``(H + 1,)`` float: the blind spine's discounted reward before each node."""
    g: np.ndarray
    """``(H, n)`` float: :attr:`SpineValues.g`."""
    mats: np.ndarray
    """``(W, n, n)`` float: :attr:`DelayModel.mats`."""
    costs: np.ndarray
    """``(W,)`` float: :attr:`SpineValues.costs`."""
    gamma: float
    """:attr:`SpineValues.gamma`."""
    blind: int
    """:attr:`DelayModel.blind`."""
    brake: int
    """:attr:`DelayModel.brake`."""


@njit
def _credit_of(spine: SpineValues, model: DelayModel) -> Credit:
    """The :class:`Credit` of a spine (its discounted blind rewards summed)."""
    r_b, gamma = spine.r_b, spine.gamma
    horizon = r_b.shape[0]
    cum_b = np.zeros(horizon + 1)
    for t in range(horizon):
        cum_b[t + 1] = cum_b[t] + gamma**t * r_b[t]
    return Credit(r_b, cum_b, spine.g, model.mats, spine.costs, gamma, model.blind,
                  model.brake)


@njit(helper=True)
def _credit(t: int, w: int, q: float, pk: Packets, cr: Credit) -> float:
    """Everything credited at spine node ``t`` under warning ``w`` (absolute discounting),
    ``q`` the BLIND mass there: the warning's cost in every unobserved world, the BLIND
    mass's split, and what the warning does to each packet still on the spine (``pk.clock``
    > 0: pending, = 0: just expired; packets off the spine have zero mass)."""
    mats, blind, brake = cr.mats, cr.blind, cr.brake
    r_b, cum_b, g, costs, gamma = cr.r_b, cr.cum_b, cr.g, cr.costs, cr.gamma
    pk_mass, pk_te, pk_clock, pk_row, pk_after, pk_credit = pk.mass, pk.te, pk.clock, \
        pk.row, pk.after, pk.credit
    disc = gamma**t
    total_mass = q
    for p in range(pk_mass.shape[0]):
        total_mass += pk_mass[p]
    out = disc * costs[w] * total_mass
    split = mats[w, blind, blind] * r_b[t]
    for j in range(mats.shape[2]):
        if j != blind and mats[w, blind, j] > 0.0:
            split += mats[w, blind, j] * g[t, j]
    out += disc * q * split
    for p in range(pk_mass.shape[0]):
        m = pk_mass[p]
        if m == 0.0:
            continue
        if pk_clock[p] > 0:  # reaction pending: only a conversion to BRAKE changes it
            conv = mats[w, pk_row[p], brake]
            if conv > 0.0:
                converted = cum_b[t] - cum_b[pk_te[p]] + disc * g[t, brake] - pk_credit[p]
                out += m * conv * converted
        else:  # just expired, not yet seen: the target mode hears the warning
            a = pk_after[p]
            for j in range(mats.shape[2]):
                if j != a and mats[w, a, j] > 0.0:
                    out += m * disc * mats[w, a, j] * (g[t, j] - g[t, a])
    return out


@njit(helper=True)
def _pass_on(w: int, pk_mass: np.ndarray, pk_clock: np.ndarray, pk_row: np.ndarray,
             mats: np.ndarray, every: int) -> None:
    """Packets one planner step later (their :class:`Packets` arrays ``mass``, ``clock``,
    ``row``): pending ones keep what ``w`` left unchanged, clocks run, and packets whose
    reaction has been seen leave the spine."""
    for p in range(pk_mass.shape[0]):
        if pk_mass[p] == 0.0:
            continue
        if pk_clock[p] > 0:
            pk_mass[p] *= mats[w, pk_row[p], pk_row[p]]
        else:
            pk_mass[p] = 0.0
        pk_clock[p] -= every
        if pk_clock[p] < 0:
            pk_mass[p] = 0.0


@njit(helper=True)
def _head(seq: np.ndarray, cr: Credit, alive: np.ndarray, model: DelayModel,
          root: Unobserved, work: Packets, qs: np.ndarray, base: float) -> tuple[float, bool]:
    """``base`` (the root's packets' own credit: summed once by the caller, not here in
    every one of the ``W ** first`` sequences the dynamic program enumerates -- measured 14 %
    of it) plus what the spine credits over its first ``first = len(seq)`` nodes under the
    warnings ``seq``, with the actual masses; ``alive``: :attr:`SpineValues.alive`; ``work``
    holds the packets (the root's, then one per fresh delay and node: ``len(root.mass) +
    first * D`` of them), ``qs[t]`` is set to the BLIND mass at node ``t``. Returns (that
    total, whether the spine's contact ended it)."""
    mats, blind, delays, delay_after = model.mats, model.blind, model.delays, \
        model.delay_after
    t_d, every = model.t_d, model.every
    g, gamma = cr.g, cr.gamma
    first = seq.shape[0]
    mass, te_a, clock, row, after, credit = work.mass, work.te, work.clock, work.row, \
        work.after, work.credit
    n_d = delays.shape[0]
    n_root = root.mass.shape[0]
    total = base
    mass[:] = 0.0
    for p in range(n_root):
        mass[p] = root.mass[p]
        te_a[p] = 0
        clock[p] = root.clock[p]
        row[p] = root.row[p]
        after[p] = root.after[p]
        credit[p] = root.credit[p]
    q = root.blind
    ended = False
    for t in range(first):
        qs[t] = q
        if not alive[t]:
            ended = True
            break
        w = seq[t]
        total += _credit(t, w, q, work, cr)
        _pass_on(w, mass, clock, row, mats, every)
        for d in range(n_d):
            p = n_root + t * n_d + d
            mass[p] = q * mats[w, blind, delays[d]]
            te_a[p] = t
            clock[p] = t_d - every
            row[p] = delays[d]
            after[p] = delay_after[d]
            credit[p] = gamma**t * g[t, delays[d]]
            if clock[p] < 0:
                mass[p] = 0.0
        q *= mats[w, blind, blind]
    qs[first] = q
    return total, ended


@njit
def _packets(n: int) -> Packets:
    """``n`` empty packets (zero mass: off the spine)."""
    return Packets(np.zeros(n), np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64),
                   np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64), np.zeros(n))


@njit
def sequence_value(seq: np.ndarray, spine_fields: tuple, model_fields: tuple,
                   root_fields: tuple) -> float:
    """The delay-aware spine's value of one whole warning sequence ``seq`` ``(H,)`` (what
    :func:`delay_dp` maximises): with 0/-1 collision indicators for the rewards and returns,
    no costs and ``gamma`` 1, minus the collision probability it carries (mass-weighted).
    The other arguments as :func:`delay_dp`'s."""
    spine, model, root = SpineValues(*spine_fields), DelayModel(*model_fields), \
        Unobserved(*root_fields)
    horizon = spine.r_b.shape[0]
    n_all = root.mass.shape[0] + horizon * model.delays.shape[0]
    base = 0.0
    for p in range(root.mass.shape[0]):
        base += root.mass[p] * root.credit[p]
    total, _ = _head(seq, _credit_of(spine, model), spine.alive, model, root, _packets(n_all),
                     np.zeros(horizon + 1), base)
    return total


@njit
def delay_dp(spine_fields: tuple, model_fields: tuple, root_fields: tuple
             ) -> tuple[np.ndarray, np.ndarray]:
    """Q of every first warning on the delay-aware spine (see the module doc), and for each
    first warning the optimal warning sequence that achieves it ``(W, H)`` (-1 after the
    spine's contact, where no further warning matters).

    ``spine_fields``: a :class:`SpineValues` (the blind spine's rewards, the rollouts'
    returns from each node for each mode, the costs and the discount); ``model_fields``: a
    :class:`DelayModel` (the transition table, the fresh DELAY(BLIND -> .) modes and their
    targets); ``root_fields``: an :class:`Unobserved` (the BLIND mass and the root's own
    packets with their masses, clocks (steps of blind acting left), DELAY row mode, target and
    credited return); each as the plain tuple of its fields, named again here (the
    dispatcher's sake, as in :mod:`warnsim.planner.kernel`).
    """
    spine, model, root = SpineValues(*spine_fields), DelayModel(*model_fields), \
        Unobserved(*root_fields)
    r_b, alive, g, costs, gamma = spine.r_b, spine.alive, spine.g, spine.costs, spine.gamma
    mats, blind, delays, delay_after = model.mats, model.blind, model.delays, \
        model.delay_after
    t_d, every = model.t_d, model.every
    root_mass, root_clock = root.mass, root.clock
    horizon = r_b.shape[0]
    n_w = costs.shape[0]
    n_d = delays.shape[0]
    lag = t_d // every
    cr = _credit_of(spine, model)
    root_last = -1
    for p in range(root_mass.shape[0]):
        if root_mass[p] > 0.0:
            root_last = max(root_last, root_clock[p] // every)
    first = min(horizon, max(1, lag, root_last + 1))
    n_states = n_w**lag
    # tail: value per unit BLIND mass at t - lag, state = the last `lag` warnings
    value = np.zeros((horizon + 1, n_states))
    policy = np.zeros((horizon + 1, n_states), dtype=np.int64)
    n_pk = lag * n_d
    pk_mass = np.zeros(n_pk)
    pk_te = np.zeros(n_pk, dtype=np.int64)
    pk_clock = np.zeros(n_pk, dtype=np.int64)
    pk_row = np.zeros(n_pk, dtype=np.int64)
    pk_after = np.zeros(n_pk, dtype=np.int64)
    pk_credit = np.zeros(n_pk)
    hist = np.zeros(max(lag, 1), dtype=np.int64)
    pk = Packets(pk_mass, pk_te, pk_clock, pk_row, pk_after, pk_credit)
    for t in range(horizon - 1, first - 1, -1):
        for s in range(n_states):
            if not alive[t]:
                value[t, s] = 0.0
                continue
            code = s
            for i in range(lag - 1, -1, -1):
                hist[i] = code % n_w
                code //= n_w
            rho = 1.0
            for i in range(lag):
                te = t - lag + i
                for d in range(n_d):
                    p = i * n_d + d
                    m = rho * mats[hist[i], blind, delays[d]]
                    for k in range(i + 1, lag):
                        m *= mats[hist[k], delays[d], delays[d]]
                    pk_mass[p] = m
                    pk_te[p] = te
                    pk_clock[p] = t_d - (lag - i) * every
                    pk_row[p] = delays[d]
                    pk_after[p] = delay_after[d]
                    pk_credit[p] = gamma**te * g[te, delays[d]]
                rho *= mats[hist[i], blind, blind]
            scale_hist = mats[hist[0], blind, blind] if lag > 0 else 1.0
            best = -math.inf
            for w in range(n_w):
                v = _credit(t, w, rho, pk, cr)
                if t + 1 < horizon and alive[t + 1]:
                    nxt = 0
                    for i in range(1, lag):
                        nxt = nxt * n_w + hist[i]
                    if lag > 0:
                        nxt = nxt * n_w + w
                    scale = scale_hist if lag > 0 else mats[w, blind, blind]
                    v += scale * value[t + 1, nxt]
                if v > best:
                    best = v
                    policy[t, s] = w
            value[t, s] = best
    # head: enumerate the first `first` warnings with the actual masses
    q_first = np.full(n_w, -math.inf)
    n_root = root_mass.shape[0]
    n_all = n_root + first * n_d
    base = 0.0
    for p in range(n_root):
        base += root_mass[p] * root.credit[p]
    seq = np.zeros(first, dtype=np.int64)
    qs = np.zeros(first + 1)
    work = _packets(n_all)
    best_seq = np.full((n_w, first), -1, dtype=np.int64)
    best_tail = np.full(n_w, -1, dtype=np.int64)  # the tail's state after the head, or -1
    for code in range(n_w**first):
        c = code
        for i in range(first - 1, -1, -1):
            seq[i] = c % n_w
            c //= n_w
        total, ended = _head(seq, cr, alive, model, root, work, qs, base)
        tail = -1
        if not ended and first < horizon and alive[first]:
            s = 0
            for i in range(first - lag, first):
                s = s * n_w + seq[i]
            total += qs[first - lag] * value[first, s]
            tail = s
        if total > q_first[seq[0]]:
            q_first[seq[0]] = total
            best_tail[seq[0]] = tail
            for i in range(first):
                best_seq[seq[0], i] = seq[i] if alive[i] else -1
    plans = np.full((n_w, horizon), -1, dtype=np.int64)
    for w0 in range(n_w):
        plans[w0, :first] = best_seq[w0]
        s = best_tail[w0]
        t = first
        while s >= 0 and t < horizon and alive[t]:
            w = policy[t, s]
            plans[w0, t] = w
            nxt = 0
            for i in range(1, lag):
                nxt = nxt * n_w + (s // n_w ** (lag - 1 - i)) % n_w
            s = nxt * n_w + w if lag > 0 else 0
            t += 1
    return q_first, plans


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
        tree = kernel.Branches(spine_sched, roll_root, roll_step, roll_sched,
                               np.full(1, -1, dtype=np.int64),
                               np.full(len(roll_step), -1, dtype=np.int64))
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


__all__ = ["DelayAwareSearch", "DelayModel", "Packets", "SpineValues", "Unobserved",
           "check_delay_lag", "delay_dp", "sequence_value"]
