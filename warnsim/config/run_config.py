"""The whole configuration of a run (:class:`Config`), and how one is built from a file,
presets and dotted-path overrides."""

from __future__ import annotations

import dataclasses
import functools
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

from warnsim.config.loader import (
    ConfigError,
    Origins,
    Where,
    apply_overrides,
    build_checked,
    build_dataclass,
    deep_copy,
    deep_merge,
    override_error,
    read_yaml,
    to_plain,
    type_name,
)
from warnsim.config.loader import setting as _f
from warnsim.config.presets import (
    DEFAULT_SENSOR_PRESET,
    check_choice,
    default_sensors,
    preset_doc,
    preset_name,
    sensor_preset_doc,
)
from warnsim.config.sections import (
    AebParams,
    BaselineParams,
    CausalParams,
    DriverParams,
    DriverPreset,
    EstimatorParams,
    IdmParams,
    PlannerParams,
    RewardParams,
    TakeoverParams,
    VehicleLimits,
)
from warnsim.config.sensing import DriverMonitoringParams, SensorPreset, SensorsParams
from warnsim.config.values import TransitionTable, Truth, load_default_transition


@dataclass(frozen=True)
class Config:
    """The whole configuration of a run."""

    vehicle: VehicleLimits = _f(VehicleLimits(), "ego vehicle limits")
    idm: IdmParams = _f(IdmParams(), "IDM of SAFE and BLIND")
    driver: DriverParams = _f(DriverParams(), "the human driver")
    transition: TransitionTable = field(default_factory=load_default_transition,
                                        metadata={"doc": "behaviour transition T(mode, w)"})
    reward: RewardParams = _f(RewardParams(), "rewards")
    estimator: EstimatorParams = _f(EstimatorParams(), "Bayesian filter")
    planner: PlannerParams = _f(PlannerParams(), "warning searcher")
    causal: CausalParams = _f(CausalParams(), "the causal predictor")
    takeover: TakeoverParams = _f(TakeoverParams(), "what a take-over does")
    aeb: AebParams = _f(AebParams(), "the independent AEB layer: brakes whatever the method "
                                     "decided")
    baselines: BaselineParams = _f(BaselineParams(), "TTC and rule-based baselines")
    sensors: SensorsParams = field(default_factory=lambda: default_sensors(), metadata={
        "doc": "what the car can know: the perceived scene of the methods"})
    driver_monitoring: DriverMonitoringParams = _f(
        DriverMonitoringParams(), "the driver-monitoring camera (eyes on road), a second "
        "likelihood of the estimator")
    truth: Truth = _f(Truth(), "the simulated drivers where they differ from the models' "
                      "belief: a partial driver / idm / transition document (truth.driver."
                      "preset first sets all three); empty: the drivers are as believed")

    def __post_init__(self) -> None:
        if self.truth.doc:
            object.__setattr__(self, "_truth_config", self._build_truth())
        ttc = self.baselines.ttc
        if not ttc.text >= ttc.voice >= ttc.alarm >= ttc.takeover:
            raise ConfigError("config", "baselines.ttc",
                              "thresholds must not rise with severity: text >= voice >= alarm "
                              ">= takeover")
        al = self.baselines.rule_alpha
        if not al.text <= al.voice <= al.alarm <= al.takeover:
            raise ConfigError("config", "baselines.rule_alpha",
                              "alphas must not fall with severity: text <= voice <= alarm <= "
                              "takeover")

    def _build_truth(self) -> Config:
        driver, idm, transition = _truth_sections(self.driver, self.idm, self.transition,
                                                  self.truth)
        return dataclasses.replace(self, driver=driver, idm=idm, transition=transition,
                                   truth=Truth())

    @property
    def truth_config(self) -> Config:
        """The configuration of the simulated drivers: this one with ``truth`` laid over its
        driver sections (itself when ``truth`` is empty)."""
        return getattr(self, "_truth_config", self)

    @functools.cached_property
    def model_transition(self) -> TransitionTable:
        """The transition table the estimator and the planners use: ``transition`` with
        ``driver.non_responder_share`` of every text, voice and alarm outcome sent back to
        the row's ``none`` outcome (a per-warning mixture of the population)."""
        return self.transition.with_non_responders(self.driver.non_responder_share)


@functools.lru_cache(maxsize=64)
def _truth_sections(driver: DriverParams, idm: IdmParams, transition: TransitionTable,
                    truth: Truth) -> tuple[DriverParams, IdmParams, TransitionTable]:
    """The simulated drivers' ``driver``, ``idm`` and ``transition``: the models' sections,
    replaced by ``truth.driver.preset``'s if it names one, with ``truth``'s values laid over
    them (cached: a run resolves its configuration once per episode)."""
    doc = {"driver": to_plain(driver), "idm": to_plain(idm), "transition": to_plain(transition)}
    over = truth.to_yaml()
    name = (over.get("driver") or {}).get("preset")
    if name is not None:
        doc.update(preset_doc(check_choice(name, DriverPreset,
                                            Where("config", "truth.driver.preset"))))
    doc = deep_merge(doc, over)
    return (build_dataclass(DriverParams, doc["driver"], Where("config", "truth.driver")),
            build_dataclass(IdmParams, doc["idm"], Where("config", "truth.idm")),
            TransitionTable.from_yaml(doc["transition"], Where("config", "truth.transition")))


