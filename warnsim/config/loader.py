"""The strict loader every warnsim YAML goes through: typed building of frozen dataclasses
from plain data, with one :class:`ConfigError` naming the file, the dotted key path and what
is allowed; dotted-path overrides; YAML reading.

Public for the other loaders (scenarios, experiments): :func:`setting` declares a documented
field with its range, :func:`build_dataclass` builds one from a mapping.
"""

from __future__ import annotations

import dataclasses
import math
import re
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

import yaml

DATA_DIR = Path(__file__).parent.parent / "data"
"""The package data of warnsim (``warnsim/data``): default tables, presets, sources."""

SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
"""PyYAML's safe loader, in C where libyaml is there (10x faster; the same documents)."""


_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


class ConfigError(ValueError):
    """Bad configuration input; the message names the source, the dotted key path and the rule."""

    def __init__(self, source: str, path: str, message: str) -> None:
        self.source = source
        self.path = path
        self.reason = message
        where = f"{source}: {path}" if path else source
        # one line whatever a key or value holds: control characters shown escaped
        super().__init__(_CONTROL.sub(lambda m: repr(m.group())[1:-1], f"{where}: {message}"))


@dataclass(frozen=True)
class Where:
    """Where a value came from, for error messages."""

    source: str
    path: str

    def child(self, key: str) -> Where:
        return Where(self.source, f"{self.path}.{key}" if self.path else key)

    def error(self, message: str) -> ConfigError:
        return ConfigError(self.source, self.path, message)


def setting(default: Any, doc: str, lo: float | None = None, hi: float | None = None,
       lo_open: bool = False, hi_open: bool = False, inf: bool = False) -> Any:
    """A dataclass field with documentation and an allowed range (``inf``: a float field
    that may also be ``.inf``; NaN never)."""
    meta = {"doc": doc, "lo": lo, "hi": hi, "lo_open": lo_open, "hi_open": hi_open}
    if inf:
        meta["inf"] = True
    if isinstance(default, (dict, list)) or dataclasses.is_dataclass(default):
        return field(default_factory=lambda: default, metadata=meta)
    return field(default=default, metadata=meta)


# --------------------------------------------------------------------------- strict loader


_SCIENTIFIC = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+$")


def is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def type_name(v: Any) -> str:
    return "null" if v is None else type(v).__name__


def build_value(tp: Any, value: Any, where: Where, meta: Mapping[str, Any]) -> Any:
    origin = typing.get_origin(tp)
    if origin in (types.UnionType, typing.Union):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if value is None:
            return None
        return build_value(args[0], value, where, meta)
    if dataclasses.is_dataclass(tp) and not hasattr(tp, "from_yaml"):
        return build_dataclass(tp, value, where)
    if hasattr(tp, "from_yaml"):
        return tp.from_yaml(value, where)
    if isinstance(tp, type) and issubclass(tp, Enum):
        allowed = [e.value for e in tp]
        if value not in allowed:
            raise where.error(f"must be one of {', '.join(map(str, allowed))}, got {value!r}")
        return tp(value)
    if tp is bool:
        if not isinstance(value, bool):
            raise where.error(f"must be true or false, got {value!r}")
        return value
    if tp is int:
        if not isinstance(value, int) or isinstance(value, bool):
            raise where.error(f"must be an integer, got {type_name(value)} {value!r}")
        _check_range(float(value), where, meta)
        return value
    if tp is float:
        if isinstance(value, str) and _SCIENTIFIC.match(value):
            value = float(value)  # YAML 1.2 reads 1e8 as a number; PyYAML (YAML 1.1) does not
        if not is_number(value):
            raise where.error(f"must be a number, got {type_name(value)} {value!r}")
        v = float(value)
        if math.isnan(v) or (math.isinf(v) and not meta.get("inf")):
            raise where.error(("must be a number or .inf" if meta.get("inf") else
                               "must be finite") + f", got {value!r}")
        _check_range(v, where, meta)
        return v
    if tp is str:
        if not isinstance(value, str):
            raise where.error(f"must be a string, got {type_name(value)}")
        return value
    raise TypeError(f"config schema has an unsupported type {tp!r} at {where.path}")


def _check_range(v: float, where: Where, meta: Mapping[str, Any]) -> None:
    lo, hi = meta.get("lo"), meta.get("hi")
    bad = (lo is not None and (v < lo or (meta.get("lo_open") and v == lo))) or (
        hi is not None and (v > hi or (meta.get("hi_open") and v == hi)))
    if bad:
        lb = "" if lo is None else ("(" if meta.get("lo_open") else "[") + f"{lo:g}"
        hb = "" if hi is None else f"{hi:g}" + (")" if meta.get("hi_open") else "]")
        if meta.get("inf") and hi is None:
            hb = ".inf]"
        rng = f"{lb or '(-inf'}, {hb or 'inf)'}"
        raise where.error(f"must be in {rng}, got {v!r}")


