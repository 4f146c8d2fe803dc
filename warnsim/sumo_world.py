"""The SUMO adapter: the only module of warnsim that imports libsumo.

SUMO is the world. It is started with:

- ``--step-method.ballistic true``: the ego's position advances by ``(v + v') / 2 * dt``,
  exactly as :func:`warnsim.dynamics.step` predicts;
- ``--collision.action warn --collision.mingap-factor 0``: only physical contact counts as a
  collision, and collided vehicles stay where they are (the episode ends at the first one);
- ``--time-to-teleport -1``: no vehicle is ever teleported away;
- ``--lanechange.duration D`` for a cut-in of duration D: a continuous lateral movement;
- ``--seed``: from the episode's seed, so SUMO's own randomness (none by default: every
  vehicle type has ``speedDev 0``) is reproducible too.

Every vehicle is written into a per-episode additional file with ``insertionChecks="none"``,
so it is inserted at its exact position and speed even when that is unsafe. The ego has speed
mode 0 and lane-change mode 0: its speed is set every step and followed exactly. The dangerous
vehicle is scripted the same way; background vehicles drive with SUMO's IDM, lane changes off.

libsumo runs one simulation per process and is not thread-safe (eclipse-sumo/sumo #7694,
#12475): a process holds at most one open :class:`SumoWorld`.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from xml.sax.saxutils import quoteattr

import libsumo
import numpy as np

from warnsim.network import read_road
from warnsim.scenario import Placement, Scenario, VehicleType, placements
from warnsim.scene import DANGEROUS, EGO, Scene, trigger_view
from warnsim.script import ScriptRunner

_VARS = (libsumo.constants.VAR_POSITION, libsumo.constants.VAR_SPEED,
         libsumo.constants.VAR_ACCELERATION, libsumo.constants.VAR_LANE_INDEX,
         libsumo.constants.VAR_SPEED_LAT)

_open_world: SumoWorld | None = None


class SumoError(RuntimeError):
    """SUMO could not start or refused a scenario; the message says which file and why."""


def _vtype_xml(vid: str, t: VehicleType, max_speed: float) -> str:
    return (f'    <vType id={quoteattr(vid)} length="{t.length!r}" width="{t.width!r}" '
            f'minGap="{t.min_gap!r}" accel="{t.accel!r}" decel="{t.decel!r}" '
            f'emergencyDecel="{t.emergency_decel!r}" tau="{t.tau!r}" carFollowModel="IDM" '
            f'delta="{t.delta!r}" maxSpeed="{max_speed!r}" speedFactor="1" speedDev="0"/>\n')


def _vehicle_xml(vid: str, vtype: str, lane: int, pos: float, speed: float) -> str:
    return (f'    <vehicle id={quoteattr(vid)} type={quoteattr(vtype)} route="road" depart="0" '
            f'departLane="{lane}" departPos="{pos!r}" departSpeed="{speed!r}" '
            f'insertionChecks="none"/>\n')


class SumoWorld:
    """One SUMO simulation of one scenario episode. Use as a context manager.

    ``reset()`` starts SUMO and inserts every vehicle (the scene is then at t = 0);
    ``advance(ego_speed)`` sets the ego's speed for the coming step, runs the dangerous
    vehicle's script and steps SUMO once. ``close()`` always closes the simulation.
    """

    def __init__(self, scenario: Scenario, seed: int, workdir: str | os.PathLike | None = None,
                 extra_args: Sequence[str] = ()) -> None:
        self.sc = scenario
        self.extra_args = list(extra_args)
        self.seed = int(seed) % (2**31 - 1)
        self.dt = scenario.step_length
        self._tmp = None if workdir else tempfile.TemporaryDirectory(prefix="warnsim-")
        self.workdir = Path(workdir) if workdir else Path(self._tmp.name)  # type: ignore[union-attr]
        self.k = 0
        self.started = False
        self.collisions: list[tuple[str, str, str]] = []
        self._lane_change_sent = False

    # ------------------------------------------------------------------ lifecycle
    def __enter__(self) -> SumoWorld:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _write_vehicles(self, init: list[Placement] | None = None) -> Path:
        """The per-episode route file (the scenario's geometry was checked when it loaded)."""
        init = placements(self.sc) if init is None else init
        lines = ['<?xml version="1.0" encoding="UTF-8"?>\n<routes>\n']
        for p in init:
            lines.append(_vtype_xml(f"__{p.vid}", p.vtype, p.max_speed))
        for p in init:
            lines.append(_vehicle_xml(p.vid, f"__{p.vid}", p.lane, p.front, p.speed))
        lines.append("</routes>\n")
        path = self.workdir / "vehicles.rou.xml"
        path.write_text("".join(lines))
        return path

    def args(self, vehicles: Path) -> list[str]:
        # the sumocfg's own route files define the route; read (and checked) with the scenario
        road = read_road(self.sc.sumocfg_path, str(self.sc.sumocfg_path))
        routes = ",".join([*road.route_files, str(vehicles)])
        args = ["sumo", "-c", str(self.sc.sumocfg_path), "--route-files", routes,
                "--step-length", repr(self.dt), "--step-method.ballistic", "true",
                "--collision.action", "warn", "--collision.mingap-factor", "0",
                "--time-to-teleport", "-1", "--seed", str(self.seed),
                "--no-step-log", "true", "--no-warnings", "true", "--duration-log.disable", "true"]
        duration = self.sc.lane_change_duration
        if duration is not None:
            args += ["--lanechange.duration", repr(duration)]
        return args + self.extra_args

    def reset(self) -> Scene:
        global _open_world
        if _open_world is not None and _open_world is not self:
            raise SumoError("one SUMO simulation per process: close the other SumoWorld first")
        init = placements(self.sc)
        vehicles = self._write_vehicles(init)
        try:
            libsumo.start(self.args(vehicles))
        except libsumo.TraCIException as exc:
            raise SumoError(f"SUMO refused {self.sc.sumocfg_path}: {exc}") from None
        _open_world = self
        self.started = True
        libsumo.simulationStep()  # inserts every vehicle at its departPos: the scene at t = 0
        ids = libsumo.vehicle.getIDList()
        expected = {p.vid for p in init}
        if set(ids) != expected:
            raise SumoError(f"{self.sc.name}: SUMO inserted {sorted(ids)}, expected "
                            f"{sorted(expected)}")
        sc = self.sc
        self._runners = [ScriptRunner(DANGEROUS, sc.dangerous.manoeuvres.manoeuvres,
                                      sc.dangerous.speed, sc.ego.lane, self.dt),
                         *(ScriptRunner(v.id, v.manoeuvres.manoeuvres, v.speed, sc.ego.lane,
                                        self.dt) for v in sc.scripted.vehicles)]
        speed_controlled = {EGO, *(r.vid for r in self._runners)}
        for vid in ids:
            libsumo.vehicle.subscribe(vid, _VARS)
            if vid in speed_controlled:
                libsumo.vehicle.setSpeedMode(vid, 0)
            libsumo.vehicle.setLaneChangeMode(vid, 0)
        edge = libsumo.vehicle.getRoadID(EGO)
        self._lane_y = [libsumo.lane.getShape(f"{edge}_{i}")[0][1]
                        for i in range(libsumo.edge.getLaneNumber(edge))]
        self._lane_ys = tuple(self._lane_y)
        self._ids = tuple(p.vid for p in init if p.vid != EGO)
        types = {p.vid: p.vtype for p in init}
        self._len = np.array([types[v].length for v in self._ids])
        self._wid = np.array([types[v].width for v in self._ids])
        self._ego_len = types[EGO].length
        self.k = 0
        self.collisions = []
        self._scene = self.scene()
        return self._scene

    def close(self) -> None:
        global _open_world
        if self.started:
            self.started = False
            _open_world = None
            libsumo.close()
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None

    # ------------------------------------------------------------------ stepping
    @property
    def t(self) -> float:
        return self.k * self.dt

    def scene(self) -> Scene:
        """Read every vehicle in one pass (subscriptions) into a :class:`Scene`."""
        res = libsumo.vehicle.getAllSubscriptionResults()
        if len(res) != len(self._ids) + 1:
            gone = sorted({EGO, *self._ids} - set(res))
            raise SumoError(f"{self.sc.name}: vehicle(s) {', '.join(gone)} left the network at "
                            f"t = {self.t:.2f} s (the road ended: shorten the scenario's "
                            "duration or start the vehicles further back)")
        pos, spd, acc, lane, lat = _VARS
        ego = res[EGO]
        n = len(self._ids)
        s, v, a, y, vy, ln = (np.empty(n) for _ in range(6))
        for i, vid in enumerate(self._ids):
            r = res[vid]
            s[i], y[i] = r[pos]
            v[i], a[i], ln[i], vy[i] = r[spd], r[acc], r[lane], r[lat]
        return Scene(t=self.t, ego_s=ego[pos][0], ego_v=ego[spd], ego_a=ego[acc],
                     ego_y=ego[pos][1], ego_lane=int(ego[lane]), ego_length=self._ego_len,
                     ego_lane_y=self._lane_y[int(ego[lane])], lane_width=self.sc.lane_width,
                     ids=self._ids, s=s, v=v, a=a, y=y, vy=vy, lane=ln.astype(int),
                     length=self._len, width=self._wid, lane_ys=self._lane_ys,
                     scripts=tuple((r.vid, r.state) for r in self._runners))

    def _script(self) -> None:
        """Every scripted vehicle's command for the coming step, from the scene at its start."""
        view = trigger_view(self._scene)
        for r in self._runners:
            cmd = r.step(self.t, view)
            if cmd.lane_change is not None:
                libsumo.vehicle.changeLane(r.vid, cmd.lane_change, self.sc.duration + 1.0)
            libsumo.vehicle.setSpeed(r.vid, cmd.speed)

    def advance(self, ego_speed: float) -> Scene:
        """Set the ego's speed for the coming step (m/s), run the scripts, step SUMO, return
        the new scene."""
        libsumo.vehicle.setSpeed(EGO, float(ego_speed))
        self._script()
        libsumo.simulationStep()
        self.k += 1
        for c in libsumo.simulation.getCollisions():
            if EGO in (c.collider, c.victim):
                self.collisions.append((c.collider, c.victim, c.type))
        self._scene = self.scene()
        return self._scene

    @property
    def ego_collided(self) -> bool:
        return bool(self.collisions)



__all__ = ["DANGEROUS", "EGO", "SumoError", "SumoWorld"]
