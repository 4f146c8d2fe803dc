"""Protocol reports: each episode of a protocol case judged by the case's pass criteria.

A protocol case is a scenario from a family file under ``sumo_scenarios/protocols/`` (see
:class:`warnsim.scenario.ProtocolCase`). :func:`protocol_report` writes, for a sweep whose
scenarios include such cases:

- ``protocol_episodes.csv``: every episode of a case, passed or not, and why not;
- ``protocols.csv`` / ``protocols.md``: per case x grid point x method, the pass rate over the
  drivers and the count of each failure reason.

**Avoidability.** For each hazard episode the same driver (scenario, grid point, seed) is run
twice more: unwarned (``none``), to find the hazard's onset -- the first decision instant at
which the ego closes on the vehicle in its path (a finite time-to-collision) -- and with a
take-over at that instant. If even that collides, the collision was unavoidable for this
driver and this take-over, and a method's collision there is *excused*: counted apart and
left out of the pass rate (``passed / (episodes - excused)``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from warnsim.report.common import md_table, point_label, same
from warnsim.scenario import Criteria, ProtocolCase

WARNING_COUNTS = ("n_text", "n_voice", "n_alarm", "n_takeover")
PROTOCOL_COLUMNS = ["family", "case", "kind", "method", "episodes", "passed", "failed",
                    "excused", "pass_rate", "failures"]


def failure_reasons(row: Mapping[str, Any], criteria: Criteria) -> list[str]:
    """Why one episode (an ``episodes.csv`` row) fails its case's criteria; empty: it passed."""
    out = []
    warnings = sum(int(row[c]) for c in WARNING_COUNTS)
    if criteria.no_collision and int(row["collided"]):
        out.append("collision")
    if criteria.no_warning and warnings:
        out.append("warned in a nuisance case")
    if criteria.no_warning and int(row.get("aeb_activations", 0) or 0):
        out.append("AEB layer braked in a nuisance case")
    if criteria.first_warning_ttc_min is not None:
        ttc = float(row["first_warning_ttc"])
        if warnings == 0 or math.isnan(ttc):
            out.append("no warning")
        elif ttc < criteria.first_warning_ttc_min:
            out.append(f"first warning below TTC {criteria.first_warning_ttc_min:g} s")
    if criteria.max_decel is not None and float(row["max_decel"]) > criteria.max_decel + 1e-9:
        out.append(f"deceleration above {criteria.max_decel:g} m/s^2")
    return out


def _cases(exp: Any) -> dict[str, tuple[str, ProtocolCase]]:
    """Scenario name -> (scenario path, its protocol case), for the experiment's cases."""
    from warnsim.experiment import scenario_name
    from warnsim.scenario import load_scenario

    out = {}
    for path in exp.scenarios:
        sc = load_scenario(path)
        if sc.protocol is not None:
            out[scenario_name(path)] = (path, sc.protocol)
    return out


def avoidable(exp: Any, path: str, grid: tuple[tuple[str, Any], ...], seed: int,
              cache: dict[str, bool]) -> bool:
    """Whether a take-over at the hazard's onset avoids the collision for this driver."""
    from warnsim.config import load_config, split_overrides
    from warnsim.episode import run_episode
    from warnsim.methods import make_method
    from warnsim.methods.simple import Schedule
    from warnsim.scenario import load_scenario
    from warnsim.warning import WarningLevel

    over = {k: v for k, v in exp.overrides("none", grid).items()
            if not k.startswith(("planner.", "baselines."))}  # no effect without a planner
    key = f"{path}|{seed}|{yaml.safe_dump(over, sort_keys=True)}"
    if key not in cache:
        cfg_over, sc_over = split_overrides(over)
        sc, cfg = load_scenario(path, sc_over), load_config(exp.config, cfg_over)
        steps = run_episode(sc, cfg, make_method("none"), seed=seed).steps
        onset = next((s.t for s in steps if s.warning != "" and math.isfinite(s.ttc)), None)
        if onset is None:
            cache[key] = True  # never closing on anything: nothing to avoid
        else:
            r = run_episode(sc, cfg, Schedule([(onset, WarningLevel.takeover)]), seed=seed,
                            record_steps=False)
            cache[key] = not r.summary.collided
    return cache[key]


