"""The compiled dynamic program of the delay-aware search (:mod:`warnsim.planner.delay`):
its inputs as named tuples (the spine's values, the delay model, the unobserved root) and the
kernels :func:`delay_dp` (the best warning sequence) and :func:`sequence_value` (one
sequence's value). The entries take plain tuples of the named tuples' fields (numba's
dispatcher encodes a named tuple's names on every call from Python) and rebuild them.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from warnsim._jit import njit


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


__all__ = ["Credit", "DelayModel", "Packets", "SpineValues", "Unobserved", "delay_dp",
           "sequence_value"]
