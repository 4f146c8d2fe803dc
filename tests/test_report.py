"""The report's numbers equal a direct pandas computation from the same episodes.csv."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from warnsim.cli import main
from warnsim.experiment import load_experiment
from warnsim.sweep import sweep

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def swept(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("report") / "smoke"
    exp = tmp_path_factory.mktemp("exp") / "e.yaml"
    exp.write_text((ROOT / "runners" / "smoke.yaml").read_text().replace(
        "../sumo_scenarios", str(ROOT / "sumo_scenarios")).replace(
        "methods: [pomdp, rule_reissue]", "methods: [pomdp, rule, rule_reissue]").replace(
        "gaps: [8.5, 18.5]", "gaps: [8.5, 13.5]"))
    sweep(load_experiment(exp), out, workers=2, progress=io.StringIO())
    assert main(["report", str(out)]) == 0
    return out


def test_summary_numbers_match_pandas(swept: Path) -> None:
    eps = pd.read_csv(swept / "episodes.csv")
    summ = pd.read_csv(swept / "summary.csv", keep_default_na=False, na_values=[""])
    cell = ["scenario", "d_gap", "driver.T_D"]
    g = eps.groupby([*cell, "method"])
    expect = pd.DataFrame({
        "reward_mean": g.reward_traj.mean(), "reward_std": g.reward_traj.std(ddof=0),
        "warning_cost": g.warning_cost.mean(),
        "n_alarm": g.n_alarm.mean(), "n_voice": g.n_voice.mean(), "n_text": g.n_text.mean(),
        "n_takeover": g.n_takeover.mean(), "collision_rate": g.collided.mean(),
        "takeover_rate": g.n_takeover.apply(lambda s: (s > 0).mean()),
        "max_jerk": g.max_jerk.mean(), "episodes": g.size()}).reset_index()
    merged = summ.merge(expect, on=[*cell, "method"], suffixes=("", "_pd"))
    assert len(merged) == len(summ) == len(expect) == 2 * 2 * 2 * 3
    for col in ("reward_mean", "reward_std", "warning_cost", "n_alarm", "n_voice", "n_text",
                "n_takeover", "collision_rate", "takeover_rate", "max_jerk", "episodes"):
        np.testing.assert_allclose(merged[col], merged[f"{col}_pd"], rtol=1e-12, err_msg=col)
    # paired difference to the best baseline, by hand for every row
    for _, row in summ.iterrows():
        sub = eps[(eps.scenario == row.scenario) & (eps.d_gap == row.d_gap)
                  & (eps["driver.T_D"] == row["driver.T_D"])]
        means = sub[sub.method.isin(["rule", "rule_reissue"])].groupby("method").reward_traj.mean()
        best = means.idxmax()
        assert row.best_baseline == best
        a = sub[sub.method == row.method].set_index("seed").reward_traj
        b = sub[sub.method == best].set_index("seed").reward_traj
        d = (a - b).dropna()
        assert len(d) == 4
        half = 1.959963984540054 * d.std(ddof=1) / math.sqrt(len(d))
        assert row.diff_vs_best_baseline == pytest.approx(d.mean(), abs=1e-9)
        assert row.diff_ci_low == pytest.approx(d.mean() - half, abs=1e-9)
        assert row.diff_ci_high == pytest.approx(d.mean() + half, abs=1e-9)


def test_markdown_and_figures_are_written(swept: Path) -> None:
    md = (swept / "summary.md").read_text()
    assert "## hard_brake" in md and "## cut_in" in md and "Table II" in md
    figs = sorted(p.name for p in (swept / "figures").glob("*.png"))
    assert figs == ["fig6_belief_pomdp.png", "fig7_speed_hard_brake_13.5.png",
                    "reward_vs_gap.png"]
    assert all((swept / "figures" / f).stat().st_size > 10_000 for f in figs)


def test_figures_show_one_grid_point(swept: Path) -> None:
    """Figs. 6 and 7 re-run (or read) episodes of the experiment's first grid point only:
    the smoke grid has two T_D values, each with 4 drivers per method."""
    from warnsim.report import _episode_steps

    frames = _episode_steps(swept / "experiment.yaml", swept, "hard_brake", 13.5, "pomdp",
                            range(40))
    assert len(frames) == 4

