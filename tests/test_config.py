"""Strict configuration: every kind of bad input gives one clear ConfigError."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import yaml

from warnsim.config import (
    Config,
    ConfigError,
    InitialMode,
    Population,
    build_config,
    dump_yaml,
    field_docs,
    load_config,
    parse_override,
)


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "cfg.yaml"
    p.write_text(text)
    return p


def error_of(tmp_path: Path, text: str, overrides: dict | None = None) -> str:
    with pytest.raises(ConfigError) as info:
        load_config(write(tmp_path, text), overrides)
    return str(info.value)


def test_defaults_are_the_documented_ones() -> None:
    c = load_config()
    assert c.planner.dt == 0.5 and c.planner.horizon == 10 and c.planner.Th_safety == 0.2
    assert c.reward.w_v == 0.5 and c.reward.w_acc == 0.1
    assert c.reward.warning_cost.takeover == -1e8 and c.planner.collision_penalty == 1e12
    assert c.driver.initial_mode is InitialMode.blind
    assert Population.fixed(1.0) == c.driver.T_D
    docs = dict((p, d) for p, _, d in field_docs())
    assert "Summala" in docs["driver.T_D"] and "MovSim" in docs["idm.b"]


def test_unknown_key_names_file_path_and_allowed(tmp_path: Path) -> None:
    msg = error_of(tmp_path, "planner:\n  horizn: 6\n")
    assert msg.startswith(f"{tmp_path / 'cfg.yaml'}: planner.horizn: unknown key; allowed: dt,")
    msg = error_of(tmp_path, "plannr: {}\n")
    assert "plannr: unknown key; allowed: vehicle, idm, driver" in msg


def test_wrong_types(tmp_path: Path) -> None:
    assert "planner.horizon: must be an integer, got float 6.5" in error_of(
        tmp_path, "planner: {horizon: 6.5}")
    assert "planner.horizon: must be an integer, got bool" in error_of(
        tmp_path, "planner: {horizon: true}")
    assert "idm.T: must be a number, got str" in error_of(tmp_path, "idm: {T: fast}")
    assert "planner: must be a mapping, got list" in error_of(tmp_path, "planner: [1, 2]")
    assert "driver.initial_mode: must be one of blind, safe, got 'asleep'" in error_of(
        tmp_path, "driver: {initial_mode: asleep}")


def test_out_of_range_values(tmp_path: Path) -> None:
    assert "driver.likelihood_sigma: must be in (0, inf), got -0.3" in error_of(
        tmp_path, "driver: {likelihood_sigma: -0.3}")
    assert "planner.Th_safety: must be in [0, 1], got 1.5" in error_of(
        tmp_path, "planner: {Th_safety: 1.5}")
    assert "driver.T_D: must be a finite number >= 0" in error_of(
        tmp_path, "driver: {T_D: -1}")
    assert "driver.T_R.std: must be a finite number >= 0" in error_of(
        tmp_path, "driver: {T_R: {dist: normal, mean: 1, std: -1, low: 0, high: 2}}")
    assert "driver.a_decelerate: must be in (-inf, 0)" in error_of(
        tmp_path, "driver: {a_decelerate: 3}")
    assert "planner.dt: must be finite" in error_of(tmp_path, "planner: {dt: .inf}")


def test_probability_rows_must_sum_to_one(tmp_path: Path) -> None:
    msg = error_of(tmp_path, "estimator: {initial_belief: {blind: 0.5, safe: 0.6}}")
    assert "estimator.initial_belief: probabilities must sum to 1" in msg
    ok = load_config(write(tmp_path, "estimator: {initial_belief: {blind: 0.3, safe: 0.7}}"))
    assert ok.estimator.initial_belief.safe == 0.7


def test_population_forms(tmp_path: Path) -> None:
    c = load_config(write(tmp_path, "driver:\n  T_D: {dist: lognormal, median: 1.1, sigma: 0.3, "
                                    "low: 0.4, high: 2.5}\n"))
    assert c.driver.T_D.nominal == 1.1
    assert "driver.T_D.mean: unknown key for dist 'uniform'" in error_of(
        tmp_path, "driver: {T_D: {dist: uniform, low: 0.5, high: 1, mean: 2}}")
    assert "driver.T_D.high: required" in error_of(
        tmp_path, "driver: {T_D: {dist: uniform, low: 0.5}}")
    assert "driver.T_D.dist: must be one of" in error_of(tmp_path, "driver: {T_D: {dist: beta}}")


def test_cross_field_checks_name_the_section(tmp_path: Path) -> None:
    msg = error_of(tmp_path, "baselines: {ttc: {text: 1.0}}")
    assert "baselines.ttc: thresholds must not rise with severity" in msg
    assert msg.startswith(str(tmp_path / "cfg.yaml"))


def test_malformed_yaml_and_missing_file(tmp_path: Path) -> None:
    msg = error_of(tmp_path, "planner: {horizon: 6\n")
    assert "malformed YAML at line" in msg and "cfg.yaml" in msg
    with pytest.raises(ConfigError, match=r"nope\.yaml: file not found"):
        load_config(tmp_path / "nope.yaml")
    assert "top level must be a mapping" in error_of(tmp_path, "- 1\n- 2\n")


def test_overrides_by_dotted_path_go_through_the_same_checks(tmp_path: Path) -> None:
    c = load_config(None, dict([parse_override("planner.takeover_cost=-1e4")]))
    assert c.planner.takeover_cost == -1e4  # YAML 1.2 reads this as a number; so do we
    c = load_config(None, dict([parse_override("driver.initial_mode=safe"),
                                parse_override("planner.horizon=6")]))
    assert c.driver.initial_mode is InitialMode.safe and c.planner.horizon == 6
    c = load_config(write(tmp_path, "planner: {horizon: 4}"), {"planner.discount": 0.9})
    assert (c.planner.horizon, c.planner.discount) == (4, 0.9)
    with pytest.raises(ConfigError, match=r"^--set planner.horizn=6: planner.horizn: unknown key"):
        load_config(None, dict([parse_override("planner.horizn=6")]))
    with pytest.raises(ConfigError, match=r"^--set planner.horizon='six': planner.horizon: must "
                                          r"be an integer"):
        load_config(None, dict([parse_override("planner.horizon=six")]))
    with pytest.raises(ConfigError, match=r"^--set planner.horizon.x=1: planner.horizon: must be"):
        load_config(None, {"planner.horizon.x": 1})
    with pytest.raises(ConfigError, match=r"planner.horizon: is a value, not a section"):
        load_config(write(tmp_path, "planner: {horizon: 4}"), {"planner.horizon.x": 1})
    with pytest.raises(ConfigError, match="must be KEY=VALUE"):
        parse_override("planner.horizon")
    # an override inside the default transition table changes that entry alone
    c = load_config(None, {"transition.SAFE.alarm": {"SAFE": 0.9, "DELAY(SAFE->BRAKE)": 0.1}})
    assert c.transition.distribution("SAFE", "alarm") == {"UNCHANGED": 0.9,
                                                          "DELAY(SAFE->BRAKE)": 0.1}
    assert c.transition.distribution("BLIND", "alarm") == Config().transition.distribution(
        "BLIND", "alarm")
    with pytest.raises(ConfigError, match=r"^--set transition.SAFE.alarm=.*sum to 1"):
        load_config(None, {"transition.SAFE.alarm": {"SAFE": 0.5}})
    # an override that fixes the file's error is honoured; one that breaks it is named
    c = load_config(write(tmp_path, "driver: {T_D: 0.5}"), {"driver.T_D": 1.5})
    assert c.driver.T_D.nominal == 1.5


def test_dump_and_load_round_trip(tmp_path: Path) -> None:
    assert build_config(yaml.safe_load(dump_yaml(Config()))) == Config()
    custom = load_config(write(tmp_path, """
