"""The scenario schema: the dataclasses of a ``scenario.yaml`` (vehicle types, the ego, the
dangerous vehicle and its script, further scripted and background vehicles, SUMO's traffic).

Geometry: the road is straight along +x from x = 0, lanes are numbered from the right (0).
Positions are front-bumper positions on the road (m); ``offset`` of a background vehicle is
its front bumper relative to the ego's front bumper at t = 0 (positive = ahead).
``d_gap`` is the bumper-to-bumper gap from the ego's front to the dangerous vehicle's rear at
the moment its manoeuvre starts, assuming both keep their initial speeds until then.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

from warnsim.config import ConfigError, Where, build_dataclass, to_plain, type_name
from warnsim.config.loader import setting as _f
from warnsim.manoeuvre_types import LANE_CHANGES, SUBLANE
from warnsim.scenario.families import ProtocolCase
from warnsim.scenario.geometry import check_geometry
from warnsim.scenario.script import (
    MAX_SPEED,
    MAX_STEPS,
    Manoeuvre,
    Script,
    build_scripted,
    check_script_speeds,
)
from warnsim.sumo.network import read_road

MAX_LATERAL = 5.0
"""m: the largest lateral offset of a scripted vehicle from its lane's centre (a lane is at
most about 5 m wide; the geometry check holds it to half the lane's width)."""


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
class DangerousSpec:
    """The vehicle whose ``d_gap`` is swept, with its script (``manoeuvres``, or the older
    single ``manoeuvre``)."""

    speed: float = _f(12.0, "initial speed, m/s", lo=0.0, hi=MAX_SPEED)
    lane: int = _f(0, "initial lane", lo=0)
    d_gap: float = _f(13.5, "bumper gap to the ego when its first manoeuvre starts if that "
                            "has a start time, else at t = 0, m; negative (alongside or "
                            "behind) only in another lane than the ego's")
    vtype: str = _f("car", "vehicle type id")
    manoeuvres: Script = field(
        default_factory=lambda: Script((Manoeuvre("brake", 0.0, 8.0, 8.0),)),
        metadata={"doc": "the scripted manoeuvres, run in order"})
    lateral_offset: float = _f(0.0, "its centre's offset from its lane's centre at t = 0, m, "
                               "left positive (SUMO departPosLat; kept while it keeps its lane)",
                               lo=-MAX_LATERAL, hi=MAX_LATERAL)

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> DangerousSpec:
        return build_scripted(cls, value, where)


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
    lateral_offset: float = _f(0.0, "its centre's offset from its lane's centre at t = 0, m, "
                               "left positive (SUMO departPosLat; kept while it keeps its lane)",
                               lo=-MAX_LATERAL, hi=MAX_LATERAL)

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> ScriptedSpec:
        return build_scripted(cls, value, where)


def _items(value: Any, where: Where, what: str, build: Any, id_label: str | None = None
           ) -> tuple[Any, ...]:
    """A YAML list (``null``: empty) whose items ``build(item, where)`` makes; with
    ``id_label``, every item's ``id`` is unique and not ``ego`` or ``dangerous``."""
    if value is None:
        return ()
    if not isinstance(value, list):
        raise where.error(f"must be a list of {what}, got {type_name(value)}")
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
                          lambda item, w: build_dataclass(BackgroundSpec, item, w), "id"))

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
                              f"{type_name(value)}")
        for key in value:
            if key not in cls.KEYS:
                raise where.child(str(key)).error(f"unknown key; allowed: {', '.join(cls.KEYS)}")
        flows = _items(value.get("flows"), where.child("flows"), "flows",
                       lambda item, w: build_dataclass(FlowSpec, item, w), "flow id")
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
            raise where.error(f"must be a non-empty mapping of type ids, got {type_name(value)}")
        return cls(tuple((str(k), build_dataclass(VehicleType, v, where.child(str(k))))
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
    notes: tuple[str, ...] = field(default=(), compare=False,
                                   metadata={"doc": "internal", "internal": True})
    """What an OpenSCENARIO import did not replay or estimated (the ego's own actions and
    controllers, the stop trigger's time), each one phrase."""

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
        d = self.dangerous
        if not math.isfinite(d.d_gap) or (d.d_gap < 0 and d.lane == self.ego.lane):
            raise ConfigError("scenario", "dangerous.d_gap", f"must be a finite number >= 0 "
                              f"m in the ego's lane (negative only in another lane: alongside "
                              f"or behind), got {d.d_gap!r}")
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
                if m.type in LANE_CHANGES:
                    durations.add(m.duration)
            changes = [m for m in script.manoeuvres if m.type in LANE_CHANGES]
            if changes and changes[0].type == "cut_in" and lane == self.ego.lane:
                raise ConfigError("scenario", f"{key}.lane", f"a cut_in starts in another lane "
                                  f"than the ego's (ego.lane = {self.ego.lane})")
        offsets = [key for key, _, script in self.scripts()
                   if any(m.type in SUBLANE for m in script.manoeuvres)]
        if offsets and durations:
            raise ConfigError("scenario", f"{offsets[0]}.manoeuvres", "a lane_offset and a "
                              "cut_in or cut_out in one scenario: SUMO's sublane model (the "
                              "lane_offset's) and its continuous lane change "
                              "(lanechange.duration) exclude each other")
        if len(durations) > 1:
            raise ConfigError("scenario", "dangerous.manoeuvres", "every cut_in and cut_out of "
                              "a scenario takes the same duration (SUMO's lanechange.duration "
                              f"is one for all vehicles), got "
                              f"{sorted(durations, key=lambda d: d or 0.0)}")

    def check_speeds(self) -> None:
        """Each script's brakes and accelerates against the speed they begin at (see
        :func:`check_script_speeds`): checked by the loader, not here, so that a program may build
        a scene's scenario with any script (the runner's rule then holds at run time)."""
        speeds = [self.dangerous.speed, *(v.speed for v in self.scripted.vehicles)]
        for (key, _, script), speed in zip(self.scripts(), speeds, strict=True):
            check_script_speeds(key, speed, script)

    def scripts(self) -> list[tuple[str, int, Script]]:
        """(scenario key, initial lane, script) of every scripted vehicle, dangerous first."""
        return [("dangerous", self.dangerous.lane, self.dangerous.manoeuvres),
                *((f"scripted.{i}", v.lane, v.manoeuvres)
                  for i, v in enumerate(self.scripted.vehicles))]

    @property
    def sublane(self) -> bool:
        """Whether SUMO runs its sublane model: a script moves a vehicle sideways
        (``lane_offset``), or a vehicle starts off its lane's centre (``lateral_offset``) in a
        scenario without lane changes -- without the sublane model SUMO would count two
        vehicles of one lane as touching whatever their lateral gap. (With a ``cut_in`` or
        ``cut_out``, SUMO's continuous lane change, it cannot: such offsets are kept, but a
        vehicle beside them in the lane touches them.)"""
        moves = any(m.type in SUBLANE for _, _, script in self.scripts()
                    for m in script.manoeuvres)
        offset = bool(self.dangerous.lateral_offset) or any(
            v.lateral_offset for v in self.scripted.vehicles)
        return moves or (offset and self.lane_change_duration is None)

    @property
    def lane_change_duration(self) -> float | None:
        """The duration of the scenario's lane changes (s), ``None`` when it has none."""
        for _, _, script in self.scripts():
            for m in script.manoeuvres:
                if m.type in LANE_CHANGES:
                    return m.duration
        return None

    @functools.cached_property
    def sumocfg_path(self) -> Path:
        """The SUMO configuration's path (kept: the closed loop reads it every episode)."""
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
