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
"""

from __future__ import annotations

import csv
import io
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from warnsim.report_common import Z95, label, point_label, same

BASELINES = ("ttc", "rule", "ttc_reissue", "rule_reissue")
REQUIRED_COLUMNS = ("scenario", "method", "d_gap", "seed", "collided", "reward_traj",
                    "warning_cost", "n_text", "n_voice", "n_alarm", "n_takeover",
                    "first_warning_time", "min_ttc", "max_decel", "max_jerk")
FIG7_DRIVERS = 40

SUMMARY_COLUMNS = [
    "reward_mean", "reward_std", "warning_cost", "n_text", "n_voice", "n_alarm", "n_takeover",
    "collision_rate", "takeover_rate", "first_warning_time", "min_ttc", "max_decel",
    "max_jerk", "episodes", "best_baseline", "diff_vs_best_baseline", "diff_ci_low",
    "diff_ci_high", "decel_limit_share", "collision_cost", "objective_mean", "aeb_layer_rate",
]

# The paper's Tables II and III (trajectory reward mean +- std; lane-change warning counts)
PAPER_TABLE_II = {
    ("hard_brake", 8.5): {"mdp": (-1038.06, 7.08), "pomdp": (-1040.53, 17.14),
                          "ttc": (-1307.50, 49.69), "rule": (-1236.61, 109.50)},
    ("hard_brake", 13.5): {"mdp": (-762.45, 35.54), "pomdp": (-767.80, 46.17),
                           "ttc": (-1073.82, 38.44), "rule": (-883.48, 83.61)},
    ("hard_brake", 18.5): {"mdp": (-632.48, 43.97), "pomdp": (-628.06, 54.68),
                           "ttc": (-757.15, 39.40), "rule": (-648.32, 76.20)},
    ("cut_in", 8.5): {"mdp": (-1184.02, 0.28), "pomdp": (-1183.92, 0.19),
                      "ttc": (-1411.25, 0.00), "rule": (-1411.25, 0.00)},
    ("cut_in", 13.5): {"mdp": (-806.56, 35.88), "pomdp": (-857.77, 50.23),
                       "ttc": (-1156.52, 64.95), "rule": (-948.64, 19.90)},
    ("cut_in", 18.5): {"mdp": (-678.56, 30.18), "pomdp": (-678.29, 40.41),
                       "ttc": (-873.34, 71.90), "rule": (-697.07, 72.60)},
}
PAPER_TABLE_III = {  # cut_in (the paper's "lane change"): text, voice, alarm, take-over
    8.5: {"mdp": (0.00, 1.00, 1.00, 0.00), "pomdp": (0.00, 1.00, 1.07, 0.00),
          "ttc": (0.00, 2.00, 1.00, 1.00), "rule": (0.00, 0.00, 4.00, 0.00)},
    13.5: {"mdp": (1.00, 2.12, 0.01, 0.00), "pomdp": (2.71, 1.00, 0.51, 0.00),
           "ttc": (1.67, 0.93, 0.94, 0.67), "rule": (0.96, 2.04, 1.04, 0.00)},
    18.5: {"mdp": (0.00, 2.10, 0.01, 0.00), "pomdp": (0.99, 1.12, 0.13, 0.00),
           "ttc": (0.94, 0.94, 0.94, 0.52), "rule": (3.66, 1.47, 0.01, 0.00)},
}


def _finite_mean(s: pd.Series) -> float:
    v = s.to_numpy(dtype=float)
    v = v[np.isfinite(v)]
    return float(v.mean()) if v.size else math.nan


def _mean_or_nan(g: pd.DataFrame, column: str) -> float:
    """The mean of a column that older sweeps did not write (NaN there)."""
    return float(g[column].mean()) if column in g.columns else math.nan


def summarize(episodes: pd.DataFrame, grid_keys: list[str] | None = None) -> pd.DataFrame:
    """The summary table of a sweep's ``episodes.csv`` (see the module doc).

    ``first_warning_time`` and ``min_ttc`` are means over the episodes where they are finite
    (an episode without a warning, or that never closes in, has none).
    """
    if grid_keys is None:
        grid_keys = [c for c in episodes.columns if "." in c]
    cell = ["scenario", "d_gap", *grid_keys]
    keys = [*cell, "method"]
    df = episodes.copy()
    df["took_over"] = (df["n_takeover"] > 0).astype(float)
    rows = []
    for key, g in df.groupby(keys, sort=False, dropna=False):
        rows.append({
            **dict(zip(keys, key, strict=True)),
            "reward_mean": g.reward_traj.mean(), "reward_std": g.reward_traj.std(ddof=0),
            "warning_cost": g.warning_cost.mean(),
            "n_text": g.n_text.mean(), "n_voice": g.n_voice.mean(),
            "n_alarm": g.n_alarm.mean(), "n_takeover": g.n_takeover.mean(),
            "collision_rate": g.collided.mean(), "takeover_rate": g.took_over.mean(),
            "first_warning_time": _finite_mean(g.first_warning_time),
            "min_ttc": _finite_mean(g.min_ttc), "max_decel": g.max_decel.mean(),
            "max_jerk": g.max_jerk.mean(), "episodes": len(g),
            "decel_limit_share": _mean_or_nan(g, "at_decel_limit"),
            "collision_cost": _mean_or_nan(g, "collision_cost"),
            "objective_mean": _mean_or_nan(g, "objective"),
            # the share of episodes in which the independent AEB layer fired (0 where off)
            "aeb_layer_rate": (float((g.aeb_activations > 0).mean())
                               if "aeb_activations" in g.columns else math.nan),
        })
    out = pd.DataFrame(rows)
    out["best_baseline"] = ""
    for col in ("diff_vs_best_baseline", "diff_ci_low", "diff_ci_high"):
        out[col] = math.nan
    for key, idx in out.groupby(cell, sort=False, dropna=False).groups.items():
        block = out.loc[idx]
        base = block[block.method.isin(BASELINES)]
        if base.empty:
            continue
        best = str(base.loc[base.reward_mean.idxmax(), "method"])
        key_t = key if isinstance(key, tuple) else (key,)
        mask = np.ones(len(df), dtype=bool)
        for c, v in zip(cell, key_t, strict=True):
            mask &= same(df[c], v)
        sub = df[mask]
        ref = sub[sub.method == best].set_index("seed").reward_traj
        for i in idx:
            m = out.at[i, "method"]
            mine = sub[sub.method == m].set_index("seed").reward_traj
            diff = (mine - ref).dropna()
            out.at[i, "best_baseline"] = best
            if len(diff):
                half = Z95 * diff.std(ddof=1) / math.sqrt(len(diff)) if len(diff) > 1 else 0.0
                out.at[i, "diff_vs_best_baseline"] = diff.mean()
                out.at[i, "diff_ci_low"] = diff.mean() - half
                out.at[i, "diff_ci_high"] = diff.mean() + half
    return out[[*keys, *SUMMARY_COLUMNS]]


def _md_table(headers: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def grid_columns(summary: pd.DataFrame) -> list[str]:
    """The grid's keys among a summary's (or an ``episodes.csv``'s) columns: the dotted
    paths (``sweep.episode_columns`` puts one column per grid key there)."""
    return [c for c in summary.columns if "." in c]


def summary_markdown(summary: pd.DataFrame, title: str) -> str:
    """The summary as Markdown: one table per scenario, and the paper's tables beside ours.
    An experiment's grid keys are columns after ``d_gap`` (one row per grid point)."""
    grid_keys = grid_columns(summary)

    def cell(r: Any) -> list[str]:
        return [f"{r.d_gap:g}", *(label(r[k]) for k in grid_keys)]

    parts = [f"# {title}", "",
             "Mean over episodes per cell. Reward: `reward_traj` over the whole episode (after "
             "a collision the ego counts as standing still; no collision term). "
             "Diff: mean paired difference to the cell's best baseline, 95 % CI.", ""]
    for sc, block in summary.groupby("scenario", sort=False):
        parts += [f"## {sc}", ""]
        rows = []
        for _, r in block.iterrows():
            rows.append([*cell(r), r.method, f"{r.reward_mean:.2f} ± {r.reward_std:.2f}",
                         f"{r.warning_cost:.4g}",
                         f"{r.n_text:.2f}", f"{r.n_voice:.2f}", f"{r.n_alarm:.2f}",
                         f"{r.n_takeover:.2f}", f"{r.collision_rate:.3f}",
                         f"{r.first_warning_time:.2f}", f"{r.max_decel:.2f}",
                         f"{r.max_jerk:.1f}", f"{r.diff_vs_best_baseline:+.2f} "
                         f"[{r.diff_ci_low:+.2f}, {r.diff_ci_high:+.2f}]"
                         if np.isfinite(r.diff_vs_best_baseline) else "",
                         str(int(r.episodes))])
        parts.append(_md_table(["d_gap", *grid_keys, "method", "reward", "warning cost",
                                "text", "voice", "alarm",
                                "takeover", "collisions", "1st warning s", "max decel",
                                "max jerk", "diff vs best baseline", "n"], rows))
        parts.append("")
        if "objective_mean" in block and block.objective_mean.notna().any():
            layer = bool((block.get("aeb_layer_rate", pd.Series(dtype=float)) > 0).any())
            parts += ["The searchers' whole objective (undiscounted, per episode): "
                      "trajectory + warnings (take-overs included) + collisions; and the "
                      "share of episodes at the deceleration limit"
                      + (" and of those the independent AEB layer fired in" if layer else "")
                      + ".", ""]
            rows = [[*cell(r), r.method, f"{r.objective_mean:.4g}",
                     f"{r.reward_mean:.2f}", f"{r.warning_cost:.4g}",
                     f"{r.collision_cost:.4g}", f"{r.decel_limit_share:.3f}",
                     *([f"{r.aeb_layer_rate:.3f}"] if layer else [])]
                    for _, r in block.iterrows()]
            parts.append(_md_table(["d_gap", *grid_keys, "method", "objective", "trajectory",
                                    "warnings + take-overs", "collisions",
                                    "at decel limit", *(["AEB layer fired"] if layer else [])],
                                   rows))
            parts.append("")
    parts += ["## Beside the paper", "", paper_comparison(summary)]
    return "\n".join(parts) + "\n"


def paper_comparison(summary: pd.DataFrame) -> str:
    """Tables II and III of the paper beside ours, cell by cell (ours: re-issuing baselines
    under the paper's names, escalating ones separately); with a grid, one row per grid
    point (its keys as columns)."""
    grid_keys = grid_columns(summary)
    ours = {(r.scenario, float(r.d_gap), r.method, tuple(str(r[k]) for k in grid_keys)): r
            for _, r in summary.iterrows()}
    points = list(dict.fromkeys(tuple(str(v) for v in p) for p in
                                summary[grid_keys].itertuples(index=False))) \
        if grid_keys else [()]
    rows = []
    show = [("mdp", "mdp"), ("pomdp", "pomdp"), ("ttc", "ttc_reissue"),
            ("rule", "rule_reissue"), (None, "ttc"), (None, "rule"), (None, "pomdp_delay"),
            (None, "mdp_true")]
    for (sc, gap), paper in PAPER_TABLE_II.items():
        for point in points:
            for paper_name, our_name in show:
                r = ours.get((sc, gap, our_name, point))
                if r is None:
                    continue
                p = paper.get(paper_name) if paper_name else None
                rows.append([sc, f"{gap:g}", *(label(r[k]) for k in grid_keys), our_name,
                             f"{p[0]:.2f} ± {p[1]:.2f}" if p else "-",
                             f"{r.reward_mean:.2f} ± {r.reward_std:.2f}"])
    t2 = _md_table(["scenario", "d_gap", *grid_keys, "method", "paper (Table II)", "warnsim"],
                   rows)
    rows = []
    for gap, paper in PAPER_TABLE_III.items():
        for point in points:
            for paper_name, our_name in show:
                r = ours.get(("cut_in", gap, our_name, point))
                if r is None:
                    continue
                p = paper.get(paper_name) if paper_name else None
                rows.append([f"{gap:g}", *(label(r[k]) for k in grid_keys), our_name,
                             " / ".join(f"{x:.2f}" for x in p) if p else "-",
                             f"{r.n_text:.2f} / {r.n_voice:.2f} / {r.n_alarm:.2f} / "
                             f"{r.n_takeover:.2f}"])
    t3 = _md_table(["d_gap", *grid_keys, "method", "paper (Table III) text/voice/alarm/takeover",
                    "warnsim"], rows)
    return ("Table II (trajectory reward):\n\n" + t2 + "\n\nTable III (cut-in warning "
            "counts):\n\n" + t3 + "\n")


# --------------------------------------------------------------------------- figures


def _episode_steps(exp_path: Path, out: Path, scenario: str, d_gap: float, method: str,
                   replicates: range) -> list[pd.DataFrame]:
    """Steps of some episodes of the sweep: from ``out/steps`` where the sweep kept them,
    else re-run (an episode is deterministic given its seed: the same trajectory). Only
    the experiment's first grid point: a figure never mixes grid points."""
    from warnsim.experiment import load_experiment
    from warnsim.methods import method_name
    from warnsim.sweep import EpisodeOutputs, run_one

    exp_run = load_experiment(exp_path)
    point = exp_run.grid_points()[0]
    wanted = set(replicates)
    frames = []
    tmp = out / "figures" / ".steps"
    names = {m: method_name(m, exp_path.parent) for m in exp_run.methods}
    for spec in exp_run.episodes():
        if (spec.scenario, spec.d_gap, names[spec.method], spec.grid) != (
                scenario, d_gap, method, point) or spec.replicate not in wanted:
            continue
        kept = out / "steps" / f"{spec.file_stem}.csv"
        if not kept.exists():
            tmp.mkdir(parents=True, exist_ok=True)
            run_one(exp_run, spec, EpisodeOutputs(steps_dir=str(tmp)))
            kept = tmp / f"{spec.file_stem}.csv"
        frames.append(pd.read_csv(kept, keep_default_na=False, na_values=[""]))
        if kept.parent == tmp:
            kept.unlink()
    return frames


def _steps_for(exp_path: Path, out: Path, scenario: str, d_gap: float, method: str,
               replicate: int = 0) -> pd.DataFrame | None:
    frames = _episode_steps(exp_path, out, scenario, d_gap, method,
                            range(replicate, replicate + 1))
    return frames[0] if frames else None


MAX_GRID_ROWS = 12
"""The reward figures draw one row of panels per grid point, up to this many (the title
says when a sweep has more and which ones are drawn; every point is in ``summary.csv``)."""


def _grid_rows(summary: pd.DataFrame, grid_keys: list[str]
               ) -> tuple[list[tuple[str, pd.DataFrame]], str]:
    """The summary split by grid point (in its order), at most :data:`MAX_GRID_ROWS`, each
    with its label (``""`` without a grid), and a note when points are left out."""
    if not grid_keys:
        return [("", summary)], ""
    text = summary[grid_keys].map(str)  # a null value (NaN) is "nan", equal to itself
    points = list(dict.fromkeys(text.itertuples(index=False, name=None)))
    rows = []
    for point in points[:MAX_GRID_ROWS]:
        mask = np.ones(len(summary), dtype=bool)
        for k, v in zip(grid_keys, point, strict=True):
            mask &= same(text[k], v)
        rows.append((point_label(summary[mask][grid_keys].iloc[0], grid_keys),
                     summary[mask]))
    note = (f"the first {MAX_GRID_ROWS} of {len(points)} grid points (all in summary.csv)"
            if len(points) > MAX_GRID_ROWS else "")
    return rows, note


def _wrap(text: str, width: int = 90) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text, width, break_on_hyphens=False))


