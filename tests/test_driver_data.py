"""The driver grounded in data: presets and their sources, the IDM + CAH car following, the
jerk limit, the simulated drivers configured apart from the models (model mismatch), and a
score that never favours a crash. Pure tests first, then closed loops in real SUMO."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from warnsim.config import (
    PRESET_DIR,
    TRUTH_SECTIONS,
    IdmParams,
    load_config,
    preset_doc,
    to_plain,
)
from warnsim.driver import DriverModel, GroundTruthDriver
from warnsim.episode import run_episode
from warnsim.idm import cah_scalar, idm_cah_scalar, idm_coeffs, idm_scalar
from warnsim.methods import make_method
from warnsim.modes import BLIND
from warnsim.scenario import load_scenario
from warnsim.warning import WarningLevel

ALONE = {"aeb.independent": False}
"""The warning system alone: no independent AEB layer (``aeb.independent``) to save the
unwarned driver."""


ROOT = Path(__file__).resolve().parents[1]
HARD_BRAKE = ROOT / "sumo_scenarios" / "hard_brake" / "scenario.yaml"
CUT_IN = ROOT / "sumo_scenarios" / "cut_in" / "scenario.yaml"
CONFIDENCE = {"read", "secondary", "derived", "assumed"}


# --------------------------------------------------------------------------- presets


def _leaves(doc: dict, prefix: str = "") -> dict[str, object]:
    """Dotted leaves of a preset document; a population and a transition row.warning are
    one leaf each (as the sources file lists them)."""
    out: dict[str, object] = {}
    for key, value in doc.items():
        path = f"{prefix}{key}"
        deep = isinstance(value, dict) and "dist" not in value and not (
            path.startswith("transition.") and path.count(".") == 2)
        if deep:
            out.update(_leaves(value, path + "."))
        else:
            out[path] = value
    return out


def test_every_preset_number_has_its_source_and_the_same_value() -> None:
    for preset in sorted(PRESET_DIR.glob("*.yaml")):
        if preset.name.endswith(".sources.yaml"):
            continue
        sources_path = preset.with_name(preset.stem + ".sources.yaml")
        assert sources_path.is_file(), f"{preset.name} has no sources file"
        values = _leaves(yaml.safe_load(preset.read_text()))
        sources = yaml.safe_load(sources_path.read_text())
        for key, value in values.items():
            assert key in sources, f"{preset.name}: {key} has no entry in {sources_path.name}"
            entry = sources[key]
            assert entry["value"] == value, (key, entry["value"], value)
            assert entry["confidence"] in CONFIDENCE, key
            assert entry["source"], key
            if entry["confidence"] != "assumed":
                assert entry["source"] != "none", key
        for key, entry in sources.items():  # nothing described that the preset does not set
            assert key in values or entry["value"] is None, key


def test_the_literature_preset_loads_with_its_sourced_values() -> None:
    cfg = load_config(None, {"driver.preset": "literature"})
    sources = yaml.safe_load((PRESET_DIR / "literature.sources.yaml").read_text())
    plain = to_plain(cfg)
    for key, entry in sources.items():
        if entry["value"] is None:
            continue
        node = plain
        parts = key.split(".")
        for part in parts:
            node = node[part]
        if parts[0] == "transition":  # the loader folds the row's own mode into UNCHANGED
            row = parts[1]
            node = {(row if t == "UNCHANGED" else t): p for t, p in node.items()}
        assert node == entry["value"], key
    assert cfg.driver.preset.value == "literature"
    # the paper's preset is the defaults, and a file's own values win over a preset's
    assert load_config(None, {"driver.preset": "paper"}) == load_config()
    over = load_config(None, {"driver.preset": "literature", "driver.jerk_max": 8.0})
    assert over.driver.jerk_max == 8.0 and over.driver.car_following.value == "idm_cah"
    one = load_config(None, {"driver.preset": "literature",
                             "transition.SAFE.voice": {"SAFE": 1.0}})
    assert one.transition.distribution("SAFE", "alarm") == {"UNCHANGED": 0.67,
                                                              "DELAY(SAFE->BRAKE)": 0.33}
    assert set(preset_doc("paper")) == set(TRUTH_SECTIONS)


def test_truth_lays_its_sections_over_the_models() -> None:
    cfg = load_config(None, {"truth.driver.preset": "literature",
                             "truth.driver.non_responder_share": 0.25})
    assert cfg.driver.car_following.value == "idm"  # the models believe the paper
    truth = cfg.truth_config
    assert truth.driver.car_following.value == "idm_cah"
    assert truth.driver.non_responder_share == 0.25
    assert truth.truth_config is truth and load_config().truth_config == load_config()
    # the believed paper preset under a literature model: truth.driver.preset=paper
    back = load_config(None, {"driver.preset": "literature", "truth.driver.preset": "paper"})
    assert back.truth_config.driver.car_following.value == "idm"
    assert back.truth_config.driver.T_D.nominal == 1.0


def test_non_responders_mix_into_the_models_transitions() -> None:
    cfg = load_config(None, {"driver.non_responder_share": 0.2})
    for row in ("BLIND", "SAFE"):
        for w in ("text", "voice", "alarm"):
            base = cfg.transition.distribution(row, w)
            mixed = cfg.model_transition.distribution(row, w)
            assert math.isclose(sum(mixed.values()), 1.0)
            for target, p in base.items():
                want = 0.8 * p + (0.2 if target == "UNCHANGED" else 0.0)
                assert mixed.get(target, 0.0) == pytest.approx(want)
        assert cfg.model_transition.distribution(row, "takeover") == {"BRAKE": 1.0}


# --------------------------------------------------------------------------- IDM + CAH


IDM = IdmParams(v0=30.0)  # T 1.5 s, s0 2 m, a 1.0, b 1.5, delta 4


@pytest.mark.parametrize(("v", "v_lead", "gap", "a_lead", "want"), [
    # v_l (v - v_l) <= -2 s a_l: a_CAH = v^2 a_l / (v_l^2 - 2 s a_l) = 225 (-3) / 220
    (15.0, 10.0, 20.0, -3.0, -675.0 / 220.0),
    # otherwise a_CAH = a_l - (v - v_l)^2 / (2 s) = 0 - 25 / 40
    (15.0, 10.0, 20.0, 0.0, -0.625),
    # the leader's acceleration is limited to the follower's a (1.0): 1 - 25 / 40
    (15.0, 10.0, 20.0, 2.0, 0.375),
    # a slower follower (v_l (v - v_l) = -50 <= 2 s 1.0 = ...): v^2 a_l / (v_l^2 - 2 s a_l)
    (10.0, 15.0, 20.0, -1.0, 100.0 * -1.0 / (225.0 + 40.0)),
    # same speeds, no acceleration: nothing to brake for
    (20.0, 20.0, 10.0, 0.0, 0.0),
])
def test_cah_matches_the_published_equation(v, v_lead, gap, a_lead, want) -> None:
    assert cah_scalar(v, v_lead, gap, a_lead, IDM.a) == pytest.approx(want, rel=1e-12)


def test_idm_cah_blends_as_published() -> None:
    p = IDM
    # a cut-in at the same speed 10 m ahead: the IDM brakes at 9.44 m/s^2, the blend
    # (1 - c) a_IDM + c (a_CAH + b tanh((a_IDM - a_CAH) / b)) about b
    a_idm = idm_scalar(20.0, 20.0, 10.0, idm_coeffs(p, p.v0))
    assert a_idm == pytest.approx(1.0 * (1 - (20 / 30) ** 4 - (32.0 / 10.0) ** 2))
    want = 0.01 * a_idm + 0.99 * (0.0 + 1.5 * math.tanh(a_idm / 1.5))
    got = idm_cah_scalar(20.0, 20.0, 10.0, 0.0, idm_coeffs(p, p.v0), 0.99)
    assert got == pytest.approx(want, rel=1e-12)
    assert -1.6 < got < -1.5
    # where the IDM brakes no harder than the CAH, it is the IDM
    for args in [(10.0, 12.0, 60.0, 0.0), (15.0, 10.0, 5.0, -8.0)]:
        a_i = idm_scalar(args[0], args[1], args[2], idm_coeffs(p, p.v0))
        a_c = cah_scalar(*args, p.a)
        got = idm_cah_scalar(*args, idm_coeffs(p, p.v0), 0.99)
        if a_i >= a_c:
            assert got == a_i
        else:
            assert got < a_i + 1e-12 or got == pytest.approx(
                0.01 * a_i + 0.99 * (a_c + 1.5 * math.tanh((a_i - a_c) / 1.5)))
    # coolness 0 is the IDM; a free road is the IDM's free road
    c = idm_coeffs(p, p.v0)
    assert idm_cah_scalar(20.0, 20.0, 10.0, 0.0, c, 0.0) == pytest.approx(a_idm)
    assert idm_cah_scalar(20.0, 0.0, math.inf, 0.0, c, 0.99) == idm_scalar(20.0, 0.0, math.inf,
                                                                           c)


def test_behaviour_means_vector_and_scalar_agree_with_cah_and_jerk() -> None:
    cfg = load_config(None, {"driver.preset": "literature"})
    model = DriverModel.from_config(cfg, 20.0, 0.1)
    rng = np.random.default_rng(3)
    v = rng.uniform(0, 25, 40)
    gap = rng.uniform(0.5, 60, 40)
    v_lead = rng.uniform(0, 25, 40)
    a_lead = rng.uniform(-8, 1, 40)
    a_prev = rng.uniform(-9, 2, 40)
    batch = model.behaviour_means(v, gap, v_lead, a_lead, a_prev)
    for i in range(40):
        np.testing.assert_allclose(model.behaviour_means_scalar(
            v[i], gap[i], v_lead[i], a_lead[i], a_prev[i]), batch[i], rtol=1e-12, atol=1e-12)
    # the jerk limit: no mean more than jerk_max * step below the last applied acceleration
    floor = np.maximum(a_prev - 12.65 * 0.1, np.maximum(-9.0, -v / 0.1))
    assert np.all(batch >= np.minimum(floor, 2.0)[:, None] - 1e-12)
    # releasing is free: from full braking the free-road mean is reached at once
    assert model.behaviour_means_scalar(10.0, math.inf, 0.0, 0.0, -9.0)[1] > 0.0


def test_the_ground_truth_draws_brake_deceleration_and_non_responders() -> None:
    cfg = load_config(None, {"driver.preset": "literature",
                             "driver.non_responder_share": 0.5})
    model = DriverModel.from_config(cfg, 11.0, 0.1)
    brakes, responders = [], []
    for seed in range(400):
        d = GroundTruthDriver.from_config(cfg, model, np.random.default_rng(seed))
        brakes.append(-d.model.a_decelerate)
        responders.append(d.responds)
        if not d.responds:
            for w in (WarningLevel.text, WarningLevel.voice, WarningLevel.alarm):
                assert d.warn(w) == BLIND
    brakes = np.array(brakes)
    assert brakes.min() >= 2.0 and brakes.max() <= 9.0
    assert 4.3 < brakes.mean() < 5.5 and 1.7 < brakes.std() < 2.6  # truncated N(4.9, 2.65)
    assert 0.42 < np.mean(responders) < 0.58


# --------------------------------------------------------------------------- closed loop


def test_a_crash_never_scores_above_the_same_drivers_safe_episode() -> None:
    """``--method none`` crashes a blind driver; the same driver attentive does not: the
    crash scores lower over the whole episode, and its collision cost is reported."""
    for path in (HARD_BRAKE, CUT_IN):
        sc = load_scenario(path)
        for gap in (8.5, 18.5):
            for seed in range(3):
                crash = run_episode(sc, load_config(None, ALONE), make_method("none"), seed=seed,
                                    d_gap=gap, record_steps=False).summary
                safe = run_episode(sc, load_config(None, {"driver.initial_mode": "safe", **ALONE}),
                                   make_method("none"), seed=seed, d_gap=gap,
                                   record_steps=False).summary
                assert crash.collided == 1 and safe.collided == 0, (path.name, gap)
                assert crash.reward_traj < safe.reward_traj, (path.name, gap, seed)
                assert crash.objective < safe.objective
                assert crash.collision_cost == -1e12 and safe.collision_cost == 0.0
                assert safe.objective == pytest.approx(safe.reward_traj
                                                          + safe.warning_cost)


def test_after_a_collision_the_ego_counts_as_standing_still() -> None:
    sc = load_scenario(HARD_BRAKE)
    r = run_episode(sc, load_config(None, ALONE), make_method("none"), seed=0, d_gap=8.5)
    steps = pd.DataFrame(r.steps)
    cfg = load_config(None, ALONE)
    v_d = sc.ego.speed
    a = np.diff(np.append(steps.ego_v.to_numpy(), np.nan)) / sc.step_length
    driven = -cfg.reward.w_v * (steps.ego_v - v_d) ** 2
    assert r.summary.collided == 1
    left = sc.n_steps - len(steps)
    standing = left * -cfg.reward.w_v * v_d ** 2
    # the driven steps' reward (the last step's acceleration is SUMO's, not in steps.csv)
    assert r.summary.reward_traj < driven.sum() + standing + 1e-6
    assert r.summary.reward_traj > driven.sum() + standing - cfg.reward.w_acc * 81 * len(a)


def test_the_literature_driver_brakes_with_a_jerk_limit_in_sumo() -> None:
    """Noise-free literature drivers: between two steps the applied acceleration never
    falls by more than jerk_max * step (releasing is free), outside the AEB's braking."""
    sc = load_scenario(CUT_IN)
    cfg = load_config(None, {"driver.preset": "literature", "driver.action_noise_sigma": 0.0,
                             "takeover.model": "reflex"})
    seen_braking = False
    for method in ("pomdp", "ttc"):
        for seed in range(3):
            r = run_episode(sc, cfg, make_method(method), seed=seed, d_gap=8.5)
            a = pd.DataFrame(r.steps).ego_a.to_numpy()
            assert np.all(np.diff(a) >= -12.65 * 0.1 - 1e-6), (method, seed)
            seen_braking |= bool(a.min() < -3.0)
            assert r.summary.at_decel_limit == 0
    assert seen_braking


