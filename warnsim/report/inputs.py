"""What a report reads, and its checks: a sweep folder's files, ``episodes.csv`` (typed,
no empty cell where there must be a value) and its agreement with the experiment that
wrote it (one row per cell and seed, none missing or edited)."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

import pandas as pd

from warnsim.report.summary import REQUIRED_COLUMNS

RUN_FILES = ("steps.csv", "timing.csv", "scenario.yaml", "config.yaml", "decisions.csv")
"""What ``warnsim run --out`` writes beside its one-row ``episodes.csv`` (a sweep none at
the top of its directory: its steps go in ``steps/``, its configurations in ``configs/``)."""
RUN_OUTPUTS = ("episodes.csv", *RUN_FILES)
"""The files ``warnsim run --out DIR`` writes in ``DIR`` (and ``KIND.xml`` per
``--sumo-output`` kind)."""
REPORT_FILES = ("summary.csv", "summary.md", "protocols.csv", "protocols.md",
                "protocol_episodes.csv", "robustness.csv", "robustness.md")
"""The files a report may write at the top of the sweep's directory."""
FIGURE_DIRS = (".steps",)
"""Directories a report makes inside ``figures/`` (episodes re-run for a figure)."""


def check_outputs(out: Path, with_figures: bool) -> None:
    """Refuse, before anything is written, a report whose output names are taken: a
    directory (or anything not a file) named like a table or like a figure (any
    ``figures/*.png``), or something other than a directory named ``figures`` or
    ``figures/.steps``."""
    from warnsim.config import ConfigError

    fig_dir = out / "figures"
    files = [out / f for f in REPORT_FILES]
    dirs = []
    if with_figures:
        dirs = [fig_dir, *(fig_dir / d for d in FIGURE_DIRS)]
        if fig_dir.is_dir():
            files += sorted(fig_dir.glob("*.png"))
    for p in files:
        if p.exists() and not p.is_file():
            kind = "a directory" if p.is_dir() else "not a regular file"
            raise ConfigError(str(p), "", f"is {kind}: the report writes a file there (remove "
                              "it)")
    for p in dirs:
        if p.exists() and not p.is_dir():
            raise ConfigError(str(p), "", "is not a directory: the report writes its figures "
                              "there (remove it, or give --no-figures)")


def check_sweep_dir(out: Path) -> None:
    """``out`` is a sweep's directory: it holds ``episodes.csv`` and the ``experiment.yaml``
    that a sweep writes before its first episode. One run's output (``warnsim run --out``)
    is refused by name: its ``episodes.csv`` has the same columns, but one episode is no
    cell to compare."""
    from warnsim.config import ConfigError

    if not out.is_dir():
        raise ConfigError(str(out), "", "is not a directory: give a sweep's --out directory")
    run_files = [f for f in RUN_FILES if (out / f).is_file()]
    if run_files and not (out / "experiment.yaml").is_file():
        raise ConfigError(str(out), "", f"is one run's output (warnsim run --out: "
                          f"{', '.join(run_files)}), not a sweep's: `warnsim report` reads "
                          "the directory of `warnsim sweep EXPERIMENT --out DIR`")
    if run_files:  # a run wrote into a sweep's directory: its episodes.csv is the run's
        raise ConfigError(str(out), "", f"holds both a sweep's files (experiment.yaml) and one "
                          f"run's (warnsim run --out: {', '.join(run_files)}), so its "
                          "episodes.csv may be the run's: remove the run's files, then "
                          "`warnsim sweep EXPERIMENT --out DIR --resume` writes the sweep's "
                          "episodes.csv again from its parts/")
    if not (out / "episodes.csv").is_file():
        raise ConfigError(str(out / "episodes.csv"), "", "not found: run `warnsim sweep ... "
                          "--out DIR` first")
    if not (out / "experiment.yaml").is_file():
        raise ConfigError(str(out), "", "holds no experiment.yaml, so it is not a sweep's "
                          "directory (a sweep writes it before its first episode): give the "
                          "--out directory of `warnsim sweep`")