def figures(out: Path, summary: pd.DataFrame) -> list[Path]:
    """Fig. 6 (belief over time), Fig. 7 (speed profiles), reward against gap. The episodes
    the figures show are re-run when the sweep kept no steps (about 15 s for Fig. 7).

    With a grid, every figure names the grid point(s) it draws: the reward figures have one
    row of panels per grid point (see :data:`MAX_GRID_ROWS`), and Figs. 6 and 7, whose
    episodes may be re-run, show the experiment's first grid point, named in their titles.
    """
    os.environ.setdefault("MPLBACKEND", "Agg")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig_dir = out / "figures"
    fig_dir.mkdir(exist_ok=True)
    written = []
    exp_path = out / "experiment.yaml"
    grid_keys = grid_columns(summary)
    grid_rows, note = _grid_rows(summary, grid_keys)
    at = ""  # Figs. 6 and 7: the first grid point
    if grid_keys and exp_path.exists():
        from warnsim.experiment import load_experiment

        points = load_experiment(exp_path).grid_points()
        at = _wrap(f"grid point 1 of {len(points)}: {point_label(points[0])}")

    # reward against gap, for the scenarios swept over more than one gap
    gaps = summary.groupby("scenario", sort=False).d_gap.nunique()
    scenarios = [sc for sc in dict.fromkeys(summary.scenario) if gaps[sc] > 1]
    if scenarios:
        n = len(grid_rows)
        fig, axes = plt.subplots(n, len(scenarios), figsize=(
            6 * len(scenarios), 4.2 if n == 1 else 3.6 * n + 0.4), squeeze=False)
        for row, (point, part) in zip(axes, grid_rows, strict=True):
            for ax, sc in zip(row, scenarios, strict=True):
                block = part[part.scenario == sc]
                for method, g in block.groupby("method", sort=False):
                    g = g.sort_values("d_gap")
                    ax.errorbar(g.d_gap, g.reward_mean, yerr=g.reward_std, marker="o",
                                capsize=3, label=method)
                if point:
                    ax.set_title(_wrap(f"{sc}: {point}", 70), fontsize=8)
                else:
                    ax.set_title(sc)
                ax.set_xlabel("d_gap (m)")
                ax.set_ylabel("mean reward_traj (± std)")
                ax.grid(alpha=0.3)
        axes[0][-1].legend(fontsize=8)
        if note:
            fig.suptitle(note, fontsize=9)
        fig.tight_layout()
        path = fig_dir / "reward_vs_gap.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)

    single = [sc for sc in dict.fromkeys(summary.scenario) if gaps[sc] == 1]
    if not scenarios and 0 < len(single) <= MAX_SCENARIO_PANELS:
        written.append(_by_scenario_figure(plt, grid_rows, note, single, fig_dir))
    if not exp_path.exists():
        return written
    methods = list(dict.fromkeys(summary.method))
    # Fig. 7: speed profiles, hard_brake at 13.5 m: mean and 10-90 % band of the first
    # FIG7_DRIVERS drivers of each method (the same drivers for every method)
    if ((summary.scenario == "hard_brake") & (summary.d_gap == 13.5)).any():
        fig, ax = plt.subplots(figsize=(8.5, 4.6))
        for method in methods:
            frames = _episode_steps(exp_path, out, "hard_brake", 13.5, method,
                                    range(FIG7_DRIVERS))
            if not frames:
                continue
            n = min(len(f) for f in frames)
            v = np.stack([f.ego_v.to_numpy()[:n] for f in frames])
            t = frames[0].t.to_numpy()[:n]
            line, = ax.plot(t, v.mean(axis=0), label=method)
            ax.fill_between(t, np.percentile(v, 10, axis=0), np.percentile(v, 90, axis=0),
                            color=line.get_color(), alpha=0.12)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("ego speed (m/s): mean, 10-90 % band")
        title = f"hard_brake, d_gap 13.5 m, {FIG7_DRIVERS} drivers per method (Fig. 7)"
        if at:
            ax.set_title(f"{title}\n{at}", fontsize=9)
        else:
            ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        path = fig_dir / "fig7_speed_hard_brake_13.5.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    # Fig. 6: belief over time for the searcher
    pick = next((m for m in ("pomdp", "pomdp_delay", "mdp") if m in methods), None)
    if pick is not None and ((summary.scenario == "hard_brake") & (summary.d_gap == 13.5)).any():
        steps = _steps_for(exp_path, out, "hard_brake", 13.5, pick)
        if steps is not None:
            written.append(_belief_figure(plt, steps, fig_dir, pick, at))
    return written


