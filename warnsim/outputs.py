"""CSV writing with one number format, so equal results give byte-identical files.

Floats are written in Python's shortest round-trip form (``repr``); NaN (a time that never
came, a speed of no leader) is an empty cell; infinities are ``inf``.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from warnsim.episode import EPISODE_COLUMNS, STEP_COLUMNS, EpisodeResult


def fmt(v: Any) -> str:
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


def write_rows(path: str | os.PathLike, columns: Sequence[str], rows: Iterable[dict[str, Any]]
               ) -> None:
    """Write a CSV atomically (to a temporary name, then renamed)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with tmp.open("w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(columns)
        for row in rows:
            w.writerow([fmt(row.get(c, "")) for c in columns])
    os.replace(tmp, path)


def step_columns(result: EpisodeResult) -> list[str]:
    return [*STEP_COLUMNS, *(f"belief_{label}" for label in result.belief_labels)]


def write_steps(path: str | os.PathLike, result: EpisodeResult) -> None:
    labels = result.belief_labels

    def rows() -> Iterable[dict[str, Any]]:
        for s in result.steps:
            row = {k: v for k, v in s.items() if k != "belief"}
            row.update({f"belief_{lab}": float(p) for lab, p in zip(labels, s["belief"],
                                                                     strict=True)})
            yield row

    write_rows(path, step_columns(result), rows())


def write_episodes(path: str | os.PathLike, rows: Iterable[dict[str, Any]],
                   extra: Sequence[str] = ()) -> None:
    write_rows(path, [*EPISODE_COLUMNS, *extra], rows)


def write_decisions(path: str | os.PathLike, result: EpisodeResult) -> None:
    cols: list[str] = []
    for d in result.decisions:
        cols += [k for k in d if k not in cols]
    write_rows(path, cols or ["t", "chosen"], result.decisions)


def write_timing(path: str | os.PathLike, result: EpisodeResult) -> None:
    """Wall time of every decision (``t``, ``wall_ms``): the one output that differs between
    two runs of the same seed."""
    write_rows(path, ["t", "wall_ms"], ({"t": t, "wall_ms": ms}
                                        for t, ms in result.decision_wall_ms))
