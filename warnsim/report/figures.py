"""The figures of a report: reward and warnings against the gap, one panel per scenario,
and the belief over time of one episode per searcher (re-run from its seed)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from warnsim.report.common import point_label, same
from warnsim.report.summary import FIG7_DRIVERS, grid_columns


def episode_steps(exp_path: Path, out: Path, scenario: str, d_gap: float, method: str,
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
    frames = episode_steps(exp_path, out, scenario, d_gap, method,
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
            frames = episode_steps(exp_path, out, "hard_brake", 13.5, method,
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
