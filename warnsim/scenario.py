"""Scenarios are data: a ``scenario.yaml`` beside its SUMO network and configuration.

The schema is loaded with the same strict loader as the run configuration, so a missing or
wrong field is one :class:`~warnsim.config.ConfigError` naming the file and the field.

Geometry: the road is straight along +x from x = 0, lanes are numbered from the right (0).
Positions are front-bumper positions on the road (m); ``offset`` of a background vehicle is
its front bumper relative to the ego's front bumper at t = 0 (positive = ahead).
``d_gap`` is the bumper-to-bumper gap from the ego's front to the dangerous vehicle's rear at
the moment its manoeuvre starts, assuming both keep their initial speeds until then.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

from warnsim.config import (
    ConfigError,
    Where,
    _build_dataclass,
    _f,
    _is_number,
    _tname,
    apply_overrides,
    read_yaml,
    to_plain,
)


@dataclass(frozen=True)
class VehicleType:
    """A SUMO vehicle type; car following is SUMO's IDM (the ego's speed is always overridden).

    Defaults: IDM calibration of Treiber / MovSim (a 1.0, b 1.5, T 1.5 s, s0 2 m, delta 4),
    SUMO's emergencyDecel 9 m/s^2 and 5 m passenger car length.
    """

    length: float = _f(5.0, "m (SUMO passenger default)", lo=0.0, lo_open=True)
    width: float = _f(1.8, "m (SUMO passenger default)", lo=0.0, lo_open=True)
    min_gap: float = _f(2.0, "IDM s0, m (Treiber, MovSim)", lo=0.0)
    accel: float = _f(1.0, "IDM a, m/s^2 (MovSim)", lo=0.0, lo_open=True)
    decel: float = _f(1.5, "IDM b, m/s^2 (MovSim; SUMO's IDM uses decel as b)", lo=0.0,
                      lo_open=True)
    emergency_decel: float = _f(9.0, "m/s^2 (SUMO default, MovSim)", lo=0.0, lo_open=True)
    tau: float = _f(1.5, "IDM time headway T, s (Treiber)", lo=0.0, lo_open=True)
    delta: float = _f(4.0, "IDM exponent (Treiber)", lo=0.0, lo_open=True)


@dataclass(frozen=True)
class EgoSpec:
    speed: float = _f(11.0, "initial speed, m/s (paper)", lo=0.0)
    lane: int = _f(0, "initial lane (0 = right)", lo=0)
    position: float = _f(150.0, "front bumper x at t = 0, m", lo=0.0)
    vtype: str = _f("ego", "vehicle type id")


@dataclass(frozen=True)
class Manoeuvre:
    """What the dangerous vehicle does from ``start`` on.

    ``type: brake``: brake at ``decel`` (m/s^2, magnitude) to ``target_speed`` (m/s, 0
    allowed) and hold it. ``type: cut_in``: change into the ego's lane over ``duration`` s
    (SUMO's continuous lane change), keeping its speed.
    """

    type: str
    start: float
    target_speed: float | None = None
    decel: float | None = None
    duration: float | None = None

    KEYS: ClassVar[dict[str, tuple[str, ...]]] = {"brake": ("target_speed", "decel"),
                                                  "cut_in": ("duration",)}

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> Manoeuvre:
        if not isinstance(value, Mapping):
            raise where.error(f"must be a mapping with 'type' in {sorted(cls.KEYS)}, got "
                              f"{_tname(value)}")
        kind = value.get("type")
        if kind not in cls.KEYS:
            raise where.child("type").error(f"must be one of {sorted(cls.KEYS)}, got {kind!r}")
        allowed = ("type", "start", *cls.KEYS[kind])
        for key in value:
            if key not in allowed:
                raise where.child(str(key)).error(
                    f"unknown key for type {kind!r}; allowed: {', '.join(allowed)}")
        values: dict[str, float] = {}
        for key in allowed[1:]:
            if key not in value:
                raise where.child(key).error(f"required for type {kind!r}")
            v = value[key]
            if not _is_number(v) or v < 0:
                raise where.child(key).error(f"must be a number >= 0, got {v!r}")
            values[key] = float(v)
        if kind == "brake" and values["decel"] <= 0:
            raise where.child("decel").error("must be > 0 m/s^2")
        if kind == "cut_in" and values["duration"] <= 0:
            raise where.child("duration").error("must be > 0 s")
        return cls(kind, **values)

    def to_yaml(self) -> Any:
        return {"type": self.type, "start": self.start,
                **{k: getattr(self, k) for k in self.KEYS[self.type]}}


@dataclass(frozen=True)
class DangerousSpec:
    speed: float = _f(12.0, "initial speed, m/s", lo=0.0)
    lane: int = _f(0, "initial lane", lo=0)
    d_gap: float = _f(13.5, "bumper gap to the ego when the manoeuvre starts, m", lo=0.0)
    vtype: str = _f("car", "vehicle type id")
    manoeuvre: Manoeuvre = field(default_factory=lambda: Manoeuvre("brake", 0.0, 8.0, 8.0),
                                 metadata={"doc": "the scripted manoeuvre"})


@dataclass(frozen=True)
class BackgroundSpec:
    id: str = _f("bg", "vehicle id (unique)")
    lane: int = _f(0, "lane", lo=0)
    offset: float = _f(-20.0, "front bumper x relative to the ego's at t = 0, m")
    speed: float = _f(11.0, "initial speed, m/s", lo=0.0)
    desired_speed: float | None = _f(None, "IDM v0, m/s; null means its initial speed", lo=0.0,
                                     lo_open=True)
    vtype: str = _f("car", "vehicle type id")


@dataclass(frozen=True)
class Background:
    """The list of background vehicles, driven by SUMO (lane changes off, so the scene stays
    the one the scenario describes)."""

    vehicles: tuple[BackgroundSpec, ...] = ()

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> Background:
        if value is None:
            return cls()
        if not isinstance(value, list):
            raise where.error(f"must be a list of vehicles, got {_tname(value)}")
        out = []
        for i, item in enumerate(value):
            out.append(_build_dataclass(BackgroundSpec, item, where.child(str(i))))
        ids = [v.id for v in out]
        for i, vid in enumerate(ids):
            if vid in ("ego", "dangerous") or vid in ids[:i]:
                raise where.child(str(i)).child("id").error(
                    f"id {vid!r} is used twice or reserved (ego, dangerous)")
        return cls(tuple(out))

    def to_yaml(self) -> Any:
        return [dataclasses.asdict(v) for v in self.vehicles]


@dataclass(frozen=True)
class VehicleTypes:
    types: tuple[tuple[str, VehicleType], ...] = (("ego", VehicleType()), ("car", VehicleType()))

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> VehicleTypes:
        if not isinstance(value, Mapping) or not value:
            raise where.error(f"must be a non-empty mapping of type ids, got {_tname(value)}")
        return cls(tuple((str(k), _build_dataclass(VehicleType, v, where.child(str(k))))
                         for k, v in value.items()))

    def to_yaml(self) -> Any:
        return {k: dataclasses.asdict(v) for k, v in self.types}

    def __getitem__(self, key: str) -> VehicleType:
        return dict(self.types)[key]


@dataclass(frozen=True)
class Scenario:
    """One scenario: its SUMO files, vehicles, manoeuvre and timing."""

    name: str = _f("scenario", "name used in result files")
    sumocfg: str = _f("scenario.sumocfg", "SUMO configuration, relative to this YAML file")
    step_length: float = _f(0.1, "simulation step, s (paper)", lo=0.0, lo_open=True)
    duration: float = _f(8.0, "episode length, s (paper)", lo=0.0, lo_open=True)
    lane_width: float = _f(3.2, "lane width of the network, m (SUMO default)", lo=0.0,
                           lo_open=True)
    vehicle_types: VehicleTypes = _f(VehicleTypes(), "vehicle types by id")
    ego: EgoSpec = _f(EgoSpec(), "the ego vehicle")
    dangerous: DangerousSpec = _f(DangerousSpec(), "the active dangerous vehicle")
    background: Background = _f(Background(), "background vehicles")
    base_dir: str = field(default="", compare=False, metadata={"doc": "internal"})

    def __post_init__(self) -> None:
        types = dict(self.vehicle_types.types)
        for path, vtype in [("ego.vtype", self.ego.vtype),
                            ("dangerous.vtype", self.dangerous.vtype),
                            *[(f"background.{i}.vtype", b.vtype)
                              for i, b in enumerate(self.background.vehicles)]]:
            if vtype not in types:
                raise ConfigError("scenario", path, f"unknown vehicle type {vtype!r}; defined: "
                                  f"{', '.join(types)}")
        n = self.duration / self.step_length
        if abs(n - round(n)) > 1e-9:
            raise ConfigError("scenario", "duration", "must be a whole number of step_length")

    @property
    def sumocfg_path(self) -> Path:
        return Path(self.base_dir) / self.sumocfg

    @property
    def n_steps(self) -> int:
        return round(self.duration / self.step_length)

    def with_gap(self, d_gap: float) -> Scenario:
        if d_gap < 0:
            raise ConfigError("--gap", "dangerous.d_gap", f"must be >= 0 m, got {d_gap!r}")
        return dataclasses.replace(self, dangerous=dataclasses.replace(self.dangerous,
                                                                       d_gap=float(d_gap)))

    def to_yaml(self) -> Any:
        return {f.name: to_plain(getattr(self, f.name)) for f in dataclasses.fields(self)
                if f.name != "base_dir"}


def load_scenario(path: str | Path, overrides: Mapping[str, Any] | None = None) -> Scenario:
    """Load and check a scenario YAML; its SUMO configuration must exist beside it."""
    p = Path(path)
    data = read_yaml(p)
    if not isinstance(data, Mapping):
        raise ConfigError(str(p), "", f"top level must be a mapping, got {_tname(data)}")
    if "base_dir" in data:
        raise ConfigError(str(p), "base_dir", "unknown key (set from the file's location)")
    for key in ("name", "sumocfg", "ego", "dangerous"):
        if key not in data:
            raise ConfigError(str(p), key, "required field is missing")
    merged = apply_overrides(data, overrides or {})
    try:
        sc = _build_dataclass(Scenario, merged, Where(str(p), ""))
    except ConfigError as exc:
        raise ConfigError(str(p), exc.path, exc.reason) from None
    sc = dataclasses.replace(sc, base_dir=str(p.parent))
    if not sc.sumocfg_path.is_file():
        raise ConfigError(str(p), "sumocfg", f"SUMO configuration {sc.sumocfg_path} not found")
    return sc