def test_mismatched_drivers_follow_the_truth_and_the_models_the_belief() -> None:
    """Non-responders in the truth only: no warning ever changes a simulated driver's mode,
    while the planner (which believes everyone responds) keeps warning."""
    sc = load_scenario(HARD_BRAKE)
    cfg = load_config(None, {"truth.driver.non_responder_share": 1.0,
                             "takeover.model": "reflex"})
    r = run_episode(sc, cfg, make_method("ttc"), seed=1, d_gap=13.5)
    steps = pd.DataFrame(r.steps)
    warned = steps.warning.isin(["text", "voice", "alarm"])
    assert warned.any()
    took_over = steps.index[steps.warning == "takeover"]
    end = took_over[0] if len(took_over) else len(steps)
    assert set(steps.true_mode[:end]) == {"BLIND"}
    plain = run_episode(sc, load_config(None, {"takeover.model": "reflex"}), make_method("ttc"),
                        seed=1, d_gap=13.5)
    assert set(pd.DataFrame(plain.steps).true_mode) != {"BLIND"}


SENSOR_DIR = ROOT / "warnsim" / "data" / "sensors"


def test_every_sensor_preset_number_has_its_source_and_is_what_loads() -> None:
    presets = [p for p in sorted(SENSOR_DIR.glob("*.yaml")) if not p.name.endswith(".sources.yaml")]
    assert presets
    for preset in presets:
        sources_path = preset.with_name(preset.stem + ".sources.yaml")
        assert sources_path.is_file(), f"{preset.name} has no sources file"
        values = _leaves(yaml.safe_load(preset.read_text())["sensors"])
        sources = yaml.safe_load(sources_path.read_text())
        assert set(sources) == set(values), set(sources) ^ set(values)
        for key, value in values.items():
            entry = sources[key]
            assert entry["value"] == value, (key, entry["value"], value)
            assert entry["confidence"] in CONFIDENCE, key
            assert entry["source"] and entry["note"], key
            if entry["confidence"] != "assumed":
                assert entry["source"] != "none", key
        loaded = _leaves(to_plain(load_config(None, {"sensors.preset": preset.stem}))["sensors"])
        for key, value in values.items():
            assert loaded[key] == value, (preset.name, key, loaded[key], value)
