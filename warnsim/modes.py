"""Driver behaviour modes (paper Table I) and the finite mode space a belief lives on.

A mode is a value: its kind, and for the clocked kinds the whole simulation steps left.

- ``SAFE``: IDM toward the vehicle in the ego's path ("considers all agents").
- ``BLIND``: free-road IDM, other agents masked out (paper eq. 1).
- ``BRAKE[r]``: ``a_decelerate`` for the ``r`` steps left, then ``SAFE`` (eq. 2).
- ``DELAY(b->a)[r]``: acts as ``b`` for the ``r`` steps left, then becomes ``a`` (eq. 3);
  ``b`` in {BLIND, SAFE}, ``a`` in {SAFE, BRAKE}. Entering ``BRAKE`` from a delay starts a
  fresh ``T_R``.

Clock semantics (one 0.1 s step): the mode first produces the step's action, then its clock
advances. So ``BRAKE[10]`` brakes for exactly 10 steps and ``DELAY(BLIND->SAFE)[10]`` acts blind
for exactly 10 steps; a clock of 0 is never stored (it resolves to the target at once).
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from enum import IntEnum
from functools import cached_property

import numpy as np


class Kind(IntEnum):
    """Kind of a mode. The first three are also the *behaviours* an action mean is made of."""

    SAFE = 0
    BLIND = 1
    BRAKE = 2
    DELAY = 3


BEHAVIOURS: tuple[Kind, ...] = (Kind.SAFE, Kind.BLIND, Kind.BRAKE)
"""Kinds that produce an action directly; a DELAY acts as its ``before`` behaviour."""

SAFE_B, BLIND_B, BRAKE_B = (BEHAVIOURS.index(k) for k in (Kind.SAFE, Kind.BLIND, Kind.BRAKE))
"""The behaviour codes (indices into :data:`BEHAVIOURS`, plain ints) that
:attr:`ModeSpace.behaviour` holds and the compiled kernels' behaviour schedules use."""
AEB_B = len(BEHAVIOURS)
"""The planner's AEB pseudo-behaviour (after a take-over with ``takeover.model: aeb``): the
AEB's command until it hands back, then SAFE (:mod:`warnsim.planner.kernel`); no mode of the
driver has it."""

DELAY_PAIRS: tuple[tuple[Kind, Kind], ...] = (
    (Kind.BLIND, Kind.SAFE),
    (Kind.BLIND, Kind.BRAKE),
    (Kind.SAFE, Kind.BRAKE),
)
"""The (before, after) pairs a DELAY may have: after the delay the driver has noticed."""


@dataclass(frozen=True, order=True, slots=True)
class Mode:
    """One driver mode. Use :data:`SAFE`, :data:`BLIND`, :func:`brake`, :func:`delay`."""

    kind: Kind
    clock: int = 0
    before: Kind | None = None
    after: Kind | None = None

    @property
    def behaviour(self) -> Kind:
        """The behaviour that produces this step's action (a DELAY acts as ``before``)."""
        return self.before if self.kind is Kind.DELAY else self.kind  # type: ignore[return-value]  # a DELAY has a before

    @property
    def label(self) -> str:
        """Stable text form, used in CSV column names: ``BRAKE[7]``, ``DELAY(BLIND->SAFE)[3]``."""
        if self.kind is Kind.BRAKE:
            return f"BRAKE[{self.clock}]"
        if self.kind is Kind.DELAY:
            return f"DELAY({self.before.name}->{self.after.name})[{self.clock}]"  # type: ignore[union-attr]  # a DELAY has both
        return self.kind.name

    def __str__(self) -> str:
        return self.label

    def __repr__(self) -> str:
        return f"Mode({self.label})"

    def advance(self, T_R_steps: int) -> Mode:
        """The mode one step later; ``T_R_steps`` is the clock of a BRAKE entered from a delay."""
        if self.kind is Kind.BRAKE:
            return brake(self.clock - 1)
        if self.kind is Kind.DELAY:
            if self.clock > 1:
                return Mode(Kind.DELAY, self.clock - 1, self.before, self.after)
            return _enter(self.after, T_R_steps)  # type: ignore[arg-type]  # a DELAY has an after
        return self


SAFE = Mode(Kind.SAFE)
BLIND = Mode(Kind.BLIND)


def brake(steps: int) -> Mode:
    """BRAKE with ``steps`` of braking left; 0 steps is already SAFE."""
    if steps < 0:
        raise ValueError(f"brake steps must be >= 0, got {steps}")
    return Mode(Kind.BRAKE, steps) if steps > 0 else SAFE


