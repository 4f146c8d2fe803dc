"""Reports of a sweep: ``summary.csv``, ``summary.md`` and figures (``warnsim report DIR``).

Per scenario x ``d_gap`` x grid point x method: the mean and standard deviation of
``reward_traj`` over the whole episode (the paper's Table II; after a collision the ego
counts as standing still), the mean warning cost (the other half of the searchers'
objective, which Table II leaves out), the mean warning counts (Table III), collision and
take-over rates, mean timing, TTC, deceleration and jerk, the share of episodes at the
deceleration limit, and the searchers' whole objective (``objective``: trajectory, warnings,
take-overs and the collision penalty). Each method's mean reward is
compared with the best baseline of its cell (the baseline with the highest mean reward):
the mean of the per-seed differences, paired by seed (every method of a cell meets the same
drivers), with a 95 % confidence interval from the normal approximation
(``1.96 sd / sqrt(n)``; 200 seeds per cell in the paper's experiment).

The package: ``summary`` (the table and its Markdown), ``protocols`` (pass rates of protocol
cases), ``robustness`` (model mismatch with intervals), ``figures``, ``inputs`` (reading and
checking a sweep's files) and ``common`` (labels, the Markdown-table builder, the normal
quantile), which every report imports and which imports none of them.
"""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Any

from warnsim.report.figures import MAX_GRID_ROWS, figures
from warnsim.report.inputs import (
    REPORT_FILES,
    RUN_FILES,
    RUN_OUTPUTS,
    check_outputs,
    check_sweep_dir,
    read_episodes,
)
from warnsim.report.protocols import protocol_report
from warnsim.report.robustness import mismatch_report
from warnsim.report.summary import SUMMARY_COLUMNS, summarize, summary_markdown


def report(out: str | os.PathLike, with_figures: bool = True) -> dict[str, Any]:
    """Write ``summary.csv``, ``summary.md`` and figures for the sweep in ``out``."""
    from warnsim.rows import fmt

    out = Path(out)
    if out.is_dir():  # a sweep still writing it: its episodes.csv is not yet the sweep's
        from warnsim.sweep import refuse_if_running

        refuse_if_running(out, "the report")
    check_sweep_dir(out)
    check_outputs(out, with_figures)
    episodes = read_episodes(out / "episodes.csv")
    grid_keys = [c for c in episodes.columns if "." in c]
    summary = summarize(episodes, grid_keys)
    with (out / "summary.csv").open("w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(summary.columns)
        w.writerows([fmt(v) for v in r] for r in summary.itertuples(index=False))
    title = f"warnsim report: {out.name}"
    (out / "summary.md").write_text(summary_markdown(summary, title))
    protocols = protocol_report(out, episodes, grid_keys)
    mismatch = mismatch_report(out, episodes, grid_keys, with_figures)
    figs = figures(out, summary) if with_figures else []
    return {"cells": len(summary), "figures": [str(f) for f in figs],
            "protocol_cells": 0 if protocols is None else len(protocols),
            "mismatch_cells": 0 if mismatch is None else len(mismatch)}


__all__ = ["MAX_GRID_ROWS", "REPORT_FILES", "RUN_FILES", "RUN_OUTPUTS", "SUMMARY_COLUMNS",
           "figures", "read_episodes", "report", "summarize", "summary_markdown"]
