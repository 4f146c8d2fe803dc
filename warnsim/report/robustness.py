"""Model-mismatch report of a sweep whose grid varies the simulated drivers (``truth.*``).

Per method and grid point (pooled over the sweep's scenarios and gaps, and per scenario x
gap in the CSV): the collision rate and the take-over rate with 95 % Wilson intervals, the
mean number of warnings (text + voice + alarm) and the mean ``reward_traj`` with 95 %
normal-approximation intervals (``1.96 sd / sqrt(n)``), and the share of episodes at the
deceleration limit. ``warnsim report`` writes ``robustness.csv``, ``robustness.md`` and
``figures/robustness.png`` when the grid has a ``truth.*`` key.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pandas as pd

from warnsim.report.common import Z95, label, md_table, same


def wilson(k: float, n: int) -> tuple[float, float]:
    """95 % Wilson score interval of a proportion ``k / n``."""
    if n == 0:
        return math.nan, math.nan
    p = k / n
    den = 1.0 + Z95**2 / n
    centre = (p + Z95**2 / (2 * n)) / den
    half = Z95 * math.sqrt(p * (1 - p) / n + Z95**2 / (4 * n * n)) / den
    return min(p, max(0.0, centre - half)), max(p, min(1.0, centre + half))


def _mean_ci(x: pd.Series) -> tuple[float, float, float]:
    v = x.to_numpy(dtype=float)
    m = float(v.mean())
    half = Z95 * float(v.std(ddof=1)) / math.sqrt(len(v)) if len(v) > 1 else 0.0
    return m, m - half, m + half


def mismatch_table(episodes: pd.DataFrame, grid_keys: list[str], by: list[str]
                   ) -> pd.DataFrame:
    """One row per ``by`` x grid point x method (see the module doc)."""
    keys = [*by, *grid_keys, "method"]
    rows = []
    for key, g in episodes.groupby(keys, sort=False, dropna=False):
        n = len(g)
        k_col = int(g.collided.sum())
        k_to = int((g.n_takeover > 0).sum())
        warn = g.n_text + g.n_voice + g.n_alarm
        c_lo, c_hi = wilson(k_col, n)
        t_lo, t_hi = wilson(k_to, n)
        w_m, w_lo, w_hi = _mean_ci(warn)
        r_m, r_lo, r_hi = _mean_ci(g.reward_traj)
        rows.append({
            **dict(zip(keys, key if isinstance(key, tuple) else (key,), strict=True)),
            "episodes": n, "collision_rate": k_col / n, "collision_ci_low": c_lo,
            "collision_ci_high": c_hi, "takeover_rate": k_to / n, "takeover_ci_low": t_lo,
            "takeover_ci_high": t_hi, "warnings": w_m, "warnings_ci_low": w_lo,
            "warnings_ci_high": w_hi, "reward_mean": r_m, "reward_ci_low": r_lo,
            "reward_ci_high": r_hi,
            "decel_limit_share": float(g.at_decel_limit.mean())
            if "at_decel_limit" in g else math.nan,
        })
    return pd.DataFrame(rows)


def _markdown(table: pd.DataFrame, grid_keys: list[str]) -> str:
    head = ["method", *grid_keys, "collisions [95 % CI]", "take-overs [95 % CI]",
            "warnings [95 % CI]", "reward_traj [95 % CI]", "at decel limit", "n"]
    rows = []
    for _, r in table.sort_values(["method", *grid_keys], kind="stable").iterrows():
        rows.append([
            r.method, *(label(r[k]) for k in grid_keys),
            f"{r.collision_rate:.3f} [{r.collision_ci_low:.3f}, {r.collision_ci_high:.3f}]",
            f"{r.takeover_rate:.3f} [{r.takeover_ci_low:.3f}, {r.takeover_ci_high:.3f}]",
            f"{r.warnings:.2f} [{r.warnings_ci_low:.2f}, {r.warnings_ci_high:.2f}]",
            f"{r.reward_mean:.0f} [{r.reward_ci_low:.0f}, {r.reward_ci_high:.0f}]",
            f"{r.decel_limit_share:.3f}", str(int(r.episodes))])
    return md_table(head, rows)


def _short(key: str) -> str:
    """A grid key as a panel title says it: the drivers' ``T_D``, the ``believed preset``."""
    last = key.split(".")[-1]
    return last if key.startswith("truth.") else f"believed {last}"