driver:
  initial_mode: safe
  T_D: {dist: normal, mean: 1.2, std: 0.3, low: 0.5, high: 2.0}
  T_R: 0.8
planner: {horizon: 6, predictor: constant_velocity}
reward: {v_desire: 11.0, warning_cost: {voice: -25}}
transition:
  BLIND:
    text: {BLIND: 0.5, "DELAY(BLIND -> SAFE)": 0.5}
    voice: {BLIND: 0.2, DELAY(BLIND->SAFE): 0.8}
    alarm: {DELAY(BLIND->BRAKE): 1.0}
  SAFE:
    text: {SAFE: 1.0}
    voice: {SAFE: 1.0}
    alarm: {DELAY(SAFE->BRAKE): 1.0}
"""))
    again = load_config(write(tmp_path, dump_yaml(custom)))
    assert again == custom
    assert again != Config()
    assert dump_yaml(again) == dump_yaml(custom)


def test_the_defaults_are_what_a_car_could_have(tmp_path: Path) -> None:
    """Issue 22: the causal predictor and the production sensors, in `warnsim config`, in
    ``Config()`` and in the documented defaults; the paper's assumptions are one --set away."""
    from warnsim.cli import main
    from warnsim.config import PredictorKind, SensorPreset, SensorsParams

    c = load_config()
    assert c == Config()
    assert c.planner.predictor is PredictorKind.causal
    assert c.sensors.preset is SensorPreset.production
    assert c.sensors == load_config(None, {"sensors.preset": "production"}).sensors
    assert c.sensors != SensorsParams()  # not the ideal values under a production label
    docs = {p: d for p, d, _ in field_docs()}
    assert docs["planner.predictor"] == "causal" and docs["sensors.preset"] == "production"
    assert docs["sensors.radar.range_max"] == c.sensors.radar.range_max == 160.0
    paper = load_config(None, {"planner.predictor": "oracle", "sensors.preset": "ideal"})
    assert paper.planner.predictor is PredictorKind.oracle and paper.sensors == SensorsParams()
    out = tmp_path / "config.txt"
    import contextlib

    with out.open("w") as fh, contextlib.redirect_stdout(fh):
        assert main(["config"]) == 0
    printed = yaml.safe_load(out.read_text())
    assert printed["planner"]["predictor"] == "causal"
    assert printed["sensors"]["preset"] == "production"
    assert "  predictor: causal\n" in out.read_text()
    assert "sensors:\n  preset: production\n" in out.read_text()


