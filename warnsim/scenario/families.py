"""Protocol families: one file of cases (``family.yaml#case``) over a base scenario, each
with its kind (a hazard or a nuisance) and its pass criteria."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from warnsim.config import ConfigError, Where, build_dataclass, deep_copy, read_yaml, type_name
from warnsim.config.loader import setting as _f

CASE_SEP = "#"
"""``family.yaml#case`` names one case of a protocol family file."""


@dataclass(frozen=True)
class Criteria:
    """What passes, for one episode of a protocol case (every given criterion must hold)."""

    no_collision: bool = _f(True, "SUMO registers no contact of the ego")
    first_warning_ttc_min: float | None = _f(None, "the first warning (any level) comes at a "
                                                   "time-to-collision of at least this, s; no "
                                                   "warning fails", lo=0.0)
    no_warning: bool = _f(False, "no warning of any level (a nuisance case)")
    max_decel: float | None = _f(None, "the ego's largest deceleration at most this, m/s^2",
                                 lo=0.0, lo_open=True)


@dataclass(frozen=True)
class ProtocolCase:
    """Where a scenario comes from in a protocol family file, and what passes there."""

    family: str
    case: str
    kind: str  # hazard | nuisance
    description: str
    source: str
    criteria: Criteria


CASE_KINDS = ("hazard", "nuisance")
"""The kinds of a protocol case: a hazard (to be warned of) or a nuisance (not to be)."""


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
        raise ConfigError(src, "base", f"must be a scenario mapping, got {type_name(data['base'])}")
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
            raise ConfigError(src, where, f"must be a mapping, got {type_name(case)}")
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


def family_case(p: Path, data: Mapping[str, Any], case: str | None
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
    criteria = build_dataclass(Criteria, c.get("pass"), Where(str(p), f"cases.{case}.pass"))
    protocol = ProtocolCase(str(data["family"]), case, str(c["kind"]),
                            str(c.get("description", data.get("description", ""))),
                            str(c.get("source", data["source"])), criteria)
    scenario = {**deep_copy(data["base"]), "name": f"{data['family']}.{case}"}
    origins = {k: (str(p), f"cases.{case}.set.") for k in sets}
    return scenario, sets, origins, protocol