def _figure(table: pd.DataFrame, grid_keys: list[str], path: Path) -> Path:
    """Collision rate (top) and take-over rate (bottom) against the last numeric ``truth.*``
    grid key (the last one, by position, when none is numeric), one column per combination
    of the other grid keys, one line per method. A method
    that collides in every episode of every cell (``none``) is left out and named."""
    os.environ.setdefault("MPLBACKEND", "Agg")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    truth = [k for k in grid_keys if k.startswith("truth.")]
    numeric = [k for k in truth if pd.to_numeric(table[k], errors="coerce").notna().all()]
    x_key = (numeric or truth)[-1]
    categorical = not numeric
    panel_keys = [k for k in grid_keys if k != x_key]
    panels = list(dict.fromkeys(zip(*(table[k] for k in panel_keys), strict=True))) \
        if panel_keys else [()]
    always = [m for m, g in table.groupby("method", sort=False) if (g.collision_rate == 1).all()]
    shown = table[~table.method.isin(always)]
    fig, axes = plt.subplots(2, len(panels), figsize=(4.6 * len(panels), 7.0), squeeze=False,
                             sharey="row")
    rows = (("collision", "collision rate"), ("takeover", "take-over rate"))
    for c, panel in enumerate(panels):
        mask = np.ones(len(shown), dtype=bool)
        for k, v in zip(panel_keys, panel, strict=True):
            mask &= same(shown[k], v)
        block = shown[mask]
        for r, (col, name) in enumerate(rows):
            ax = axes[r][c]
            for method, g in block.groupby("method", sort=False):
                xs = (np.arange(len(g)) if categorical
                      else g[x_key].astype(float).to_numpy())
                y = g[f"{col}_rate"].to_numpy()
                err = np.clip(np.vstack([y - g[f"{col}_ci_low"].to_numpy(),
                                         g[f"{col}_ci_high"].to_numpy() - y]), 0.0, None)
                ax.errorbar(xs, y, yerr=err, marker="o", capsize=3, label=method)
            ax.set_ylabel(f"{name} (95 % CI)")
            ax.grid(alpha=0.3)
            if r == 0:
                ax.set_title("\n".join(f"{_short(k)} {label(v)}"
                                       for k, v in zip(panel_keys, panel, strict=True)),
                             fontsize=9)
            else:
                ax.set_xlabel(f"{x_key}")
    axes[0][0].legend(fontsize=8)
    if always:
        fig.suptitle(f"not shown: {', '.join(always)} (collides in every episode)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def mismatch_report(out: Path, episodes: pd.DataFrame, grid_keys: list[str],
                    with_figures: bool = True) -> pd.DataFrame | None:
    """Write the mismatch report into ``out`` when the grid varies ``truth.*``; returns the
    pooled table (``None``: not a mismatch sweep)."""
    from warnsim.outputs import write_rows

    if not any(k.startswith("truth.") for k in grid_keys):
        return None
    cells = mismatch_table(episodes, grid_keys, ["scenario", "d_gap"])
    write_rows(out / "robustness.csv", list(cells.columns), cells.to_dict("records"))
    pooled = mismatch_table(episodes, grid_keys, [])
    scope = ", ".join(f"{sc} {gap:g} m" for sc, gap in
                      dict.fromkeys(zip(episodes.scenario, episodes.d_gap, strict=True)))
    text = ["# Model mismatch", "",
            f"Pooled over {scope}; per scenario and gap in robustness.csv. Collisions and "
            "take-overs: share of episodes, 95 % Wilson interval; warnings (text + voice + "
            "alarm per episode) and reward_traj: mean, 95 % normal interval.", "",
            _markdown(pooled, grid_keys), ""]
    (out / "robustness.md").write_text("\n".join(text))
    if with_figures:
        (out / "figures").mkdir(exist_ok=True)
        _figure(pooled, grid_keys, out / "figures" / "robustness.png")
    return pooled
