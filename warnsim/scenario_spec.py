"""The scenario schema: the dataclasses of a ``scenario.yaml`` (vehicle types, the ego, the
dangerous vehicle and its script, further scripted and background vehicles, SUMO's traffic,
a protocol case), the placement of the vehicles at t = 0 and the geometry checks against the
road. :mod:`warnsim.scenario` loads files and protocol families into them; the SUMO adapters
(:mod:`warnsim.sumo_world`, :mod:`warnsim.sumo_check`) read them, so neither imports the
loader (which asks SUMO for a dry run).

Geometry: the road is straight along +x from x = 0, lanes are numbered from the right (0).
Positions are front-bumper positions on the road (m); ``offset`` of a background vehicle is
its front bumper relative to the ego's front bumper at t = 0 (positive = ahead).
``d_gap`` is the bumper-to-bumper gap from the ego's front to the dangerous vehicle's rear at
the moment its manoeuvre starts, assuming both keep their initial speeds until then.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, NamedTuple

from warnsim.config import (
    ConfigError,
    Where,
    _build_dataclass,
    _f,
    _is_number,
    _tname,
    to_plain,
)
from warnsim.network import Road, read_road

MAX_SPEED = 50.0
"""m/s: the speed limit of the shipped networks (``road.edg.xml``) and the ``maxSpeed`` of
the speed-controlled ego and dangerous vehicles, so that their set speed is never capped.
Every initial and desired speed of a scenario must stay below it."""

MAX_STEPS = 100_000
"""Longest episode in simulation steps (``duration / step_length``): beyond it a single
episode would run for minutes."""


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
    speed: float = _f(11.0, "initial speed, m/s (paper)", lo=0.0, hi=MAX_SPEED)
    lane: int = _f(0, "initial lane (0 = right)", lo=0)
    position: float = _f(150.0, "front bumper x at t = 0, m", lo=0.0)
    vtype: str = _f("ego", "vehicle type id")


@dataclass(frozen=True)
class Trigger:
    """A condition that starts a manoeuvre, checked at the start of every step.

    YAML: exactly one of ``gap_below: m`` (the bumper gap from the ego's front to this
    vehicle's rear, or with ``to: ID`` from this vehicle's front to vehicle ID's rear, is
    below the value), ``ttc_below: s`` (the time to collision of the same pair) or
    ``ego_position_above: m`` (the ego's front bumper is beyond x).
    """

    kind: str
    value: float
    to: str | None = None

    KINDS: ClassVar[tuple[str, ...]] = ("gap_below", "ttc_below", "ego_position_above")

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> Trigger:
        if not isinstance(value, Mapping):
            raise where.error(f"must be a mapping with one of {', '.join(cls.KINDS)}, got "
                              f"{_tname(value)}")
        for key in value:
            if key not in (*cls.KINDS, "to"):
                raise where.child(str(key)).error(
                    f"unknown key; allowed: {', '.join(cls.KINDS)}, to")
        kinds = [k for k in cls.KINDS if k in value]
        if len(kinds) != 1:
            raise where.error(f"needs exactly one of {', '.join(cls.KINDS)}, got "
                              f"{len(kinds)}")
        kind = kinds[0]
        v = value[kind]
        positive = kind != "ego_position_above"
        if not _is_number(v) or not math.isfinite(v) or (positive and v <= 0):
            raise where.child(kind).error(f"must be a finite number{' > 0' if positive else ''}"
                                          f", got {v!r}")
        to = value.get("to")
        if to is not None and (kind == "ego_position_above" or not isinstance(to, str)
                               or not to):
            raise where.child("to").error("a vehicle id, with gap_below or ttc_below only")
        return cls(kind, float(v), to)

    def to_yaml(self) -> Any:
        return {self.kind: self.value, **({"to": self.to} if self.to is not None else {})}


@dataclass(frozen=True)
class Manoeuvre:
    """One manoeuvre of a scripted vehicle (see :mod:`warnsim.script` for how it runs).

    ``brake``: down at ``decel`` (m/s^2, magnitude) to ``target_speed`` (m/s, 0 allowed),
    then hold it. ``accelerate``: up at ``accel`` to ``target_speed``. ``hold``: keep the
    speed for ``duration`` s. ``stop``: brake at ``decel`` to a standstill and stay (nothing
    can follow it). ``cut_in``: change into the ego's lane, ``cut_out``: change to lane
    ``to_lane``, both over ``duration`` s (SUMO's continuous lane change), keeping the speed.
    It begins at ``start`` (s), or when its ``trigger`` holds, or -- neither given -- as soon
    as the previous manoeuvre has ended (the first: at t = 0).
    """

    type: str
    start: float | None = None
    target_speed: float | None = None
    decel: float | None = None
    duration: float | None = None
    accel: float | None = None
    to_lane: int | None = None
    trigger: Trigger | None = None

    KEYS: ClassVar[dict[str, tuple[str, ...]]] = {
        "brake": ("target_speed", "decel"), "accelerate": ("target_speed", "accel"),
        "hold": ("duration",), "stop": ("decel",), "cut_in": ("duration",),
        "cut_out": ("duration", "to_lane")}

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> Manoeuvre:
        if not isinstance(value, Mapping):
            raise where.error(f"must be a mapping with 'type' in {sorted(cls.KEYS)}, got "
                              f"{_tname(value)}")
        kind = value.get("type")
        if not isinstance(kind, str) or kind not in cls.KEYS:
            raise where.child("type").error(f"must be one of {sorted(cls.KEYS)}, got {kind!r}")
        allowed = ("type", "start", "trigger", *cls.KEYS[kind])
        for key in value:
            if key not in allowed:
                raise where.child(str(key)).error(
                    f"unknown key for type {kind!r}; allowed: {', '.join(allowed)}")
        if "start" in value and "trigger" in value:
            raise where.child("trigger").error("give start (a time) or trigger, not both")
        values: dict[str, Any] = {}
        for key in ("start", *cls.KEYS[kind]):
            if key not in value:
                if key == "start":
                    continue
                raise where.child(key).error(f"required for type {kind!r}")
            v = value[key]
            if key == "to_lane":
                if not isinstance(v, int) or isinstance(v, bool) or v < 0:
                    raise where.child(key).error(f"must be a lane index >= 0, got {v!r}")
                values[key] = v
                continue
            if not _is_number(v) or not math.isfinite(v) or v < 0:
                raise where.child(key).error(f"must be a finite number >= 0, got {v!r}")
            values[key] = float(v)
        if values.get("target_speed", 0.0) > MAX_SPEED:
            raise where.child("target_speed").error(f"must be <= {MAX_SPEED:g} m/s (the road's "
                                                    f"speed limit), got {values['target_speed']}")
        for key, unit in (("decel", "m/s^2"), ("accel", "m/s^2"), ("duration", "s")):
            if key in values and values[key] <= 0:
                raise where.child(key).error(f"must be > 0 {unit}")
        if "trigger" in value:
            values["trigger"] = Trigger.from_yaml(value["trigger"], where.child("trigger"))
        return cls(kind, **values)

    def to_yaml(self) -> Any:
        out: dict[str, Any] = {"type": self.type}
        if self.start is not None:
            out["start"] = self.start
        if self.trigger is not None:
            out["trigger"] = self.trigger.to_yaml()
        return {**out, **{k: getattr(self, k) for k in self.KEYS[self.type]}}


@dataclass(frozen=True)
class Script:
    """A scripted vehicle's manoeuvres, run in order. YAML: a list of manoeuvres, or one."""

    manoeuvres: tuple[Manoeuvre, ...] = ()

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> Script:
        if value is None:
            return cls()
        if isinstance(value, Mapping):
            return cls((Manoeuvre.from_yaml(value, where),))
        if not isinstance(value, list):
            raise where.error(f"must be a list of manoeuvres, got {_tname(value)}")
        out = tuple(Manoeuvre.from_yaml(m, where.child(str(i))) for i, m in enumerate(value))
        for i, m in enumerate(out[:-1]):
            if m.type == "stop":
                raise where.child(str(i + 1)).error("nothing can follow a stop (it never ends)")
        return cls(out)

    def to_yaml(self) -> Any:
        return [m.to_yaml() for m in self.manoeuvres]

    @property
    def first_start(self) -> float:
        """When the first manoeuvre begins if that is a time (s), else 0."""
        if not self.manoeuvres or self.manoeuvres[0].trigger is not None:
            return 0.0
        return self.manoeuvres[0].start or 0.0


def _check_speeds(key: str, speed: float, script: Script) -> None:
    """A brake never raises the speed, an accelerate never lowers it: the speed at which each
    manoeuvre begins is known at load time (the initial speed, then the targets of the
    brakes and accelerates before it: each runs until it reaches its target, see
    :mod:`warnsim.script`), so a target on the wrong side of it is a :class:`ConfigError`."""
    at = f"{key}.speed"
    for i, m in enumerate(script.manoeuvres):
        here = f"{key}.manoeuvres.{i}"
        target = m.target_speed
        exc = None
        if m.type == "brake" and target > speed:  # type: ignore[operator]
            exc = ConfigError("scenario", f"{here}.target_speed", f"a brake to {target:g} m/s "
                              f"would raise the speed it begins at ({speed:g} m/s, {at}): "
                              "a brake's target must be at most that (use accelerate)")
        if m.type == "accelerate" and target < speed:  # type: ignore[operator]
            exc = ConfigError("scenario", f"{here}.target_speed", f"an accelerate to "
                              f"{target:g} m/s would lower the speed it begins at ({speed:g} "
                              f"m/s, {at}): its target must be at least that (use brake)")
        if exc is not None:
            exc.begins_at = at  # type: ignore[attr-defined]  # the other key to blame
            raise exc
        if m.type in ("brake", "accelerate"):  # (nothing follows a stop)
            speed, at = float(target), f"{here}.target_speed"  # type: ignore[arg-type]


def _build_scripted(cls: Any, value: Any, where: Where) -> Any:
    """Build a scripted vehicle's spec; ``manoeuvre:`` (one, errors named so) is the older
    spelling of ``manoeuvres:``."""
    if isinstance(value, Mapping) and "manoeuvre" in value:
        if "manoeuvres" in value:
            raise where.child("manoeuvre").error("give manoeuvre (one) or manoeuvres, not both")
        script = Script.from_yaml(value["manoeuvre"], where.child("manoeuvre"))
        rest = {k: v for k, v in value.items() if k != "manoeuvre"}
        return dataclasses.replace(_build_dataclass(cls, rest, where), manoeuvres=script)
    return _build_dataclass(cls, value, where)


@dataclass(frozen=True)
class DangerousSpec:
    """The vehicle whose ``d_gap`` is swept, with its script (``manoeuvres``, or the older
    single ``manoeuvre``)."""

    speed: float = _f(12.0, "initial speed, m/s", lo=0.0, hi=MAX_SPEED)
    lane: int = _f(0, "initial lane", lo=0)
    d_gap: float = _f(13.5, "bumper gap to the ego when its first manoeuvre starts if that "
                            "has a start time, else at t = 0, m", lo=0.0)
    vtype: str = _f("car", "vehicle type id")
    manoeuvres: Script = field(
        default_factory=lambda: Script((Manoeuvre("brake", 0.0, 8.0, 8.0),)),
        metadata={"doc": "the scripted manoeuvres, run in order"})

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> DangerousSpec:
        return _build_scripted(cls, value, where)


@dataclass(frozen=True)
class DepartSpec:
    """Where a vehicle departs when not on the ego's route relative to the ego: an edge of
    the network, a lane of it, a position along it (front bumper, m), and its own route
    (SUMO edge ids separated by spaces, starting with that edge)."""

    edge: str = _f("road", "the edge it departs on")
    lane: int = _f(0, "its lane there", lo=0)
    pos: float = _f(0.0, "front bumper position along the edge, m", lo=0.0)
    route: str = _f("road", "its route: edge ids separated by spaces, from the departure edge")

    @property
    def edges(self) -> tuple[str, ...]:
        return tuple(self.route.split())


@dataclass(frozen=True)
class ScriptedSpec:
    """A further scripted vehicle (placed like a background vehicle, driven by its script
    like the dangerous one); with ``depart`` it starts on any edge (an on-ramp) on its own
    route instead, and ``lane`` and ``offset`` are not used."""

    id: str = _f("scripted", "vehicle id (unique)")
    lane: int = _f(0, "initial lane", lo=0)
    offset: float = _f(30.0, "front bumper x relative to the ego's at t = 0, m")
    speed: float = _f(11.0, "initial speed, m/s", lo=0.0, hi=MAX_SPEED)
    vtype: str = _f("car", "vehicle type id")
    manoeuvres: Script = _f(Script(), "its manoeuvres, run in order")
    depart: DepartSpec | None = _f(None, "departure on an edge of its own route (an on-ramp); "
                                   "null: on the ego's route at lane and offset")

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> ScriptedSpec:
        return _build_scripted(cls, value, where)


def _items(value: Any, where: Where, what: str, build: Any, id_label: str | None = None
           ) -> tuple[Any, ...]:
    """A YAML list (``null``: empty) whose items ``build(item, where)`` makes; with
    ``id_label``, every item's ``id`` is unique and not ``ego`` or ``dangerous``."""
    if value is None:
        return ()
    if not isinstance(value, list):
        raise where.error(f"must be a list of {what}, got {_tname(value)}")
    out = tuple(build(item, where.child(str(i))) for i, item in enumerate(value))
    if id_label is not None:
        ids = [v.id for v in out]
        for i, vid in enumerate(ids):
            if vid in ("ego", "dangerous") or vid in ids[:i]:
                raise where.child(str(i)).child("id").error(
                    f"{id_label} {vid!r} is used twice or reserved (ego, dangerous)")
    return out


@dataclass(frozen=True)
class ScriptedVehicles:
    """The list of further scripted vehicles."""

    vehicles: tuple[ScriptedSpec, ...] = ()

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> ScriptedVehicles:
        return cls(_items(value, where, "vehicles", ScriptedSpec.from_yaml))

    def to_yaml(self) -> Any:
        return [to_plain(v) for v in self.vehicles]


@dataclass(frozen=True)
class BackgroundSpec:
    """A background vehicle, driven by SUMO: on the ego's route at ``lane`` and ``offset``, or
    with ``depart`` on an edge of its own route."""

    id: str = _f("bg", "vehicle id (unique)")
    lane: int = _f(0, "lane", lo=0)
    offset: float = _f(-20.0, "front bumper x relative to the ego's at t = 0, m")
    speed: float = _f(11.0, "initial speed, m/s", lo=0.0, hi=MAX_SPEED)
    desired_speed: float | None = _f(None, "IDM v0, m/s; null means its initial speed", lo=0.0,
                                     lo_open=True, hi=MAX_SPEED)
    vtype: str = _f("car", "vehicle type id")
    depart: DepartSpec | None = _f(None, "departure on an edge of its own route; null: on "
                                   "the ego's route at lane and offset")


@dataclass(frozen=True)
class Background:
    """The list of background vehicles, driven by SUMO (lane changes off, so the scene stays
    the one the scenario describes)."""

    vehicles: tuple[BackgroundSpec, ...] = ()

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> Background:
        return cls(_items(value, where, "vehicles",
                          lambda item, w: _build_dataclass(BackgroundSpec, item, w), "id"))

    def to_yaml(self) -> Any:
        return [dataclasses.asdict(v) for v in self.vehicles]


@dataclass(frozen=True)
class FlowSpec:
    """A SUMO ``flow`` of background vehicles on the ego's route: SUMO inserts them (at the
    route's start unless ``depart_pos`` says otherwise) and drives them with its IDM and,
    with ``traffic.lane_change``, its lane-change model; SUMO's seed (the episode's) makes
    the draws reproducible."""

    id: str = _f("flow", "flow id (its vehicles are FLOW.0, FLOW.1, ...)")
    vtype: str = _f("car", "vehicle type id")
    vehs_per_hour: float = _f(1200.0, "insertion rate, vehicles per hour", lo=0.0,
                              lo_open=True, hi=20000.0)
    begin: float = _f(0.0, "first insertion, s", lo=0.0)
    end: float | None = _f(None, "last insertion, s; null: the episode's end", lo=0.0)
    depart_lane: str = _f("random", "SUMO departLane: random, free, allowed, best, first or "
                          "a lane index")
    depart_speed: str = _f("desired", "SUMO departSpeed: desired, max, random, avg, speedLimit "
                           "or m/s")
    depart_pos: str = _f("base", "SUMO departPos: base, random, free or m along the "
                         "route's first edge")
    speed_factor: str = _f("1", "SUMO speedFactor: a number (every vehicle exactly that) or "
                           "a distribution such as norm(1,0.1,0.2,2), drawn per vehicle "
                           "(drivers faster or slower than v0)")
    desired_speed: float | None = _f(None, "the vehicles' IDM v0, m/s; null: the route's "
                                     "speed limit", lo=0.0, lo_open=True, hi=MAX_SPEED)


@dataclass(frozen=True)
class Traffic:
    """SUMO-native background traffic: ``flows`` on the ego's route, extra SUMO
    ``route_files`` (with their own vTypes, vehicles and flows, relative to the scenario
    file), and whether these vehicles change lanes by SUMO's lane-change model. Its vehicles
    come and go: the scene holds whichever are on the road."""

    flows: tuple[FlowSpec, ...] = ()
    route_files: tuple[str, ...] = ()
    lane_change: bool = True

    KEYS: ClassVar[tuple[str, ...]] = ("flows", "route_files", "lane_change")

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> Traffic:
        if value is None:
            return cls()
        if not isinstance(value, Mapping):
            raise where.error(f"must be a mapping of {', '.join(cls.KEYS)}, got "
                              f"{_tname(value)}")
        for key in value:
            if key not in cls.KEYS:
                raise where.child(str(key)).error(f"unknown key; allowed: {', '.join(cls.KEYS)}")
        flows = _items(value.get("flows"), where.child("flows"), "flows",
                       lambda item, w: _build_dataclass(FlowSpec, item, w), "flow id")
        files = value.get("route_files") or []
        if not isinstance(files, list) or not all(isinstance(f, str) and f for f in files):
            raise where.child("route_files").error("must be a list of route file paths")
        lc = value.get("lane_change", True)
        if not isinstance(lc, bool):
            raise where.child("lane_change").error(f"must be true or false, got {lc!r}")
        return cls(flows, tuple(files), lc)

    def to_yaml(self) -> Any:
        return {"flows": [to_plain(f) for f in self.flows],
                "route_files": list(self.route_files), "lane_change": self.lane_change}

    @property
    def active(self) -> bool:
        return bool(self.flows or self.route_files)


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
    route: str | None = _f(None, "the ego's route: edge ids separated by spaces; null: the "
                           "route 'road' of the SUMO configuration's route files")
    step_length: float = _f(0.1, "simulation step, s (paper)", lo=0.0, lo_open=True)
    duration: float = _f(8.0, "episode length, s (paper)", lo=0.0, lo_open=True)
    lane_width: float = _f(3.2, "lane width of the network, m (SUMO default)", lo=0.0,
                           lo_open=True)
    vehicle_types: VehicleTypes = _f(VehicleTypes(), "vehicle types by id")
    ego: EgoSpec = _f(EgoSpec(), "the ego vehicle")
    dangerous: DangerousSpec = _f(DangerousSpec(), "the active dangerous vehicle")
    scripted: ScriptedVehicles = _f(ScriptedVehicles(), "further scripted vehicles")
    background: Background = _f(Background(), "background vehicles")
    traffic: Traffic = _f(Traffic(), "SUMO-native background traffic (flows, route files)")
    base_dir: str = field(default="", compare=False, metadata={"doc": "internal",
                                                               "internal": True})
    protocol: ProtocolCase | None = field(default=None, compare=False,
                                          metadata={"doc": "internal", "internal": True})

    def __post_init__(self) -> None:
        types = dict(self.vehicle_types.types)
        for path, vtype in [("ego.vtype", self.ego.vtype),
                            ("dangerous.vtype", self.dangerous.vtype),
                            *[(f"scripted.{i}.vtype", v.vtype)
                              for i, v in enumerate(self.scripted.vehicles)],
                            *[(f"background.{i}.vtype", b.vtype)
                              for i, b in enumerate(self.background.vehicles)],
                            *[(f"traffic.flows.{i}.vtype", f.vtype)
                              for i, f in enumerate(self.traffic.flows)]]:
            if vtype not in types:
                raise ConfigError("scenario", path, f"unknown vehicle type {vtype!r}; defined: "
                                  f"{', '.join(types)}")
        n = self.duration / self.step_length
        if abs(n - round(n)) > 1e-9:
            raise ConfigError("scenario", "duration", "must be a whole number of step_length")
        if round(n) > MAX_STEPS:
            raise ConfigError("scenario", "duration", f"{self.duration} s of {self.step_length} "
                              f"s steps is {round(n)} steps; at most {MAX_STEPS} are allowed")
        ids = {"ego", "dangerous"}
        named = [*((f"scripted.{i}.id", v.id) for i, v in enumerate(self.scripted.vehicles)),
                 *((f"background.{i}.id", v.id) for i, v in enumerate(self.background.vehicles))]
        for key, vid in named:
            if not vid:
                raise ConfigError("scenario", key, "must be a non-empty vehicle id")
            if vid in ids:
                raise ConfigError("scenario", key, f"id {vid!r} is used twice or reserved "
                                  "(ego, dangerous)")
            for f in self.traffic.flows:
                if re.fullmatch(re.escape(f.id) + r"\.(0|[1-9][0-9]*)", vid):
                    raise ConfigError("scenario", key, f"id {vid!r} is the id SUMO gives a "
                                      f"vehicle of flow {f.id!r} (traffic.flows: {f.id}.0, "
                                      f"{f.id}.1, ...); choose another")
            ids.add(vid)
        durations = set()
        script_ids = ["dangerous", *(v.id for v in self.scripted.vehicles)]
        for (key, lane, script), vid in zip(self.scripts(), script_ids, strict=True):
            for i, m in enumerate(script.manoeuvres):
                at = f"{key}.manoeuvres.{i}"
                if m.start is not None and m.start >= self.duration:
                    raise ConfigError("scenario", f"{at}.start", f"must be before the end of "
                                      f"the episode ({self.duration} s), got {m.start}")
                to = None if m.trigger is None else m.trigger.to
                if to is not None and to == vid:
                    raise ConfigError("scenario", f"{at}.trigger.to", f"is the vehicle itself "
                                      f"({vid!r}), so the trigger would never fire: name "
                                      "another vehicle, or drop to: for the gap from the ego")
                if to == "ego":
                    raise ConfigError("scenario", f"{at}.trigger.to", "the ego cannot be a "
                                      "trigger's to: (the trigger would never fire); without "
                                      "to: it measures from the ego's front to this vehicle")
                if to is not None and to not in ids:
                    raise ConfigError("scenario", f"{at}.trigger.to", f"no vehicle "
                                      f"{to!r}; vehicles: {', '.join(sorted(ids))}")
                if m.type in ("cut_in", "cut_out"):
                    durations.add(m.duration)
            changes = [m for m in script.manoeuvres if m.type in ("cut_in", "cut_out")]
            if changes and changes[0].type == "cut_in" and lane == self.ego.lane:
                raise ConfigError("scenario", f"{key}.lane", f"a cut_in starts in another lane "
                                  f"than the ego's (ego.lane = {self.ego.lane})")
        if len(durations) > 1:
            raise ConfigError("scenario", "dangerous.manoeuvres", "every cut_in and cut_out of "
                              "a scenario takes the same duration (SUMO's lanechange.duration "
                              f"is one for all vehicles), got {sorted(durations)}")

    def check_speeds(self) -> None:
        """Each script's brakes and accelerates against the speed they begin at (see
        :func:`_check_speeds`): checked by the loader, not here, so that a program may build
        a scene's scenario with any script (the runner's rule then holds at run time)."""
        speeds = [self.dangerous.speed, *(v.speed for v in self.scripted.vehicles)]
        for (key, _, script), speed in zip(self.scripts(), speeds, strict=True):
            _check_speeds(key, speed, script)

    def scripts(self) -> list[tuple[str, int, Script]]:
        """(scenario key, initial lane, script) of every scripted vehicle, dangerous first."""
        return [("dangerous", self.dangerous.lane, self.dangerous.manoeuvres),
                *((f"scripted.{i}", v.lane, v.manoeuvres)
                  for i, v in enumerate(self.scripted.vehicles))]

    @property
    def lane_change_duration(self) -> float | None:
        """The duration of the scenario's lane changes (s), ``None`` when it has none."""
        for _, _, script in self.scripts():
            for m in script.manoeuvres:
                if m.type in ("cut_in", "cut_out"):
                    return m.duration
        return None

    @property
    def sumocfg_path(self) -> Path:
        return Path(self.base_dir) / self.sumocfg

    @property
    def traffic_files(self) -> tuple[str, ...]:
        """``traffic.route_files``, relative to the scenario file."""
        return tuple(str(Path(self.base_dir) / f) for f in self.traffic.route_files)

    @property
    def n_steps(self) -> int:
        return round(self.duration / self.step_length)

    def with_gap(self, d_gap: float, source: str = "--gap") -> Scenario:
        """The scenario with another ``d_gap``, checked (``source`` names where it came from)."""
        if not isinstance(d_gap, (int, float)) or isinstance(d_gap, bool) \
                or not math.isfinite(d_gap) or d_gap < 0:
            raise ConfigError(source, "dangerous.d_gap",
                              f"must be a finite number >= 0 m, got {d_gap!r}")
        sc = dataclasses.replace(self, dangerous=dataclasses.replace(self.dangerous,
                                                                     d_gap=float(d_gap)))
        if sc.base_dir:
            check_geometry(sc, read_road(sc.sumocfg_path, source, sc.route), source,
                           gap_source=source)
        return sc

    def to_yaml(self) -> Any:
        return {f.name: to_plain(getattr(self, f.name)) for f in dataclasses.fields(self)
                if not f.metadata.get("internal")}


class Placement(NamedTuple):
    """Where a vehicle of a scenario is at t = 0, and the scenario key that puts it there."""

    vid: str
    vtype_id: str
    vtype: VehicleType
    lane: int
    front: float  # m along the road
    speed: float  # m/s
    max_speed: float  # m/s, its SUMO vType's maxSpeed (the IDM v0 of a SUMO-driven vehicle)
    key: str  # e.g. "background.2", for error messages
    depart: DepartSpec | None = None  # on its own route from this edge (front: along it)


DEPART_LANES = ("random", "free", "allowed", "best", "first")
"""SUMO's named departLane values a flow may use."""


def placements(sc: Scenario) -> list[Placement]:
    """Every vehicle at t = 0: the ego, the dangerous vehicle, then the background.

    The dangerous vehicle is placed so that ``d_gap`` holds when its manoeuvre starts, both
    vehicles at their initial speeds until then. The speed-controlled ego and dangerous
    vehicle get ``maxSpeed`` :data:`MAX_SPEED`, so that SUMO never caps their set speed.
    """
    ego_t = sc.vehicle_types[sc.ego.vtype]
    d = sc.dangerous
    d_t = sc.vehicle_types[d.vtype]
    d_front = (sc.ego.position + d.d_gap + d_t.length
               - (d.speed - sc.ego.speed) * d.manoeuvres.first_start)
    out = [Placement("ego", sc.ego.vtype, ego_t, sc.ego.lane, sc.ego.position, sc.ego.speed,
                     MAX_SPEED, "ego"),
           Placement("dangerous", d.vtype, d_t, d.lane, d_front, d.speed, MAX_SPEED,
                     "dangerous")]
    for i, v in enumerate(sc.scripted.vehicles):
        if v.depart is not None:
            out.append(Placement(v.id, v.vtype, sc.vehicle_types[v.vtype], v.depart.lane,
                                 v.depart.pos, v.speed, MAX_SPEED, f"scripted.{i}", v.depart))
            continue
        out.append(Placement(v.id, v.vtype, sc.vehicle_types[v.vtype], v.lane,
                             sc.ego.position + v.offset, v.speed, MAX_SPEED, f"scripted.{i}"))
    for i, b in enumerate(sc.background.vehicles):
        lane, front = (b.depart.lane, b.depart.pos) if b.depart else (
            b.lane, sc.ego.position + b.offset)
        out.append(Placement(b.id, b.vtype, sc.vehicle_types[b.vtype], lane, front, b.speed,
                             b.desired_speed or b.speed, f"background.{i}", b.depart))
    return out


def _position_key(p: Placement) -> str:
    return {"ego": "ego.position", "dangerous": "dangerous.d_gap"}.get(p.key, f"{p.key}.offset")


def _check_depart(p: Placement, sc: Scenario, road: Road, fail: Any) -> None:
    """A vehicle departing on an edge of its own route: the edge, lane and position exist,
    the route starts there and connects, and the vehicle stays on it at its initial speed."""
    d = p.depart
    key = f"{p.key}.depart"
    info = road.edge_of(d.edge)  # type: ignore[union-attr]
    if info is None:
        raise fail(None, f"{key}.edge", f"edge {d.edge!r} does not exist in "  # type: ignore
                   f"{road.net_file}")
    lanes, length = info
    if d.lane >= lanes:  # type: ignore[union-attr]
        raise fail(None, f"{key}.lane", f"lane {d.lane} does not exist: edge {d.edge!r} "  # type: ignore
                   f"has {lanes} lane(s), 0 to {lanes - 1}")
    if d.pos > length or d.pos < p.vtype.length:  # type: ignore[union-attr]
        raise fail(None, f"{key}.pos", f"must put the vehicle on edge {d.edge!r} "  # type: ignore
                   f"({p.vtype.length:g} to {length:g} m for its length), got {d.pos:g}")
    edges = d.edges  # type: ignore[union-attr]
    if not edges or edges[0] != d.edge:  # type: ignore[union-attr]
        raise fail(None, f"{key}.route", f"must start with its departure edge {d.edge!r}, "  # type: ignore
                   f"got {d.route!r}")
    total = road.path_length(edges, "its route")
    if isinstance(total, str):
        raise fail(None, f"{key}.route", total)
    if d.pos + p.speed * sc.duration > total:  # type: ignore[union-attr]
        raise fail(None, f"{key}.route", f"vehicle {p.vid!r} would run beyond the end of its "
                   f"route ({total:g} m) within the episode at its initial speed")


def check_geometry(sc: Scenario, road: Road, source: str, gap_source: str | None = None
                   ) -> None:
    """Every vehicle on an existing lane, on the road at t = 0 and, at its initial speed,
    for the whole episode; no two vehicles overlap at t = 0; the scenario's ``lane_width``
    is the network's. A violation is a :class:`ConfigError` naming ``source`` and the key
    (``gap_source`` instead of ``source`` for the dangerous vehicle's position)."""
    def fail(p: Placement | None, key: str, message: str) -> ConfigError:
        src = gap_source if p is not None and p.key == "dangerous" and gap_source else source
        return ConfigError(src, key, message)

    where = f"edge {road.edge!r} of {road.net_file}"
    ps = placements(sc)
    for p in ps:
        if p.depart is not None:  # on its own route
            _check_depart(p, sc, road, fail)
            continue
        if p.lane >= road.lanes:
            raise fail(None, f"{p.key}.lane", f"lane {p.lane} does not exist: {where} has "
                       f"{road.lanes} lane(s), 0 to {road.lanes - 1}")
        rear = p.front - p.vtype.length
        key = _position_key(p)
        if rear < 0.0:
            raise fail(p, key, f"vehicle {p.vid!r} would start with its rear at x = {rear:.2f} "
                       "m, before the road begins (move the ego forward: ego.position)")
        if p.front > road.length:
            raise fail(p, key, f"vehicle {p.vid!r} (front at x = {p.front:.2f} m) would depart "
                       f"beyond the end of {where} ({road.length:g} m), the route's first "
                       "edge, where every vehicle departs")
        end = p.front + p.speed * sc.duration
        if end > road.route_length:
            raise fail(p, key, f"vehicle {p.vid!r} (front at x = {p.front:.2f} m) would run "
                       f"beyond the end of route {', '.join(road.edges)} "
                       f"({road.route_length:g} m) at t = "
                       f"{(road.route_length - p.front) / p.speed:.2f} s at its initial speed; "
                       f"the episode lasts {sc.duration:g} s")
    for i, f in enumerate(sc.traffic.flows):
        if f.depart_lane.isdigit() and int(f.depart_lane) >= road.lanes:
            raise fail(None, f"traffic.flows.{i}.depart_lane", f"lane {f.depart_lane} does "
                       f"not exist: {where} has {road.lanes} lane(s)")
        if not f.depart_lane.isdigit() and f.depart_lane not in DEPART_LANES:
            raise fail(None, f"traffic.flows.{i}.depart_lane", f"must be a lane index or one "
                       f"of {', '.join(DEPART_LANES)}, got {f.depart_lane!r}")
        try:
            pos = float(f.depart_pos)
        except ValueError:  # a named position (base, random, ...): SUMO judges it
            pos = None
        if pos is not None and not 0.0 <= pos <= road.length:
            raise fail(None, f"traffic.flows.{i}.depart_pos", f"must put the flow's vehicles "
                       f"on the first edge of its route, {where} (0 to {road.length:g} m), "
                       f"got {f.depart_pos!r}")
        end = sc.duration if f.end is None else f.end
        if not f.begin < sc.duration:
            raise fail(None, f"traffic.flows.{i}.begin", f"must be before the episode's end "
                       f"({sc.duration:g} s), got {f.begin:g}")
        if not f.begin < end <= sc.duration:
            raise fail(None, f"traffic.flows.{i}.end", f"must be after begin ({f.begin:g} s) "
                       f"and at most the episode's end ({sc.duration:g} s), got {end:g}")
    for i, rf in enumerate(sc.traffic_files):
        if not Path(rf).is_file():
            raise fail(None, f"traffic.route_files.{i}", f"route file {rf} not found")
    for key, _, script in sc.scripts():
        for i, m in enumerate(script.manoeuvres):
            if m.type == "cut_out" and m.to_lane >= road.lanes:  # type: ignore[operator]
                raise fail(None, f"{key}.manoeuvres.{i}.to_lane", f"lane {m.to_lane} does not "
                           f"exist: {where} has {road.lanes} lane(s), 0 to {road.lanes - 1}")
    for i, p in enumerate(ps):
        for q in ps[:i]:
            same_edge = (p.depart.edge if p.depart else road.edge) == (
                q.depart.edge if q.depart else road.edge)
            if same_edge and p.lane == q.lane and p.front - p.vtype.length < q.front \
                    and q.front - q.vtype.length < p.front:
                raise fail(p, _position_key(p), f"vehicle {p.vid!r} overlaps {q.vid!r} at t = "
                           f"0 on lane {p.lane} (x {p.front - p.vtype.length:.2f} to "
                           f"{p.front:.2f} m against {q.front - q.vtype.length:.2f} to "
                           f"{q.front:.2f} m)")
    width = road.lane_widths[sc.ego.lane]
    if abs(width - sc.lane_width) > 1e-6:
        raise ConfigError(source, "lane_width", f"is {sc.lane_width:g} m, but the ego's lane "
                          f"{sc.ego.lane} of {where} is {width:g} m wide")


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
