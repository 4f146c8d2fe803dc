"""The rows warnsim writes, typed: an episode's summary (a row of ``episodes.csv``) and a
simulation step (a row of ``steps.csv``), each a frozen dataclass whose fields are the CSV's
columns in order, an episode's decision log (the rows of ``decisions.csv``), and the one
number format every CSV uses.

A column exists because a field does: a row cannot miss a column or carry a misspelt one
(the constructor refuses both), and the column lists are derived from the fields.

Floats are written in Python's shortest round-trip form (``repr``), so equal results give
byte-identical files; NaN (a time that never came, a speed of no leader) is an empty cell;
infinities are ``inf``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np


def fmt(v: Any) -> str:
    """One cell: an integer or a string as itself, a bool as 0/1, a float by ``repr`` (NaN
    empty, infinities ``inf``/``-inf``), a numpy scalar as its Python value."""
    if isinstance(v, bool):
        return str(int(v))
    if isinstance(v, float):
        if math.isnan(v):
            return ""
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if hasattr(v, "item"):  # numpy scalar
        return fmt(v.item())
    return str(v)


@dataclass(frozen=True, slots=True)
class EpisodeSummary:
    """One episode's row of ``episodes.csv`` (the grid point and replicate follow it in a
    sweep). Times in s, distances in m, speeds in m/s, accelerations in m/s^2; NaN where
    nothing happened (no collision, no warning, no leader)."""

    scenario: str
    method: str
    d_gap: float  # the scenario's gap at the dangerous manoeuvre's start, m
    seed: int
    collided: int  # 1: SUMO registered a contact of the ego
    collision_time: float
    reward_traj: float  # R_traj over the whole duration (standing still after a collision)
    warning_cost: float  # R_warning of every warning issued
    n_text: int
    n_voice: int
    n_alarm: int
    n_takeover: int
    min_gap: float
    min_ttc: float
    max_decel: float
    first_warning_time: float
    max_jerk: float  # m/s^3
    min_thw: float  # s
    max_drac: float
    belief_fallbacks: int  # corrections no mode explained (the belief restarted)
    first_warning_ttc: float
    at_decel_limit: int  # 1: the largest deceleration came within DECEL_LIMIT_TOL of the limit
    collision_cost: float  # -planner.collision_penalty for a collision, else 0
    objective: float  # reward_traj + warning_cost + collision_cost
    responds: int  # 0: a non-responder (text, voice and alarm never reach them)
    aeb_activations: int  # times the independent AEB layer fired
    aeb_first_time: float

    def cells(self) -> list[str]:
        """The row's cells, formatted, in :data:`EPISODE_COLUMNS` order."""
        return [fmt(getattr(self, c)) for c in EPISODE_COLUMNS]

    def as_dict(self) -> dict[str, Any]:
        """``{column: value}`` in column order."""
        return {c: getattr(self, c) for c in EPISODE_COLUMNS}


EPISODE_COLUMNS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(EpisodeSummary))
"""The columns of ``episodes.csv`` (an episode's own; a sweep adds its grid and replicate)."""


@dataclass(frozen=True, slots=True)
class StepRow:
    """One simulation step of ``steps.csv``, on the true scene at ``t`` (s), and the
    estimator's belief after the step (``belief_<mode>`` columns, one per mode label)."""

    t: float
    ego_s: float  # m along the ego's route
    ego_v: float
    ego_a: float  # the driver's action this step (before SUMO)
    leader_id: str  # "" without a leader
    gap: float
    rel_speed: float  # ego_v minus the leader's; NaN without a leader
    ttc: float
    true_mode: str  # the simulated driver's mode label
    warning: str  # the warning decided at this step ("" between decisions)
    belief: np.ndarray = field(compare=False, repr=False)  # over the nominal modes

    def cells(self) -> list[str]:
        """The row's cells, formatted: :data:`STEP_COLUMNS`, then the belief."""
        return [*(fmt(getattr(self, c)) for c in STEP_COLUMNS),
                *(fmt(float(p)) for p in self.belief)]


STEP_COLUMNS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(StepRow)
                                      if f.name != "belief")
"""The columns of ``steps.csv`` before the belief's."""


class DecisionLog:
    """An episode's decision log: the methods' rows in decision order, of which the compiled
    loop's decisions' are formatted when the log is first read (:meth:`rows`; a sweep never
    reads it: :meth:`~warnsim.methods.planners.PlannerMethod.kernel_log`)."""

    def __init__(self) -> None:
        self._rows: list[dict[str, Any]] = []  # the rows made so far
        self._parts: list[dict[str, Any] | Callable[[], list[dict[str, Any]]]] = []  # and all

    def append(self, row: dict[str, Any]) -> None:
        """A decision's row."""
        self._parts.append(row)

    def defer(self, rows: Callable[[], list[dict[str, Any]]]) -> None:
        """The rows ``rows()`` makes, made when the log is read."""
        self._parts.append(rows)

    def rows(self) -> list[dict[str, Any]]:
        """Every row, in decision order (made once)."""
        if self._parts:
            rows = list(self._rows)
            for part in self._parts:
                if callable(part):
                    rows += part()
                else:
                    rows.append(part)
            self._rows, self._parts = rows, []
        return self._rows

    def __eq__(self, other: object) -> bool:
        return isinstance(other, DecisionLog) and self.rows() == other.rows()

    def __repr__(self) -> str:
        return f"DecisionLog({self.rows()!r})"