TEXT_COLUMNS = ("scenario", "method")
NEVER_EMPTY = ("scenario", "method", "d_gap", "seed", "collided", "reward_traj")
"""Columns of ``episodes.csv`` that warnsim always fills (others hold NaN as an empty cell)."""


def read_episodes(path: Path) -> pd.DataFrame:
    """A sweep's ``episodes.csv``, refused (:class:`ConfigError` naming the line) when it is
    not warnsim's or is cut short. A file warnsim writes ends with a newline and every row
    has the header's number of fields; every cell of the episode columns other than
    ``scenario`` and ``method`` (and the grid columns, which may hold text) is empty (NaN)
    or a number, and :data:`NEVER_EMPTY` are never empty. So a file without its final
    newline, a row with fewer or more fields than the header, a blank line, or a cell that
    is not a number where one belongs is refused: a last row cut mid-line would otherwise
    read as an episode with missing values (a cell of its own)."""
    from warnsim.config import ConfigError
    from warnsim.rows import EPISODE_COLUMNS

    src = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(src, "", f"is not a CSV file: {' '.join(str(exc).split())}"
                          ) from None
    if not text.strip():
        raise ConfigError(src, "", "is empty: not a warnsim episodes.csv")
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        header = next(reader)
        rows = [(reader.line_num, row) for row in reader]
    except csv.Error as exc:
        raise ConfigError(src, f"line {reader.line_num}", f"is not CSV: {exc}") from None
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if missing:
        raise ConfigError(src, "", f"is not a warnsim episodes.csv: missing columns "
                          f"{', '.join(missing)}")
    last = rows[-1][0] if rows else 1
    if not text.endswith("\n"):
        raise ConfigError(src, f"line {last}", "ends without a newline: the file is cut short "
                          "(warnsim ends every row with one); `warnsim sweep ... --resume` "
                          "writes it again")
    for line, row in rows:
        if len(row) != len(header):
            raise ConfigError(src, f"line {line}", f"has {len(row)} fields, the header "
                              f"{len(header)}: the file is cut short or edited (every row "
                              "warnsim writes has the header's fields); `warnsim sweep ... "
                              "--resume` writes it again")
    if not rows:
        raise ConfigError(src, "", "has no episodes (did every episode fail? see "
                          "failures.csv beside it)")
    numeric = [c for c in (*EPISODE_COLUMNS, "replicate")
               if c in header and c not in TEXT_COLUMNS]
    for col in [*TEXT_COLUMNS, *numeric]:
        i = header.index(col)
        for line, row in rows:
            value = row[i]
            if value == "":
                if col in NEVER_EMPTY:
                    raise ConfigError(src, f"line {line}", f"{col} is empty (warnsim always "
                                      "writes it): the file is cut short or edited")
            elif col not in TEXT_COLUMNS:
                try:
                    float(value)
                except ValueError:
                    raise ConfigError(src, f"line {line}", f"{col} is {value!r}, not a number"
                                      ": the file is cut short or edited") from None
    check_against_experiment(path, header, rows)
    try:  # the text checked above, not the file read again
        return pd.read_csv(io.StringIO(text))
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as exc:  # pragma: no cover
        raise ConfigError(src, "", f"is not a CSV file: {' '.join(str(exc).split())}"
                          ) from None