def test_sensor_presets_lie_under_a_files_own_values(tmp_path: Path) -> None:
    from warnsim.config import SENSOR_PRESET_DIR, SensorsParams, sensor_preset_doc
    from warnsim.sensors import Perception

    # ideal is the dataclasses' own values, and its Perception returns the true scene
    ideal = load_config(None, {"sensors.preset": "ideal"})
    assert ideal.sensors == SensorsParams() and ideal.sensors.preset.value == "ideal"
    assert ideal == load_config(write(tmp_path, "sensors: {preset: ideal}"))
    assert Perception(ideal.sensors, 1, 0.1).ideal
    # production (the default): the file's values, every one of them, under the file's own
    given = yaml.safe_load((SENSOR_PRESET_DIR / "production.yaml").read_text())["sensors"]
    prod = load_config(None, {"sensors.preset": "production"})
    for sensor, values in given.items():
        for key, value in values.items():
            assert getattr(getattr(prod.sensors, sensor), key) == value, (sensor, key)
    assert prod.sensors.preset.value == "production"
    assert not Perception(prod.sensors, 1, 0.1).ideal
    assert sensor_preset_doc("production")["preset"] == "production"
    own = load_config(write(tmp_path, "sensors: {preset: production, radar: {latency: 0.3}}"))
    assert own.sensors.radar.latency == 0.3
    assert own.sensors.camera == prod.sensors.camera
    # a file (or an override) that names no preset gets the default's: one value changed,
    # the production preset's others kept; an empty section is the defaults
    one = load_config(write(tmp_path, "sensors: {radar: {sigma_range: 0.5}}"))
    assert one.sensors.preset.value == "production" and one.sensors.radar.sigma_range == 0.5
    assert one.sensors.camera == prod.sensors.camera
    assert one.sensors.radar.fov == prod.sensors.radar.fov == 20.0
    assert load_config(None, {"sensors.radar.sigma_range": 0.5}) == one
    assert load_config(write(tmp_path, "sensors:\n")) == load_config(
        write(tmp_path, "sensors: {}")) == prod
    # an override of a whole section lays its keys over the preset's section, not over the
    # ideal values
    for over in ({"sensors.radar": {"sigma_range": 0.5}},
                 {"sensors": {"radar": {"sigma_range": 0.5}}}):
        assert load_config(None, over) == one, over
    whole = load_config(None, {"sensors": {"preset": "ideal", "radar": {"latency": 0.2}}})
    assert whole.sensors.radar.latency == 0.2 and whole.sensors.camera == SensorsParams().camera
    # an override's preset replaces the file's; the file's own values still win
    back = load_config(write(tmp_path, "sensors: {preset: production, radar: {fov: 30}}"),
                       {"sensors.preset": "ideal"})
    assert back.sensors.radar.fov == 30.0 and back.sensors.camera == SensorsParams().camera
    # unlimited range round-trips through YAML (.inf); NaN never loads
    assert build_config(yaml.safe_load(dump_yaml(prod))) == prod
    assert build_config(yaml.safe_load(dump_yaml(ideal))) == ideal
    assert "range_max: .inf" in dump_yaml(ideal)
    assert "sensors.radar.range_max: must be a number or .inf, got nan" in error_of(
        tmp_path, "sensors: {radar: {range_max: .nan}}")
    # the fields shown by `warnsim config` and the docs
    paths = {p for p, _, _ in field_docs()}
    assert {"sensors.preset", "sensors.radar.latency", "sensors.camera.occlusion",
            "sensors.tracker.coast"} <= paths


def test_a_whole_section_override_keeps_the_named_presets_other_values() -> None:
    """``--set driver={preset: literature, T_D: 1.2}`` is the literature driver with that
    reaction time, as the dotted overrides say it (its other values are the preset's, not
    the dataclass defaults); the same for a sensor section over the production preset."""
    from warnsim.config import load_config

    mapping = load_config(None, {"driver": {"preset": "literature", "T_D": 1.2}})
    dotted = load_config(None, {"driver.preset": "literature", "driver.T_D": 1.2})
    assert mapping == dotted
    assert mapping.driver.brake_decel is not None  # the preset's, kept
    radar = load_config(None, {"sensors.radar": {"latency": 0.2}})
    assert radar.sensors.radar == dataclasses.replace(load_config().sensors.radar, latency=0.2)