def protocol_report(out: Path, episodes: pd.DataFrame, grid_keys: list[str]
                    ) -> pd.DataFrame | None:
    """Write the protocol tables of the sweep in ``out`` (None when it ran no case)."""
    from warnsim.experiment import load_experiment

    exp_path = out / "experiment.yaml"
    if not exp_path.exists():
        return None
    exp = load_experiment(exp_path)
    cases = _cases(exp)
    eps = episodes[episodes.scenario.isin(list(cases))]
    if eps.empty:
        return None
    points = {tuple((k, v) for k, v in p): p for p in exp.grid_points()}
    cache: dict[str, bool] = {}
    rows = []
    for r in eps.to_dict("records"):
        path, case = cases[r["scenario"]]
        reasons = failure_reasons(r, case.criteria)
        grid = tuple((k, r[k]) for k in grid_keys)
        grid = next((p for p in points if _same(p, grid)), grid)
        excused = False
        if case.kind == "hazard" and "collision" in reasons:
            excused = not avoidable(exp, path, grid, int(r["seed"]), cache)
        rows.append({"family": case.family, "case": case.case, "kind": case.kind,
                     "method": r["method"], **dict(grid), "replicate": r["replicate"],
                     "seed": r["seed"], "passed": int(not reasons), "excused": int(excused),
                     "reasons": "; ".join(reasons)})
    per_episode = pd.DataFrame(rows)
    per_episode.to_csv(out / "protocol_episodes.csv", index=False, lineterminator="\n")
    table = []
    keys = ["family", "case", "kind", *grid_keys, "method"]
    for key, g in per_episode.groupby(keys, sort=False, dropna=False):
        counted = g[g.excused == 0]
        counts: dict[str, int] = {}
        for text in g.reasons[g.passed == 0]:
            for reason in filter(None, text.split("; ")):
                counts[reason] = counts.get(reason, 0) + 1
        table.append({**dict(zip(keys, key, strict=True)), "episodes": len(g),
                      "passed": int(g.passed.sum()), "failed": int((g.passed == 0).sum()),
                      "excused": int(g.excused.sum()),
                      "pass_rate": counted.passed.mean() if len(counted) else math.nan,
                      "failures": "; ".join(f"{k}: {v}" for k, v in counts.items())})
    summary = pd.DataFrame(table)[[*keys[:3], *grid_keys, *PROTOCOL_COLUMNS[3:]]]
    summary.to_csv(out / "protocols.csv", index=False, lineterminator="\n",
                   float_format="%.4f")
    (out / "protocols.md").write_text(protocol_markdown(summary, grid_keys, out.name))
    return summary


def _same(point: tuple[tuple[str, Any], ...], grid: tuple[tuple[str, Any], ...]) -> bool:
    """Whether the experiment's grid point ``point`` is the one an ``episodes.csv`` row read
    back as ``grid``: compared as the sweep wrote the cell (``outputs.fmt``: a boolean is
    ``0`` / ``1``, so ``False`` must match a read-back ``0``; a ``null`` is an empty cell,
    read back as NaN)."""
    from warnsim.rows import fmt

    return all(str(a[1]) == str(b[1]) or fmt(a[1]) == fmt(b[1])
               or (a[1] is None and pd.isna(b[1]))
               for a, b in zip(point, grid, strict=True))


def protocol_markdown(summary: pd.DataFrame, grid_keys: list[str], title: str) -> str:
    """One table per family and grid point: the pass rate of every method in every case."""
    parts = [f"# Protocol results: {title}", "",
             "Pass rate over the drivers of each case (passed / counted; collisions that a "
             "take-over at the hazard's onset could not avoid either are excused and not "
             "counted). Below each table: the failures, by reason.", ""]
    points = summary[grid_keys].drop_duplicates().itertuples(index=False) if grid_keys \
        else [()]
    for point in points:
        mask = np.ones(len(summary), dtype=bool)
        for k, v in zip(grid_keys, point, strict=True):
            mask &= same(summary[k], v)
        block = summary[mask]
        at = point_label(point, grid_keys)
        for family, fam in block.groupby("family", sort=False):
            methods = list(dict.fromkeys(fam.method))
            parts += [f"## {family}" + (f" ({at})" if at else ""), ""]
            header = ["case", "kind", *methods]
            rows = []
            notes = []
            for case, c in fam.groupby("case", sort=False):
                cells = []
                for m in methods:
                    row = c[c.method == m]
                    if row.empty:
                        cells.append("")
                        continue
                    r = row.iloc[0]
                    rate = "-" if math.isnan(r.pass_rate) else f"{100 * r.pass_rate:.0f} %"
                    cells.append(rate + (f" ({int(r.excused)} exc.)" if r.excused else ""))
                    if r.failures:
                        notes.append(f"- {case}, {m}: {r.failures}")
                rows.append([case, c.kind.iloc[0], *cells])
            parts += [md_table(header, rows), ""] + (notes or ["- no failures"]) + [""]
    return "\n".join(parts) + "\n"


__all__ = ["failure_reasons", "protocol_markdown", "protocol_report"]