def build_dataclass(cls: Any, value: Any, where: Where) -> Any:
    if value is None:
        value = {}
    if not isinstance(value, Mapping):
        raise where.error(f"must be a mapping, got {type_name(value)}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if not f.metadata.get("internal")}
    for key in value:
        if key not in fields:
            raise where.child(str(key)).error(
                f"unknown key; allowed: {', '.join(fields)}")
    kwargs = {}
    for name, f in fields.items():
        if name in value:
            kwargs[name] = build_value(hints[name], value[name], where.child(name), f.metadata)
    try:
        return cls(**kwargs)
    except ConfigError as exc:  # cross-field checks in __post_init__, paths relative to cls
        raise ConfigError(where.source, where.child(exc.path).path if exc.path else where.path,
                          exc.reason) from None


def to_plain(obj: Any) -> Any:
    """The YAML-ready form of a config object (dicts, lists, numbers, strings)."""
    if hasattr(obj, "to_yaml"):
        return obj.to_yaml()
    if dataclasses.is_dataclass(obj):
        return {f.name: to_plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, Enum):
        return obj.value
    return obj


def dump_yaml(obj: Any) -> str:
    """The resolved configuration as YAML text; loading it gives an equal object."""
    return yaml.safe_dump(to_plain(obj), sort_keys=False, default_flow_style=False)


def parse_override(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` (VALUE read as a YAML scalar or flow collection) -> (key, value)."""
    if "=" not in text:
        raise ConfigError("--set", text, "must be KEY=VALUE with KEY a dotted path")
    key, raw = text.split("=", 1)
    key = key.strip()
    if not key or any(not part for part in key.split(".")):
        raise ConfigError("--set", text, "KEY must be a dotted path like planner.horizon")
    try:
        value = yaml.safe_load(raw) if raw.strip() else None
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or type(exc).__name__
        raise ConfigError(f"--set {text}", key, f"value is not valid YAML ({problem}); quote "
                          "a string, e.g. KEY='a: b'") from None
    return key, value


def apply_overrides(data: Mapping[str, Any], overrides: Mapping[str, Any], source: str = "--set"
                    ) -> dict[str, Any]:
    """A deep copy of ``data`` with each dotted-path override set (paths are checked on build)."""
    out = deep_copy(data)
    for key, value in overrides.items():
        node = out
        parts = key.split(".")
        for i, part in enumerate(parts[:-1]):
            nxt = node.get(part)
            if nxt is None:
                nxt = node[part] = {}
            if not isinstance(nxt, dict):
                raise ConfigError(source, ".".join(parts[: i + 1]),
                                  f"is a value, not a section; cannot set {key}")
            node = nxt
        node[parts[-1]] = value
    return out


def deep_copy(v: Any) -> Any:
    if isinstance(v, Mapping):
        return {k: deep_copy(x) for k, x in v.items()}
    if isinstance(v, list):
        return [deep_copy(x) for x in v]
    return v


def split_overrides(overrides: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """Dotted-path overrides split in two: ``scenario.*`` paths (prefix removed) go to the
    scenario, every other path to the run configuration."""
    cfg_over: dict[str, Any] = {}
    sc_over: dict[str, Any] = {}
    for key, value in overrides.items():
        if key.startswith("scenario."):
            sc_over[key[len("scenario."):]] = value
        else:
            cfg_over[key] = value
    return cfg_over, sc_over


def read_yaml(path: str | Path) -> Any:
    """YAML from a file; a missing file, a directory, a file that is not UTF-8 text or a
    syntax error is a :class:`ConfigError` naming the file."""
    p = Path(path)
    if p.is_dir():
        raise ConfigError(str(p), "", "is a directory, not a YAML file")
    if not p.is_file():
        raise ConfigError(str(p), "", "file not found")
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise ConfigError(str(p), "", f"cannot be read: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ConfigError(str(p), "", f"not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset "
                          f"{exc.start}): a YAML file here is UTF-8") from None
    try:
        return yaml.load(text, Loader=SAFE_LOADER)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(str(p), "", f"malformed YAML{at}: "
                          f"{getattr(exc, 'problem', None) or exc}") from None


Origins = Mapping[str, tuple[str, str]]
"""Where each override came from, for error messages: ``key -> (source, path prefix)``, e.g.
``{"planner.horizon": ("runners/x.yaml", "set.")}``; the default is ``("--set KEY=VALUE",
"")``."""


def override_error(exc: ConfigError, overrides: Mapping[str, Any], origins: Origins | None,
                   default_prefix: str = "") -> ConfigError:
    """``exc`` renamed after the override that touched its key (``origins`` or ``--set``);
    unchanged when no override did."""
    for key, value in overrides.items():
        if exc.path == key or exc.path.startswith(key + ".") or key.startswith(exc.path + "."):
            source, prefix = (origins or {}).get(
                key, (f"--set {default_prefix}{key}={value!r}", ""))
            return ConfigError(source, prefix + exc.path, exc.reason)
    return exc


def build_checked(cls: Any, merged: Mapping[str, Any], source: str,
                  overrides: Mapping[str, Any], origins: Origins | None = None) -> Any:
    """Build ``cls`` from data; an error in an overridden path names the override it came
    from (its ``origins`` entry, else ``--set KEY=VALUE``)."""
    try:
        return build_dataclass(cls, merged, Where(source, ""))
    except ConfigError as exc:
        raise override_error(exc, overrides, origins) from None


def deep_merge(base: Mapping[str, Any], top: Mapping[str, Any], path: str = "") -> dict[str, Any]:
    """``top`` laid over ``base``: mappings merge key by key, except a population (a mapping
    with ``dist``) and one warning's distribution of a transition row (``transition.ROW.W``),
    which ``top`` replaces whole."""
    out = deep_copy(base)
    for key, value in top.items():
        if path == "transition" and isinstance(key, str):
            key = key.upper()  # rows are named in any case (the loader's rule)
        here = f"{path}.{key}" if path else str(key)
        old = out.get(key)
        leaf = here.count(".") >= 2 and here.startswith("transition.")
        if (isinstance(value, Mapping) and isinstance(old, Mapping) and "dist" not in value
                and not leaf):
            out[key] = deep_merge(old, value, here)
        else:
            out[key] = deep_copy(value)
    return out
