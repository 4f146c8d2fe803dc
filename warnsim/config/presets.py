"""Presets: named sets of the driver's values (``warnsim/data/presets``) and of the
sensors' (``warnsim/data/sensors``), laid under a file's own values."""

from __future__ import annotations

import functools
from collections.abc import Mapping
from enum import Enum
from pathlib import Path
from typing import Any

from warnsim.config.loader import (
    DATA_DIR,
    ConfigError,
    Where,
    build_checked,
    deep_merge,
    read_yaml,
    to_plain,
)
from warnsim.config.sections import DriverParams, IdmParams
from warnsim.config.sensing import SensorPreset, SensorsParams
from warnsim.config.values import load_default_transition

PRESET_DIR = DATA_DIR / "presets"


@functools.cache
def _preset_file(directory: Path, name: str, sections: tuple[str, ...]) -> dict[str, Any]:
    """The sections of preset file ``DIRECTORY/NAME.yaml`` (none: the defaults): a partial
    configuration of ``sections`` alone, naming no preset itself."""
    path = directory / f"{name}.yaml"
    data = read_yaml(path) if path.is_file() else {}
    data = data or {}
    if not isinstance(data, Mapping) or set(data) - set(sections):
        raise ConfigError(str(path), "", f"a preset holds the sections {', '.join(sections)} "
                          "only")
    out: dict[str, Any] = {}
    for key, section in data.items():
        section = section or {}  # an empty section: the defaults
        if not isinstance(section, Mapping):
            raise ConfigError(str(path), key, "must be a mapping")
        if "preset" in section:
            raise ConfigError(str(path), f"{key}.preset", "a preset file does not name a "
                              "preset")
        out[key] = dict(section)
    return out


def preset_doc(name: str) -> dict[str, Any]:
    """The full ``driver`` / ``idm`` / ``transition`` sections of preset ``name``: the
    defaults with the preset file's values laid over them."""
    base = {"driver": to_plain(DriverParams()), "idm": to_plain(IdmParams()),
            "transition": to_plain(load_default_transition())}  # TRUTH_SECTIONS
    doc = deep_merge(base, _preset_file(PRESET_DIR, name, ("driver", "idm", "transition")))
    doc["driver"]["preset"] = name
    return doc


def preset_name(data: Mapping[str, Any], overrides: Mapping[str, Any],
                 section: str = "driver") -> Any:
    """The ``SECTION.preset`` (``driver.preset``, ``sensors.preset``) that ``overrides`` or
    ``data`` asks for (``None``: none)."""
    for key, value in reversed(list(overrides.items())):
        if key == f"{section}.preset":
            return value
        if key == section and isinstance(value, Mapping) and "preset" in value:
            return value["preset"]
    sec = data.get(section)
    if isinstance(sec, Mapping):
        return sec.get("preset")
    return None


SENSOR_PRESET_DIR = DATA_DIR / "sensors"


def sensor_preset_doc(name: str) -> dict[str, Any]:
    """The full ``sensors`` section of sensor preset ``name``: the defaults (``ideal``) with
    the preset file's values laid over them."""
    doc = deep_merge(to_plain(SensorsParams()),
                     _preset_file(SENSOR_PRESET_DIR, name, ("sensors",)).get("sensors", {}))
    doc["preset"] = name
    return doc


DEFAULT_SENSOR_PRESET = SensorPreset.production
"""The sensor preset of a configuration that names none (``Config().sensors``): the
sensors a car could have."""


@functools.cache
def default_sensors() -> SensorsParams:
    """The ``sensors`` of a configuration that names no preset: :data:`DEFAULT_SENSOR_PRESET`."""
    name = DEFAULT_SENSOR_PRESET.value
    return build_checked(SensorsParams, sensor_preset_doc(name),
                         str(SENSOR_PRESET_DIR / f"{name}.yaml"), {})


def check_choice(name: Any, choices: type[Enum], where: Where) -> str:
    """``name`` if it is one of the values of the enum ``choices`` (a preset's name), else
    one error naming them."""
    allowed = [p.value for p in choices]
    if not isinstance(name, str) or name not in allowed:
        raise where.error(f"must be one of {', '.join(allowed)}, got {name!r}")
    return name