def build_config(data: Any, source: str = "config",
                 overrides: Mapping[str, Any] | None = None,
                 origins: Origins | None = None) -> Config:
    """A :class:`Config` from plain data (as read from YAML), with optional overrides."""
    overrides = dict(overrides or {})
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise ConfigError(source, "", f"top level must be a mapping, got {type_name(data)}")
    try:
        name = preset_name(data, overrides)
        presets: dict[str, Any] = {}
        if name is not None:
            where = Where(source, "driver.preset")
            presets = preset_doc(check_choice(name, DriverPreset, where))
            data = deep_merge(presets, data)
        name = preset_name(data, overrides, "sensors")
        if name is None:
            name = DEFAULT_SENSOR_PRESET.value
        if "sensors" in data and data["sensors"] is None:  # an empty section: the defaults
            data = {**data, "sensors": {}}
        where = Where(source, "sensors.preset")
        sensors = sensor_preset_doc(check_choice(name, SensorPreset, where))
        data = deep_merge({"sensors": sensors}, data)
        merged = apply_overrides(_with_custom_defaults(data, overrides),
                                 _over_presets(overrides, {**presets, "sensors": sensors}))
    except ConfigError as exc:
        raise override_error(exc, overrides, origins) from None
    return build_checked(Config, merged, source, overrides, origins)


def _over_presets(overrides: dict[str, Any], presets: Mapping[str, Any]) -> dict[str, Any]:
    """``overrides`` where one that sets a whole section of a preset (``sensors``,
    ``sensors.radar``, ...; ``driver``, ``idm`` or ``transition`` when a driver preset is
    named) to a mapping is laid over the preset's values of that section: the keys it
    leaves out keep the preset's, not the dataclasses' defaults. A value inside a driver
    section (a population, a warning's distribution) is set whole, as before."""
    out = dict(overrides)
    for key, value in overrides.items():
        parts = key.split(".")
        if parts[0] not in presets or not isinstance(value, Mapping):
            continue
        if parts[0] != "sensors" and len(parts) > 1:  # inside a section: a value, set whole
            continue
        base: Any = presets[parts[0]]
        for part in parts[1:]:
            base = base.get(part) if isinstance(base, Mapping) else None
        if isinstance(base, Mapping):
            out[key] = deep_merge(base, value, key)
    return out


def _with_custom_defaults(data: Mapping[str, Any], overrides: Mapping[str, Any]
                          ) -> dict[str, Any]:
    """Where an override reaches inside a value type (the transition table, a population)
    that ``data`` does not give, start from that value's default, so that
    ``transition.SAFE.alarm=...`` changes one entry of the default table."""
    out = deep_copy(data)
    for key in overrides:
        cls: Any = Config
        node: dict[str, Any] = out
        parts = key.split(".")
        for i, part in enumerate(parts[:-1]):
            if not (dataclasses.is_dataclass(cls) and not hasattr(cls, "from_yaml")):
                break
            fields = {f.name: f for f in dataclasses.fields(cls)}
            if part not in fields:
                break
            tp = typing.get_type_hints(cls)[part]
            if hasattr(tp, "from_yaml"):
                if part not in node and i < len(parts) - 1:
                    node[part] = to_plain(_default_of(cls, part))
                break
            nxt = node.setdefault(part, {})
            if not isinstance(nxt, dict):
                break
            node, cls = nxt, tp
    return out


def _default_of(cls: Any, name: str) -> Any:
    f = {f.name: f for f in dataclasses.fields(cls)}[name]
    if f.default is not dataclasses.MISSING:
        return f.default
    return cast("Callable[[], Any]", f.default_factory)()  # a field has one or the other


def load_config(path: str | Path | None = None,
                overrides: Mapping[str, Any] | None = None,
                origins: Origins | None = None) -> Config:
    """Load a configuration file (``None``: the defaults) and apply dotted-path overrides."""
    if path is None:
        return build_config({}, "defaults", overrides, origins)
    return build_config(read_yaml(path), str(path), overrides, origins)


def field_docs(cls: Any = Config, prefix: str = "", default: Any = None
               ) -> list[tuple[str, Any, str]]:
    """(dotted path, default, doc) of every field, for documentation and ``warnsim config``;
    a section's defaults are those of ``Config()`` (``sensors``: the production preset's)."""
    out: list[tuple[str, Any, str]] = []
    default = cls() if default is None else default
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        path = f"{prefix}{f.name}"
        tp = hints[f.name]
        if dataclasses.is_dataclass(tp) and not hasattr(tp, "from_yaml"):
            out += field_docs(tp, path + ".", getattr(default, f.name))
        else:
            out.append((path, to_plain(getattr(default, f.name)), f.metadata.get("doc", "")))
    return out
