"""Scenarios are data: a ``scenario.yaml`` beside its SUMO network and configuration, or a
case of a protocol family file (``family.yaml#case``). :func:`load_scenario` reads either
into the schema of :mod:`warnsim.scenario_spec` (whose names this module also offers), with
the same strict loader as the run configuration, so a missing or wrong field is one
:class:`~warnsim.config.ConfigError` naming the file and the field; then checks the geometry
against the road and asks SUMO for a dry run of the traffic (:mod:`warnsim.sumo_check`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from warnsim.config import (
    ConfigError,
    Origins,
    Where,
    _build_dataclass,
    _deepcopy,
    _tname,
    apply_overrides,
    override_error,
    read_yaml,
)
from warnsim.network import read_road
from warnsim.scenario_spec import (
    CASE_KINDS,
    CASE_SEP,
    MAX_SPEED,
    Background,
    BackgroundSpec,
    Criteria,
    DangerousSpec,
    FlowSpec,
    Manoeuvre,
    Placement,
    ProtocolCase,
    Scenario,
    Script,
    ScriptedSpec,
    ScriptedVehicles,
    Trigger,
    VehicleType,
    check_geometry,
    placements,
)

_FAMILY_KEYS = ("family", "source", "description", "base", "cases")
_CASE_KEYS = ("kind", "description", "source", "set", "pass")


def is_family(data: Any) -> bool:
    return isinstance(data, Mapping) and "cases" in data


def split_case(path: str | Path) -> tuple[Path, str | None]:
    """``dir/family.yaml#case`` -> (path, case); a plain path -> (path, None)."""
    text = str(path)
    if CASE_SEP in Path(text).name:
        head, _, case = text.rpartition(CASE_SEP)
        return Path(head), case
    return Path(text), None


def family_cases(path: str | Path) -> list[str]:
    """The case names of a protocol family file (empty for a plain scenario file)."""
    data = read_yaml(path)
    if not is_family(data):
        return []
    _check_family(Path(path), data)
    return [str(c) for c in data["cases"]]


def _check_family(p: Path, data: Mapping[str, Any]) -> None:
    src = str(p)
    for key in data:
        if key not in _FAMILY_KEYS:
            raise ConfigError(src, str(key), f"unknown key of a protocol family; allowed: "
                              f"{', '.join(_FAMILY_KEYS)}")
    for key in ("family", "source", "base", "cases"):
        if key not in data:
            raise ConfigError(src, key, "required field of a protocol family is missing")
    if not isinstance(data["family"], str) or not data["family"]:
        raise ConfigError(src, "family", f"must be a name, got {data['family']!r}")
    if not isinstance(data["base"], Mapping):
        raise ConfigError(src, "base", f"must be a scenario mapping, got {_tname(data['base'])}")
    if "name" in data["base"]:
        raise ConfigError(src, "base.name", "a case's name is FAMILY.CASE: no name here")
    cases = data["cases"]
    if not isinstance(cases, Mapping) or not cases:
        raise ConfigError(src, "cases", "must be a non-empty mapping of case names")
    for name, case in cases.items():
        where = f"cases.{name}"
        if not isinstance(name, str) or not name or CASE_SEP in name or "." in name:
            raise ConfigError(src, where, "a case name is a non-empty word without '.' or '#'")
        if not isinstance(case, Mapping):
            raise ConfigError(src, where, f"must be a mapping, got {_tname(case)}")
        for key in case:
            if key not in _CASE_KEYS:
                raise ConfigError(src, f"{where}.{key}", f"unknown key; allowed: "
                                  f"{', '.join(_CASE_KEYS)}")
        if case.get("kind") not in CASE_KINDS:
            raise ConfigError(src, f"{where}.kind", f"must be one of {', '.join(CASE_KINDS)}, "
                              f"got {case.get('kind')!r}")
        sets = case.get("set") or {}
        if not isinstance(sets, Mapping):
            raise ConfigError(src, f"{where}.set", "must be a mapping of dotted scenario paths")
        for key in sets:
            if not isinstance(key, str) or not key or any(not k for k in key.split(".")):
                raise ConfigError(src, f"{where}.set.{key}", "must be a dotted path like "
                                  "ego.speed")
        for key in ("description", "source"):
            if key in case and not isinstance(case[key], str):
                raise ConfigError(src, f"{where}.{key}", "must be a string")