def _experiment_shape(path: Path) -> dict[str, Any]:
    """What ``experiment.yaml`` (as a sweep writes it: ``seed_list``, ``gaps`` or null,
    ``methods``, ``grid``) says the sweep holds, read as YAML text alone: no scenario or
    plug-in is loaded, so a results directory copied elsewhere still reports."""
    from warnsim.config import ConfigError, read_yaml

    src = str(path)
    data = read_yaml(path)  # the loaders' own reading: not UTF-8, malformed YAML, one line
    if not isinstance(data, dict):
        raise ConfigError(src, "", "is not a mapping: not a sweep's experiment.yaml")

    def listed(key: str, empty_ok: bool = False) -> list:
        v = data.get(key)
        if not isinstance(v, list) or not (v or empty_ok):
            raise ConfigError(src, key, f"must be a non-empty list (as a sweep writes it), got "
                              f"{v!r}")
        return v

    if isinstance(data.get("seed_list"), list):
        replicates = len(data["seed_list"])
    elif isinstance(data.get("seeds"), int) and not isinstance(data["seeds"], bool):
        replicates = int(data["seeds"])
    else:
        raise ConfigError(src, "seed_list", "is missing (a sweep writes it): the number of "
                          "replicates is unknown")
    methods = [str(m) for m in listed("methods")]
    gaps = None if data.get("gaps") is None else [float(g) for g in listed("gaps")]
    grid = data.get("grid") or {}
    if not isinstance(grid, dict) or not all(isinstance(v, list) and v for v in grid.values()):
        raise ConfigError(src, "grid", "must map each key to a non-empty list")
    return {"replicates": replicates, "methods": methods, "gaps": gaps,
            "scenarios": len(listed("scenarios")), "grid_keys": [str(k) for k in grid],
            "grid_points": math.prod(len(v) for v in grid.values())}


def _read_failures(path: Path, columns: list[str]) -> list[tuple[int, list[str]]]:
    """The rows of ``failures.csv`` (none when it is missing: a copy of the results may
    leave it out), refused when its header is not the sweep's."""
    from warnsim.config import ConfigError

    if not path.is_file():
        return []
    try:
        reader = csv.reader(io.StringIO(path.read_text(encoding="utf-8"), newline=""))
        header = next(reader, None)
        rows = [(reader.line_num, row) for row in reader]
    except (csv.Error, UnicodeDecodeError) as exc:
        raise ConfigError(str(path), "", f"is not CSV: {' '.join(str(exc).split())}") from None
    if header != columns:
        raise ConfigError(str(path), "line 1", f"the header is {','.join(header or [])!r}; "
                          f"this sweep's failures.csv has {','.join(columns)!r}")
    for line, row in rows:
        if len(row) != len(columns):
            raise ConfigError(str(path), f"line {line}", f"has {len(row)} fields, the header "
                              f"{len(columns)}: the file is cut short or edited")
    return rows


