"""The summary of a sweep (``summary.csv``, ``summary.md``): per scenario x ``d_gap`` x grid
point x method, the means, rates and paired differences against the best baseline, and the
paper's Tables II and III beside ours."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

from warnsim.report.common import Z95, label, md_table, same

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
        parts.append(md_table(["d_gap", *grid_keys, "method", "reward", "warning cost",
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
            parts.append(md_table(["d_gap", *grid_keys, "method", "objective", "trajectory",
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
    t2 = md_table(["scenario", "d_gap", *grid_keys, "method", "paper (Table II)", "warnsim"],
                   rows)
    rows = []
    for gap, paper_iii in PAPER_TABLE_III.items():
        for point in points:
            for paper_name, our_name in show:
                r = ours.get(("cut_in", gap, our_name, point))
                if r is None:
                    continue
                counts = paper_iii.get(paper_name) if paper_name else None
                rows.append([f"{gap:g}", *(label(r[k]) for k in grid_keys), our_name,
                             " / ".join(f"{x:.2f}" for x in counts) if counts else "-",
                             f"{r.n_text:.2f} / {r.n_voice:.2f} / {r.n_alarm:.2f} / "
                             f"{r.n_takeover:.2f}"])
    t3 = md_table(["d_gap", *grid_keys, "method", "paper (Table III) text/voice/alarm/takeover",
                    "warnsim"], rows)
    return ("Table II (trajectory reward):\n\n" + t2 + "\n\nTable III (cut-in warning "
            "counts):\n\n" + t3 + "\n")
