"""Property-based tests of the three loaders (Hypothesis, derandomized: the same cases on
every run). Any YAML document -- valid ones with random keys set to random values, random
text -- either loads or raises :class:`ConfigError`: never another exception, never a value
that slips through unchecked. 2,400 generated cases in all."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from warnsim.config import (
    Config,
    ConfigError,
    SensorParams,
    field_docs,
    load_config,
    to_plain,
)
from warnsim.experiment import load_experiment
from warnsim.methods import METHODS
from warnsim.scenario import Scenario, load_scenario
from warnsim.sweep import check_experiment

pytestmark = pytest.mark.slow  # left out of `make test-fast`

ROOT = Path(__file__).resolve().parents[1]
def property_test(n: int) -> settings:
    """Seeded (derandomized) settings with ``n`` cases; no example database on disk."""
    return settings(max_examples=n, derandomize=True, database=None, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow,
                                           HealthCheck.function_scoped_fixture])

# YAML-like values: scalars of every kind YAML reads (including NaN, infinities, huge ints),
# and lists and mappings of them
SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(min_value=-10**20, max_value=10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, -1, 0.5, 1e8, -1e8, 1e300, "1e8", "", "none", "safe", "blind",
                     "brake", "normal", "UNCHANGED", "BRAKE", "DELAY(BLIND->SAFE)", "oracle",
                     "cut_in", "ego", "car"]),
    st.text(max_size=8))
VALUES = st.recursive(SCALARS, lambda inner: st.one_of(
    st.lists(inner, max_size=4),
    st.dictionaries(st.one_of(st.text(max_size=6), st.integers(-3, 3), st.none()), inner,
                    max_size=4)), max_leaves=12)


def _set(doc: dict[str, Any], path: list[Any], value: Any) -> None:
    """Set ``path`` in ``doc``, making (or replacing) containers on the way; in a list, a
    key picks the element ``len(str(key)) % len(list)`` (deterministic)."""
    node: Any = doc
    for depth, key in enumerate(path):
        last = depth == len(path) - 1
        if isinstance(node, list):
            if not node:
                return
            i = len(str(key)) % len(node)
            if last:
                node[i] = value
                return
            if not isinstance(node[i], (dict, list)):
                node[i] = {}
            node = node[i]
        else:
            if last:
                node[key] = value
                return
            if not isinstance(node.get(key), (dict, list)):
                node[key] = {}
            node = node[key]


def _drop(doc: dict[str, Any], path: list[Any]) -> None:
    node: Any = doc
    for key in path[:-1]:
        node = node.get(key) if isinstance(node, dict) else None
        if node is None:
            return
    if isinstance(node, dict):
        node.pop(path[-1], None)


def mutations(paths: list[str]) -> st.SearchStrategy:
    """A list of edits: set a known or random dotted path to a random value, or drop it."""
    path = st.one_of(st.sampled_from(paths).map(lambda p: p.split(".")),
                     st.lists(st.text(max_size=5), min_size=1, max_size=3))
    return st.lists(st.tuples(st.booleans(), path, VALUES), min_size=1, max_size=4)


def _apply(doc: dict[str, Any], edits: list[tuple[bool, list[Any], Any]]) -> dict[str, Any]:
    doc = yaml.safe_load(yaml.safe_dump(doc))
    for drop, path, value in edits:
        (_drop(doc, path) if drop else _set(doc, path, value))
    return doc


def _write(path: Path, doc: Any) -> Path:
    path.write_text(yaml.safe_dump(doc, allow_unicode=True))
    return path


INF_OK = {f.name for cls in (SensorParams,) for f in dataclasses.fields(cls)
          if f.metadata.get("inf")}
"""Fields that may be ``.inf`` (a sensor's unlimited ``range_max``); NaN never."""


def _finite(obj: Any, key: str | None = None) -> bool:
    """Every number in a loaded object is finite (nothing unchecked slipped through), but
    for +inf in a field of :data:`INF_OK`."""
    plain = to_plain(obj) if not isinstance(obj, (dict, list, float, int)) else obj
    if isinstance(plain, dict):
        return all(_finite(v, k) for k, v in plain.items())
    if isinstance(plain, (list, tuple)):
        return all(_finite(v) for v in plain)
    if isinstance(plain, float):
        return math.isfinite(plain) or (key in INF_OK and plain == math.inf)
    return True


# --------------------------------------------------------------------------- configuration

CONFIG_PATHS = [p for p, _, _ in field_docs()] + [
    "transition.BLIND.alarm", "transition.SAFE.voice", "transition.BRAKE", "transition.DELAY",
    "transition.BLIND.alarm.DELAY(BLIND->SAFE)", "driver.T_D.dist", "driver.T_D.std",
    "driver.T_D.low", "estimator.initial_belief.blind", "planner", "driver"]
DEFAULT_CONFIG = to_plain(Config())


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("property")
    for name in ("hard_brake", "cut_in"):
        target = d / name
        target.mkdir()
        for f in (ROOT / "sumo_scenarios" / name).iterdir():
            (target / f.name).write_bytes(f.read_bytes())
    return d


def _config_or_one_line(path: Path) -> Config | None:
    """Load ``path``: a finite ``Config`` that round-trips through its own YAML, or a
    ``ConfigError`` of one line that starts with the file's name; anything else (another
    exception, a multi-line message, a NaN that slipped through) fails the property."""
    try:
        cfg = load_config(path)
    except ConfigError as exc:
        msg = str(exc)
        assert msg.startswith(str(path)) and "\n" not in msg, msg
        return None
    assert isinstance(cfg, Config) and _finite(cfg)
    assert load_config(_write(path.with_name("again.yaml"), to_plain(cfg))) == cfg
    return cfg


@property_test(900)
@given(edits=mutations(CONFIG_PATHS))
def test_a_mutated_configuration_loads_or_is_a_config_error(workdir: Path, edits) -> None:
    _config_or_one_line(_write(workdir / "cfg.yaml", _apply(DEFAULT_CONFIG, edits)))


@property_test(300)
@given(doc=VALUES)
def test_any_yaml_document_as_a_configuration(workdir: Path, doc: Any) -> None:
    cfg = _config_or_one_line(_write(workdir / "cfg.yaml", doc))
    if doc is not None and not isinstance(doc, dict):  # a list or a scalar is no mapping
        assert cfg is None, (doc, cfg)


@property_test(200)
@given(text=st.text(max_size=40))
def test_any_text_as_a_configuration(workdir: Path, text: str) -> None:
    path = workdir / "cfg.yaml"
    path.write_text(text)
    cfg = _config_or_one_line(path)
    if cfg is not None:  # a text that loads is no configuration at all: the defaults
        assert cfg == Config(), text


# --------------------------------------------------------------------------- scenarios

SCENARIO_PATHS = [
    "name", "sumocfg", "step_length", "duration", "lane_width", "vehicle_types",
    "vehicle_types.car.length", "vehicle_types.ego", "ego", "ego.speed", "ego.lane",
    "ego.position", "ego.vtype", "dangerous.speed", "dangerous.lane", "dangerous.d_gap",
    "dangerous.vtype", "dangerous.manoeuvre", "dangerous.manoeuvre.type",
    "dangerous.manoeuvre.start", "dangerous.manoeuvre.decel", "dangerous.manoeuvre.duration",
    "dangerous.manoeuvre.target_speed", "background", "background.0.offset",
    "background.0.lane", "background.1.id", "background.0.desired_speed", "base_dir",
    "dangerous.manoeuvres", "dangerous.manoeuvre.trigger", "dangerous.manoeuvre.trigger.to",
    "dangerous.manoeuvre.trigger.gap_below", "dangerous.manoeuvre.to_lane", "scripted",
    "scripted.0", "scripted.0.manoeuvres", "scripted.0.offset"]


@property_test(600)
@given(which=st.sampled_from(["hard_brake", "cut_in"]), edits=mutations(SCENARIO_PATHS))
def test_a_mutated_scenario_loads_or_is_a_config_error(workdir: Path, which: str,
                                                       edits) -> None:
    base = yaml.safe_load((ROOT / "sumo_scenarios" / which / "scenario.yaml").read_text())
    path = _write(workdir / which / "mutated.yaml", _apply(base, edits))
    try:
        sc = load_scenario(path)
    except ConfigError as exc:
        assert str(exc).startswith(str(path)) and "\n" not in str(exc), str(exc)
        return
    assert isinstance(sc, Scenario) and _finite(sc)


# --------------------------------------------------------------------------- experiments

EXPERIMENT_PATHS = ["name", "seed", "seeds", "seed_list", "scenarios", "scenarios.0", "gaps",
                    "gaps.0", "methods", "methods.1", "config", "set", "set.planner.horizon",
                    "set.scenario.ego.lane", "grid", "grid.driver.T_D", "grid.planner.dt",
                    "grid_drivers", "method_set", "method_set.pomdp",
                    "method_set.pomdp.planner.horizon", "description"]


@property_test(400)
@given(edits=mutations(EXPERIMENT_PATHS))
def test_a_mutated_experiment_loads_and_checks_or_is_a_config_error(workdir: Path,
                                                                    edits) -> None:
    base = yaml.safe_load((ROOT / "runners" / "smoke.yaml").read_text())
    base["scenarios"] = [str(workdir / "hard_brake" / "scenario.yaml"),
                         str(workdir / "cut_in" / "scenario.yaml")]
    path = _write(workdir / "exp.yaml", _apply(base, edits))
    try:
        exp = load_experiment(path, known_methods=METHODS)
        check_experiment(exp)
    except ConfigError as exc:
        assert "\n" not in str(exc)
        return
    assert exp.episodes()