def delay(before: Kind, after: Kind, steps: int, T_R_steps: int) -> Mode:
    """DELAY(before -> after) with ``steps`` left; 0 steps is already ``after``."""
    if (before, after) not in DELAY_PAIRS:
        raise ValueError(f"DELAY({before.name}->{after.name}) is not a delay this model has")
    if steps < 0:
        raise ValueError(f"delay steps must be >= 0, got {steps}")
    if steps == 0:
        return _enter(after, T_R_steps)
    return Mode(Kind.DELAY, steps, before, after)


def _enter(kind: Kind, T_R_steps: int) -> Mode:
    return brake(T_R_steps) if kind is Kind.BRAKE else Mode(kind)


_LABEL = re.compile(
    r"^\s*(?:(SAFE|BLIND)|BRAKE\[(\d+)\]|DELAY\(\s*(BLIND|SAFE)\s*->\s*(SAFE|BRAKE)\s*\)\[(\d+)\])\s*$",
    re.IGNORECASE,
)


def parse_label(text: str) -> Mode:
    """Inverse of :attr:`Mode.label` (case-insensitive)."""
    m = _LABEL.match(text)
    if not m:
        raise ValueError(f"not a mode label: {text!r}")
    if m.group(1):
        return Mode(Kind[m.group(1).upper()])
    if m.group(2):
        return Mode(Kind.BRAKE, int(m.group(2)))
    return Mode(Kind.DELAY, int(m.group(5)), Kind[m.group(3).upper()], Kind[m.group(4).upper()])


class ModeSpace:
    """The finite, ordered set of modes reachable for one (T_D, T_R) in whole steps.

    Order: SAFE, BLIND, BRAKE[T_R..1], then each DELAY pair with clocks T_D..1. A belief is a
    probability vector in this order. ``behaviour[i]`` is the behaviour index (into
    :data:`BEHAVIOURS`) of mode ``i``; ``advance[i]`` is the index of mode ``i`` one step later.
    """

    def __init__(self, T_D_steps: int, T_R_steps: int) -> None:
        if T_D_steps < 0 or T_R_steps < 0:
            raise ValueError("T_D_steps and T_R_steps must be >= 0")
        self.T_D_steps = T_D_steps
        self.T_R_steps = T_R_steps
        modes: list[Mode] = [SAFE, BLIND]
        modes += [Mode(Kind.BRAKE, c) for c in range(T_R_steps, 0, -1)]
        for b, a in DELAY_PAIRS:
            modes += [Mode(Kind.DELAY, c, b, a) for c in range(T_D_steps, 0, -1)]
        self.modes: tuple[Mode, ...] = tuple(modes)
        self.index: dict[Mode, int] = {m: i for i, m in enumerate(self.modes)}
        self.behaviour = np.array([BEHAVIOURS.index(m.behaviour) for m in self.modes],
                                  dtype=np.intp)
        self.advance = np.array(
            [self.index[m.advance(T_R_steps)] for m in self.modes], dtype=np.intp
        )

    @staticmethod
    @functools.cache
    def cached(T_D_steps: int, T_R_steps: int) -> ModeSpace:
        """A shared instance (mode spaces are immutable once built)."""
        return ModeSpace(T_D_steps, T_R_steps)

    def __len__(self) -> int:
        return len(self.modes)

    def __repr__(self) -> str:
        return f"ModeSpace(T_D_steps={self.T_D_steps}, T_R_steps={self.T_R_steps}, n={len(self)})"

    @cached_property
    def labels(self) -> tuple[str, ...]:
        return tuple(m.label for m in self.modes)

    def fresh_brake(self) -> Mode:
        return brake(self.T_R_steps)

    def fresh_delay(self, before: Kind, after: Kind) -> Mode:
        return delay(before, after, self.T_D_steps, self.T_R_steps)

    @cached_property
    def advance_matrix(self) -> np.ndarray:
        """``(n, n)`` 0/1 matrix with ``A[i, advance[i]] = 1``: ``belief @ A`` is one step later."""
        a = np.zeros((len(self), len(self)))
        a[np.arange(len(self)), self.advance] = 1.0
        return a

    def advance_belief(self, belief: np.ndarray) -> np.ndarray:
        """Push probability mass one step along every clock; shape ``(..., n)`` kept."""
        return belief @ self.advance_matrix