def _family_case(p: Path, data: Mapping[str, Any], case: str | None
                 ) -> tuple[dict[str, Any], dict[str, Any], dict[str, tuple[str, str]],
                            ProtocolCase]:
    """(scenario data, the case's overrides, their origins, the case) of one family case."""
    _check_family(p, data)
    cases = data["cases"]
    if case is None or case not in cases:
        raise ConfigError(str(p), "cases", f"name a case as {p.name}#CASE; cases: "
                          f"{', '.join(map(str, cases))}" if case is None else
                          f"no case {case!r}; cases: {', '.join(map(str, cases))}")
    c = cases[case]
    sets = dict(c.get("set") or {})
    criteria = _build_dataclass(Criteria, c.get("pass"), Where(str(p), f"cases.{case}.pass"))
    protocol = ProtocolCase(str(data["family"]), case, str(c["kind"]),
                            str(c.get("description", data.get("description", ""))),
                            str(c.get("source", data["source"])), criteria)
    scenario = {**_deepcopy(data["base"]), "name": f"{data['family']}.{case}"}
    origins = {k: (str(p), f"cases.{case}.set.") for k in sets}
    return scenario, sets, origins, protocol


def _new_spelling(overrides: Mapping[str, Any], origins: Mapping[str, tuple[str, str]]
                  ) -> tuple[dict[str, Any], dict[str, tuple[str, str]]]:
    """The overrides and their origins, with each key of the older single ``manoeuvre`` also
    under the key of the manoeuvre it becomes (``dangerous.manoeuvre.start`` as
    ``dangerous.manoeuvres.0.start``), so that an error of the built script is named after
    the override that gave it."""
    over, orig = dict(overrides), dict(origins)
    for key, value in overrides.items():
        parts = key.split(".")
        if "manoeuvre" not in parts:
            continue
        i = parts.index("manoeuvre")
        alias = ".".join([*parts[:i], "manoeuvres", *(["0", *parts[i + 1:]]
                                                      if i + 1 < len(parts) else [])])
        over.setdefault(alias, value)
        orig.setdefault(alias, origins.get(key, (f"--set scenario.{key}={value!r}", "")))
    return over, orig


def load_scenario(path: str | Path, overrides: Mapping[str, Any] | None = None,
                  origins: Origins | None = None) -> Scenario:
    """Load and check a scenario YAML, or one case of a protocol family (``family.yaml#case``):
    schema, its SUMO files and its geometry (see :func:`check_geometry`). An error in an
    overridden key names the override (``origins``, keys without the ``scenario.`` prefix,
    else ``--set scenario.KEY=VALUE``; a case's own ``set`` names the family file)."""
    p, case = split_case(path)
    data = read_yaml(p)
    if not isinstance(data, Mapping):
        raise ConfigError(str(p), "", f"top level must be a mapping, got {_tname(data)}")
    protocol = None
    case_over: dict[str, Any] = {}
    case_origins: dict[str, tuple[str, str]] = {}
    if is_family(data):
        data, case_over, case_origins, protocol = _family_case(p, data, case)
    elif case is not None:
        raise ConfigError(str(p), "", f"is a scenario file, not a protocol family: drop "
                          f"'{CASE_SEP}{case}'")
    for key in ("name", "sumocfg", "ego", "dangerous"):
        if key not in data:
            raise ConfigError(str(p), ("base." if protocol else "") + key,
                              "required field is missing")
    overrides = dict(overrides or {})
    all_over = {**case_over, **overrides}
    all_origins = {**case_origins, **dict(origins or {})}
    try:
        merged = apply_overrides(apply_overrides(data, case_over, source=str(p)), overrides,
                                 source=str(p))
        sc = _build_dataclass(Scenario, merged, Where(str(p), ""))
        sc = dataclasses.replace(sc, base_dir=str(p.parent), protocol=protocol)
        sc.check_speeds()
        road = read_road(sc.sumocfg_path, str(p), sc.route)
        check_geometry(sc, road, str(p))
        from warnsim.sumo_check import check_sumo  # SUMO judges the traffic (a dry run)

        check_sumo(sc, road, str(p))
    except ConfigError as exc:
        named = override_error(exc, *_new_spelling(all_over, all_origins),
                               default_prefix="scenario.")
        begins_at = getattr(exc, "begins_at", None)
        if named is exc and begins_at:  # a brake's or accelerate's speed: its other key
            probe = override_error(ConfigError(exc.source, begins_at, exc.reason),
                                   *_new_spelling(all_over, all_origins),
                                   default_prefix="scenario.")
            if probe.path != begins_at or probe.source != exc.source:
                named = ConfigError(probe.source, probe.path, f"{exc.path}: {exc.reason}")
        if named is exc and exc.source == "scenario":  # from a __post_init__
            named = ConfigError(str(p), exc.path, exc.reason)
        raise named from None
    return sc


__all__ = [
    "CASE_KINDS", "CASE_SEP", "MAX_SPEED", "Background", "BackgroundSpec", "Criteria",
    "DangerousSpec", "FlowSpec", "Manoeuvre", "Placement", "ProtocolCase", "Scenario", "Script",
    "ScriptedSpec", "ScriptedVehicles", "Trigger", "VehicleType", "check_geometry",
    "family_cases", "is_family", "load_scenario", "placements", "split_case",
]
