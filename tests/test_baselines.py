"""Baselines (TTC thresholds, eqs. 11-13) and safety measures on hand-computed scenes."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from warnsim import metrics
from warnsim.config import RuleAlphas, TtcLevels, load_config
from warnsim.episode import run_episode
from warnsim.methods import make_method
from warnsim.methods.baselines import LevelPolicy, rule_d_min, rule_level, ttc_level
from warnsim.scenario import load_scenario
from warnsim.warning import WarningLevel as W

ALONE = {"aeb.independent": False}
"""The warning system alone: no independent AEB layer (``aeb.independent``) to save the
unwarned driver."""


ROOT = Path(__file__).resolve().parents[1]
TH = TtcLevels()  # text 4.0, voice 3.0, alarm 2.5, takeover 1.5 s


def test_each_ttc_threshold_is_crossed_at_the_expected_step() -> None:
    """Closing at 2 m/s from 10 m: TTC = 5 - 0.1 k after k steps of 0.1 s."""
    gap0, closing, dt = 10.0, 2.0, 0.1
    first: dict[W, int] = {}
    for k in range(60):
        ttc = (gap0 - closing * k * dt) / closing
        level = ttc_level(ttc, TH)
        first.setdefault(level, k)
    assert first[W.text] == 11  # 5 - 0.1 k < 4.0 -> k > 10
    assert first[W.voice] == 21  # < 3.0 -> k > 20
    assert first[W.alarm] == 26  # < 2.5 -> k > 25
    assert first[W.takeover] == 36  # < 1.5 -> k > 35
    assert ttc_level(math.inf, TH) is W.none and ttc_level(4.0, TH) is W.none


def test_rule_at_alpha_one_is_eq13_exactly() -> None:
    rng = np.random.default_rng(0)
    acc_min, T_D = -6.67, 1.0
    only_takeover = RuleAlphas(text=-100.0, voice=-100.0, alarm=-100.0, takeover=1.0)
    hits = 0
    for _ in range(2000):
        gap, v_f, v_e = rng.uniform(0, 40), rng.uniform(0, 20), rng.uniform(0, 20)
        # eq. 13, written out from the paper (no warnsim code): braking now, without the
        # reaction delay, the ego still reaches the point where the front vehicle stops
        margin = gap + v_f**2 / (2 * abs(acc_min)) - v_e**2 / (2 * abs(acc_min))
        if abs(margin) < 1e-9:
            continue  # on the boundary rounding decides
        lvl = rule_level(gap, v_f, v_e, acc_min, T_D, only_takeover)
        assert (lvl is W.takeover) == (margin <= 0.0), (gap, v_f, v_e)
        hits += margin <= 0.0
    assert 100 < hits < 1900


def test_rule_levels_by_alpha_on_a_hand_computed_scene() -> None:
    # v_ego 11, v_front 12, gap 8.5, acc_min -6.67, T_D 1: d_front = 144/13.34 = 10.7946,
    # d_ego = 11 + 121/13.34 = 20.0705, d_min = -0.7759
    d_min = rule_d_min(8.5, 12.0, 11.0, -6.67, 1.0)
    assert d_min == pytest.approx(8.5 + 144 / 13.34 - 11 - 121 / 13.34)
    alphas = RuleAlphas()  # text -1, voice -0.5, alarm 0, takeover 1
    assert rule_level(8.5, 12.0, 11.0, -6.67, 1.0, alphas) is W.alarm  # -0.78 <= 0
    assert rule_level(11.0, 12.0, 11.0, -6.67, 1.0, alphas) is W.voice  # 1.72 <= 5.5
    assert rule_level(20.0, 12.0, 11.0, -6.67, 1.0, alphas) is W.text  # 10.72 <= 11
    assert rule_level(25.0, 12.0, 11.0, -6.67, 1.0, alphas) is W.none
    assert rule_level(math.inf, 0.0, 11.0, -6.67, 1.0, alphas) is W.none


def test_escalating_issues_each_level_at_most_once_and_reissuing_every_time() -> None:
    levels = [W.none, W.text, W.text, W.voice, W.text, W.voice, W.alarm, W.alarm, W.none,
              W.alarm, W.takeover, W.takeover]
    esc, re = LevelPolicy(reissue=False), LevelPolicy(reissue=True)
    out_esc = [esc(lv) for lv in levels]
    out_re = [re(lv) for lv in levels]
    issued = [w for w in out_esc if w is not W.none]
    assert issued == [W.text, W.voice, W.alarm, W.takeover]
    assert out_re == levels


def test_safety_measures_by_hand() -> None:
    gap = np.array([10.0, 8.0, 6.0, np.inf, -0.5])
    v = np.array([11.0, 11.0, 10.0, 10.0, 9.0])
    v_lead = np.array([8.0, 8.0, 10.0, 0.0, 8.0])
    np.testing.assert_allclose(metrics.ttc(gap, v, v_lead), [10 / 3, 8 / 3, np.inf, np.inf,
                                                              0.0])
    np.testing.assert_allclose(metrics.time_headway(gap, v), [10 / 11, 8 / 11, 0.6, np.inf, 0.0])
    np.testing.assert_allclose(metrics.drac(gap, v, v_lead), [9 / 20, 9 / 16, 0.0, 0.0, np.inf])
    a = np.array([0.0, -2.0, -5.0, -5.0])
    np.testing.assert_allclose(metrics.jerk(a, 0.1), [-20.0, -30.0, 0.0])
    m = metrics.episode_measures(gap[:4], v[:4], v_lead[:4], a, 0.1)
    assert m == pytest.approx({"min_gap": 6.0, "min_ttc": 8 / 3, "min_thw": 0.6,
                               "max_drac": 9 / 16, "max_decel": 5.0, "max_jerk": 30.0})


CELLS = [(n, g) for n in ("hard_brake", "cut_in") for g in (8.5, 13.5, 18.5)]


@pytest.mark.parametrize(("name", "gap"), CELLS)
def test_baselines_warn_before_a_blind_driver_would_collide(name, gap) -> None:
    sc = load_scenario(ROOT / "sumo_scenarios" / name / "scenario.yaml")
    cfg = load_config(None, ALONE)
    blind = run_episode(sc, cfg, make_method("none"), seed=0, d_gap=gap, record_steps=False)
    assert blind.summary.collided == 1
    for method in ("ttc", "rule", "ttc_reissue", "rule_reissue"):
        for seed in range(3):
            r = run_episode(sc, cfg, make_method(method), seed=seed, d_gap=gap,
                            record_steps=False)
            first = r.summary.first_warning_time
            assert first < blind.summary.collision_time, (method, seed)