def check_against_experiment(path: Path, header: list[str],
                             rows: list[tuple[int, list[str]]]) -> None:
    """``episodes.csv`` (``header`` and its numbered ``rows``) holds what the sweep's
    ``experiment.yaml`` beside it says, with ``failures.csv``: refused (:class:`ConfigError`
    naming the line or the cell) are a row whose episode is on another line too (scenario,
    method, d_gap, seed, replicate and the grid's columns), a method the experiment does
    not name, a d_gap it does not sweep, grid columns other than its grid's, and a cell
    (scenario, d_gap, grid point, method) whose episodes and failures do not add up to the
    experiment's replicates. A method named by a plug-in spec (``file.py:Class``) is not
    imported: its name is unknown here, so the names beyond the experiment's built-in ones
    may be at most as many as its plug-ins, and their cells are counted together."""
    from warnsim.config import ConfigError
    from warnsim.methods import METHODS
    from warnsim.sweep import FAILURE_COLUMNS

    src = str(path)
    exp_path = path.parent / "experiment.yaml"
    shape = _experiment_shape(exp_path)
    grid_keys = [c for c in header if "." in c]
    if grid_keys != shape["grid_keys"]:
        raise ConfigError(src, "line 1", f"its grid columns are {grid_keys or 'none'}, "
                          f"{exp_path.name}'s grid {shape['grid_keys'] or 'none'}: the file "
                          "is another sweep's or edited")
    methods = shape["methods"]
    built_in = [m for m in methods if m in METHODS]
    plugins = len(methods) - len(built_in)
    n_rep = shape["replicates"]
    gaps = shape["gaps"]
    col = {c: header.index(c) for c in ("scenario", "method", "d_gap", "seed")}
    rep_i = header.index("replicate") if "replicate" in header else None
    grid_i = [header.index(k) for k in grid_keys]
    seen: dict[tuple, int] = {}
    others: list[str] = []  # names beyond the built-in ones: the plug-ins'
    counts: dict[tuple, int] = {}

    def slot(method: str) -> str:
        return method if method in built_in else "\0plug-in"

    for line, row in rows:
        method = row[col["method"]]
        key = (row[col["scenario"]], method, float(row[col["d_gap"]]),
               float(row[col["seed"]]), None if rep_i is None else row[rep_i],
               *(row[i] for i in grid_i))
        if key in seen:
            raise ConfigError(src, f"line {line}", f"the episode (scenario {key[0]}, method "
                              f"{method}, d_gap {row[col['d_gap']]}, seed {row[col['seed']]}"
                              + "".join(f", {k} {row[i]}" for k, i in zip(grid_keys, grid_i,
                                                                          strict=True))
                              + f") is on line {seen[key]} too: an episode counts once")
        seen[key] = line
        if method not in built_in:
            if method not in others:
                others.append(method)
            if len(others) > plugins:
                raise ConfigError(src, f"line {line}", f"method {method!r} is not one of "
                                  f"{exp_path.name}'s methods ({', '.join(methods)})")
        if gaps is not None and float(row[col["d_gap"]]) not in gaps:
            raise ConfigError(src, f"line {line}", f"d_gap {row[col['d_gap']]} is not one of "
                              f"{exp_path.name}'s gaps ({', '.join(f'{g:g}' for g in gaps)})")
        # without gaps each scenario runs at its own d_gap (and a failure row has none)
        gap = () if gaps is None else (float(row[col["d_gap"]]),)
        cell = ((row[col["scenario"]], *gap, *(row[i] for i in grid_i)), slot(method))
        counts[cell] = counts.get(cell, 0) + 1
    fail_path = path.parent / "failures.csv"
    fail_cols = [*grid_keys, *FAILURE_COLUMNS]
    failed: dict[tuple, int] = {}
    f_col = {c: fail_cols.index(c) for c in ("scenario", "method", "d_gap")}
    for line, row in _read_failures(fail_path, fail_cols):
        method = row[f_col["method"]]
        if plugins == 0 and method not in methods:
            raise ConfigError(str(fail_path), f"line {line}", f"method {method!r} is not one "
                              f"of {exp_path.name}'s methods ({', '.join(methods)})")
        gap = () if gaps is None else (float(row[f_col["d_gap"]]),)
        cell = ((row[f_col["scenario"]], *gap, *row[:len(grid_keys)]), slot(method))
        failed[cell] = failed.get(cell, 0) + 1
    blocks = list(dict.fromkeys(c[0] for c in [*counts, *failed]))
    n_gaps = 1 if gaps is None else len(gaps)
    expected_blocks = shape["scenarios"] * n_gaps * shape["grid_points"]
    for block in blocks:
        for m in [*built_in, *(["\0plug-in"] if plugins else [])]:
            want = n_rep * (1 if m in built_in else plugins)
            have, fails = counts.get((block, m), 0), failed.get((block, m), 0)
            if have + fails != want:
                name = m if m in built_in else f"the {plugins} plug-in method(s)"
                where = ", ".join([f"scenario {block[0]}",
                                   *([] if gaps is None else [f"d_gap {block[1]:g}"]),
                                   *(f"{k} {v}" for k, v in zip(
                                       grid_keys, block[1 + (gaps is not None):],
                                       strict=True)),
                                   f"method {name}"])
                raise ConfigError(src, f"cell {where}", f"{have} episode(s) + {fails} "
                                  f"failure(s) in failures.csv, but {exp_path.name} has "
                                  f"{want} ({n_rep} replicate(s)): rows are missing, extra or "
                                  "edited (an interrupted sweep: complete it with `warnsim "
                                  "sweep ... --resume`)")
    if len(blocks) != expected_blocks:
        raise ConfigError(src, "", f"holds {len(blocks)} cell(s) of scenario, d_gap and grid "
                          f"point (with failures.csv), but {exp_path.name} has "
                          f"{expected_blocks}: rows are missing or edited")