MAX_SCENARIO_PANELS = 8
"""A sweep without a gap sweep gets one panel per scenario, up to this many."""


def _by_scenario_figure(plt: Any, grid_rows: list[tuple[str, pd.DataFrame]], note: str,
                        scenarios: list[str], fig_dir: Path) -> Path:
    """Mean ``reward_traj`` (± std) per method, one panel per scenario (and one row of
    panels per grid point), each bar labelled with the collision and take-over rates."""
    n = len(grid_rows)
    fig, axes = plt.subplots(n, len(scenarios), figsize=(4.8 * len(scenarios), 4.4 * n),
                             squeeze=False)
    for row, (point, part) in zip(axes, grid_rows, strict=True):
        for ax, sc in zip(row, scenarios, strict=True):
            block = part[part.scenario == sc]
            x = np.arange(len(block))
            ax.bar(x, block.reward_mean, yerr=block.reward_std, capsize=3, color="tab:blue",
                   alpha=0.75)
            labels = [f"{r.method}  c {r.collision_rate:.2f} t {r.takeover_rate:.2f}"
                      for r in block.itertuples()]
            ax.set_xticks(x, labels, rotation=60, ha="right", fontsize=7)
            ax.set_title(_wrap(f"{sc}: {point}", 55) if point else sc, fontsize=9)
            ax.set_ylabel("mean reward_traj (± std)")
            ax.grid(alpha=0.3, axis="y")
    fig.suptitle("per method: c = collision rate, t = take-over rate"
                 + (f"; {note}" if note else ""), fontsize=9)
    fig.tight_layout()
    path = fig_dir / "by_scenario.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _belief_figure(plt: Any, steps: pd.DataFrame, fig_dir: Path, method: str, at: str = ""
                   ) -> Path:
    belief = steps.filter(like="belief_")
    kinds: dict[str, pd.Series] = {}
    for col in belief.columns:
        label = col[len("belief_"):]
        kind = label.split("[")[0]
        kinds[kind] = kinds.get(kind, 0) + belief[col]
    fig, (top, ax) = plt.subplots(2, 1, figsize=(7.5, 5.2), sharex=True,
                                  gridspec_kw={"height_ratios": [1, 3]})
    truth = steps.true_mode.astype(str).str.split("[").str[0]
    order = list(dict.fromkeys(truth))
    top.step(steps.t, [order.index(x) for x in truth], where="post", color="k")
    top.set_yticks(range(len(order)), order, fontsize=7)
    title = f"hard_brake 13.5 m, {method}, replicate 0 (Fig. 6): ground truth"
    if at:
        top.set_title(f"{title}\n{at}", fontsize=8)
    else:
        top.set_title(title)
    for kind, series in kinds.items():
        ax.plot(steps.t, series, label=kind)
    warned = steps[steps.warning.fillna("").isin(["text", "voice", "alarm", "takeover"])]
    for _, r in warned.iterrows():
        ax.axvline(r.t, color="grey", ls="--", lw=0.8)
        ax.text(r.t, 1.02, r.warning, rotation=90, fontsize=7, va="bottom")
    ax.set_ylim(0, 1.15)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("belief (summed per kind)")
    ax.legend(fontsize=8, loc="center right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = fig_dir / f"fig6_belief_{method}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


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
    from warnsim.episode import EPISODE_COLUMNS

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


def report(out: str | os.PathLike, with_figures: bool = True) -> dict[str, Any]:
    """Write ``summary.csv``, ``summary.md`` and figures for the sweep in ``out``."""
    from warnsim.outputs import fmt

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
    from warnsim.protocols import protocol_report

    protocols = protocol_report(out, episodes, grid_keys)
    from warnsim.robustness import mismatch_report

    mismatch = mismatch_report(out, episodes, grid_keys, with_figures)
    figs = figures(out, summary) if with_figures else []
    return {"cells": len(summary), "figures": [str(f) for f in figs],
            "protocol_cells": 0 if protocols is None else len(protocols),
            "mismatch_cells": 0 if mismatch is None else len(mismatch)}
