"""CSV writing: every file through one writer and one number format (:func:`warnsim.rows.fmt`),
written atomically, so equal results give byte-identical files."""

from __future__ import annotations

import csv
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from warnsim.episode import EpisodeResult
from warnsim.rows import EPISODE_COLUMNS, STEP_COLUMNS, EpisodeSummary, fmt


def write_cells(path: str | os.PathLike, columns: Sequence[str],
                rows: Iterable[Sequence[str]]) -> None:
    """Write a CSV of formatted cells atomically (to a temporary name, then renamed)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(columns)
        w.writerows(rows)
    os.replace(tmp, path)


def write_rows(path: str | os.PathLike, columns: Sequence[str],
               rows: Iterable[Mapping[str, Any]]) -> None:
    """Write ``{column: value}`` rows; a row without one of ``columns`` is a ``KeyError``
    (never a silently blank column)."""
    write_cells(path, columns, ([fmt(row[c]) for c in columns] for row in rows))


def step_columns(result: EpisodeResult) -> list[str]:
    return [*STEP_COLUMNS, *(f"belief_{label}" for label in result.belief_labels)]


def write_steps(path: str | os.PathLike, result: EpisodeResult) -> None:
    write_cells(path, step_columns(result), (s.cells() for s in result.steps))


def write_episodes(path: str | os.PathLike, rows: Iterable[EpisodeSummary]) -> None:
    write_cells(path, EPISODE_COLUMNS, (r.cells() for r in rows))


def write_decisions(path: str | os.PathLike, result: EpisodeResult) -> None:
    """The decision log: one column per key any decision logged (a method logs what it
    computed, which may differ between decisions: a key a decision did not log is blank)."""
    cols: list[str] = []
    for d in result.decisions:
        cols += [k for k in d if k not in cols]
    write_cells(path, cols or ["t", "chosen"],
                ([fmt(d[c]) if c in d else "" for c in cols] for d in result.decisions))


def write_timing(path: str | os.PathLike, result: EpisodeResult) -> None:
    """Wall time of every decision (``t``, ``wall_ms``): the one output that differs between
    two runs of the same seed."""
    write_cells(path, ["t", "wall_ms"], ([fmt(t), fmt(ms)] for t, ms in result.decision_wall_ms))
