"""The SUMO adapter: the only module of warnsim that imports libsumo.

The scene is in the ego's **route coordinates**, read from SUMO's own lane coordinates:
``s`` is the distance along the ego's route (the edges before the vehicle's, and the
junction lane between them, plus its lane position), ``y`` the lateral offset from the
right edge of the route's first edge (the centre of the vehicle's lane, from the lane
widths, plus SUMO's lateral position in the lane); where the lane count changes between two
edges, the lanes that a connection joins line up (a lane added on the right shifts the next
edge's lanes by its width). A curved or multi-edge road therefore gives the same gaps,
speeds and in-path decisions as a straight one (tested: the paper's scenarios on an arc
reproduce the straight road's episodes), and no part of warnsim past this module knows the
geometry. An edge that leads into the route (an on-ramp) has route coordinates too, counted
back from where it joins, its lanes lined up with those they join; a vehicle further off
the route has none: a :class:`SumoError` names it. SUMO's own traffic (a scenario's
``traffic``) comes and goes: the scene holds whichever of its vehicles are on the road.

SUMO is the world. It is started with:

- ``--step-method.ballistic true``: the ego's position advances by ``(v + v') / 2 * dt``,
  exactly as :func:`warnsim.dynamics.step` predicts;
- ``--collision.action warn --collision.mingap-factor 0``: only physical contact counts as a
  collision, and collided vehicles stay where they are (the episode ends at the first one);
- ``--time-to-teleport -1``: no vehicle is ever teleported away;
- ``--lanechange.duration D`` for a cut-in of duration D: a continuous lateral movement;
- ``--lateral-resolution`` (:data:`LATERAL_RESOLUTION`) instead in a scenario with a
  ``lane_offset``: SUMO's sublane model, in which ``vehicle.changeSublane`` moves a vehicle
  sideways by the script's amount each step (its type's lateral speed and acceleration limits
  raised so that they never cut it);
- ``--seed``: from the episode's seed, so SUMO's own randomness (a scenario's traffic: its
  insertions, the speed factors a flow draws, lane changes; the scenario's own vehicles
  draw nothing, their types have ``speedDev 0``) is reproducible too.

Every vehicle is inserted with ``insertionChecks="none"``, at its exact position and speed
even when that is unsafe: written into a per-episode route file, or -- in the simulation a
process keeps between episodes (:class:`SharedSimulation`, the default wherever it serves)
-- added with ``vehicle.add`` under ``--insertion-checks none``. The ego has speed mode 0 and
lane-change mode 0: its speed is set every step and followed exactly. The dangerous vehicle
is scripted the same way; background vehicles drive with SUMO's IDM, lane changes off.

libsumo runs one simulation per process and is not thread-safe (eclipse-sumo/sumo #7694,
#12475): a process holds at most one open libsumo :class:`SumoWorld`, and at most one shared
simulation (:func:`release_shared` closes it; it closes at exit).

Backends: ``libsumo`` (default: SUMO inside this process) or ``traci`` (the ``sumo`` binary,
or ``sumo-gui`` to watch, from the ``eclipse-sumo`` package, driven over a socket). Both run
the same SUMO and exchange doubles exactly, so an episode gives the same bytes with either
(tested); TraCI costs a process start and a round trip per call (``warnsim bench episode``).
In the GUI the ego takes the current warning's colour, highlighted when one is issued.
"""

from __future__ import annotations

import operator
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any, cast
from xml.sax.saxutils import quoteattr

import libsumo
import numpy as np

from warnsim.scenario.geometry import Placement, placements
from warnsim.scenario.script import MAX_SPEED
from warnsim.scenario.spec import Scenario
from warnsim.scene import EGO, Scene, make_scene
from warnsim.script import Command
from warnsim.scripted import Scripts
from warnsim.sumo import direct
from warnsim.sumo.launch import (
    BACKENDS,
    WARNING_COLOURS,
    Connection,
    SumoError,
    how_it_ended,
    lost_errors,
)
from warnsim.sumo.network import ROUTE_ID, read_road
from warnsim.sumo.routes import ROUTE_FRAMES, route_frame, vehicle_xml, vtype_xml
from warnsim.sumo.shared import SharedSimulation, fresh_reason, release_shared

_VARS = (libsumo.constants.VAR_LANEPOSITION, libsumo.constants.VAR_SPEED,
         libsumo.constants.VAR_ACCELERATION, libsumo.constants.VAR_LANE_INDEX,
         libsumo.constants.VAR_SPEED_LAT, libsumo.constants.VAR_LANEPOSITION_LAT,
         libsumo.constants.VAR_ROAD_ID)

_READ = operator.itemgetter(*_VARS)
"""A vehicle's subscription results as a tuple in :data:`_VARS` order (one C call)."""

_open_world: SumoWorld | None = None
EGO_ROUTE = "__ego_route"
LATERAL_RESOLUTION = 0.1
"""m: SUMO's sublane width (``--lateral-resolution``) in a scenario with a ``lane_offset``:
finer than any offset the scripts ask for, so that ``changeSublane`` moves a vehicle by
exactly the commanded amount each step (tested)."""


def _placements(sc: Scenario) -> list[Placement]:
    """``placements(sc)``, kept per scenario object (a scenario is immutable; a sweep's
    episodes of one cell share theirs): a new list of the same placements."""
    hit = _PLACED.get(id(sc))
    if hit is None or hit[0] is not sc:
        if len(_PLACED) >= 64:
            _PLACED.clear()
        hit = _PLACED[id(sc)] = (sc, tuple(placements(sc)))
    return list(hit[1])


_PLACED: dict[int, tuple[Scenario, tuple[Placement, ...]]] = {}


class SumoWorld:
    """One SUMO simulation of one scenario episode. Use as a context manager.

    ``reset()`` starts SUMO (or, with ``reuse``, takes the process's shared simulation: see
    :class:`SharedSimulation`; :attr:`reusing` says whether it does) and inserts every
    vehicle (the scene is then at t = 0);
    ``advance(ego_speed)`` sets the ego's speed for the coming step, runs the dangerous
    vehicle's script and steps SUMO once. ``close()`` ends the episode: it closes the
    simulation, or empties the shared one for the next episode (and closes it when the episode
    ended in an error).
    """

    def __init__(self, scenario: Scenario, seed: int, workdir: str | os.PathLike | None = None,
                 extra_args: Sequence[str] = (), backend: str = "libsumo", gui: bool = False,
                 gui_delay_ms: float = 100.0, reuse: bool = True) -> None:
        if backend not in BACKENDS:
            raise ValueError(f"unknown backend {backend!r}; allowed: {', '.join(BACKENDS)}")
        if gui and backend != "traci":
            raise ValueError("the GUI needs backend traci")
        self.backend = backend
        self.gui = gui
        self.gui_delay_ms = gui_delay_ms
        self.api: Any = libsumo  # the connection's API (read every step)
        self.conn: Connection | None = None  # the simulation this episode runs in
        self._own: Connection | None = None  # one started for this episode alone
        self.sc = scenario
        self.extra_args = list(extra_args)
        self.seed = int(seed) % (2**31 - 1)
        self.dt = scenario.step_length
        self._workdir = Path(workdir) if workdir else None
        self._tmp: tempfile.TemporaryDirectory[str] | None = None
        self.k = 0
        self.started = False
        self.collisions: list[tuple[str, str, str]] = []
        self.scripts = Scripts(())  # the scripted vehicles' runners, made at reset
        self._direct: direct.DirectReader | None = None  # the scene's read, made at reset
        # the sumocfg's own route files define the route; read (and checked) with the scenario
        self.road = read_road(scenario.sumocfg_path, str(scenario.sumocfg_path), scenario.route)
        self.fresh_reason = fresh_reason(scenario, self.extra_args, gui, reuse, self.road)
        """Why this episode gets a SUMO of its own (``None``: it runs in the shared one)."""
        self.reusing = self.fresh_reason is None
        """Whether this episode runs in the process's :class:`SharedSimulation` (kept
        running between episodes) rather than in a SUMO started for it alone."""

    @property
    def workdir(self) -> Path:
        """Where the per-episode route file goes: the given directory, else a temporary one
        made on first use (an episode in the shared simulation writes none)."""
        if self._workdir is None:
            self._tmp = tempfile.TemporaryDirectory(prefix="warnsim-")
            self._workdir = Path(self._tmp.name)
        return self._workdir

    # ------------------------------------------------------------------ lifecycle
    def __enter__(self) -> SumoWorld:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, *exc: object) -> None:
        self.close(discard=exc_type is not None)

    def _routes_xml(self, init: list[Placement], vehicles: bool = True) -> str:
        """The per-episode route file: the vehicle types and routes, then (``vehicles``) the
        vehicles and the flows (the scenario's geometry was checked when it loaded)."""
        lines = ['<?xml version="1.0" encoding="UTF-8"?>\n<routes>\n']
        if self.sc.route is not None:  # the scenario's own route for the ego's
            lines.append(f'    <route id="{EGO_ROUTE}" edges={quoteattr(self.sc.route)}/>\n')
        for p in init:
            lines.append(vtype_xml(f"__{p.vid}", p.vtype, p.max_speed,
                                   sublane=self.sc.sublane))
        for p in init:
            if p.depart is not None:  # its own route, from an edge of its own
                lines.append(f'    <route id={quoteattr(self._route_of(p))} '
                             f'edges={quoteattr(" ".join(p.depart.edges))}/>\n')
            if vehicles:
                lines.append(vehicle_xml(p.vid, f"__{p.vid}", p.lane, p.front, p.speed,
                                          self._route_of(p), p.lat))
        for f in self.sc.traffic.flows if vehicles else ():
            lines.append(vtype_xml(f"__flow_{f.id}", self.sc.vehicle_types[f.vtype],
                                    f.desired_speed or MAX_SPEED, f.speed_factor))
            end = self.sc.duration if f.end is None else f.end
            lines.append(f'    <flow id={quoteattr(f.id)} type="__flow_{f.id}" '
                         f'route="{self._route_of(None)}" '
                         f'begin="{f.begin!r}" end="{end!r}" vehsPerHour="{f.vehs_per_hour!r}" '
                         f'departLane={quoteattr(f.depart_lane)} '
                         f'departSpeed={quoteattr(f.depart_speed)} '
                         f'departPos={quoteattr(f.depart_pos)}/>\n')
        lines.append("</routes>\n")
        return "".join(lines)

    def _route_of(self, p: Placement | None) -> str:
        """The route id a vehicle is written on: its own (``depart``), else the ego's."""
        if p is not None and p.depart is not None:
            return f"__route_{p.vid}"
        return ROUTE_ID if self.sc.route is None else EGO_ROUTE

    def _write_vehicles(self, init: list[Placement] | None = None) -> Path:
        """The per-episode route file, written into the work directory."""
        init = placements(self.sc) if init is None else init
        path = self.workdir / "vehicles.rou.xml"
        path.write_text(self._routes_xml(init))
        return path

    def args(self, vehicles: Path) -> list[str]:
        routes = ",".join([*self.road.route_files, *self.sc.traffic_files, str(vehicles)])
        args = ["sumo", "-c", str(self.sc.sumocfg_path), "--route-files", routes,
                "--step-length", repr(self.dt), "--step-method.ballistic", "true",
                "--collision.action", "warn", "--collision.mingap-factor", "0",
                "--time-to-teleport", "-1", "--seed", str(self.seed),
                "--no-step-log", "true", "--no-warnings", "true", "--duration-log.disable", "true"]
        duration = self.sc.lane_change_duration
        if duration is not None:
            args += ["--lanechange.duration", repr(duration)]
        if self.sc.sublane:
            args += ["--lateral-resolution", repr(LATERAL_RESOLUTION)]
        return args + self.extra_args

    def reset(self) -> Scene:
        global _open_world
        if _open_world is not None and _open_world is not self:
            raise SumoError("one SUMO simulation per process: close the other SumoWorld first")
        init = _placements(self.sc)
        if self.reusing and SharedSimulation.busy():  # TraCI: another world's episode
            self.reusing = False
            self.fresh_reason = "another world's episode is running in the shared simulation"
        if self.reusing:
            conn = SharedSimulation.attach(self, init)
        else:
            vehicles = self._write_vehicles(init)
            if Connection.runs_in_process(self.backend):  # one simulation in the process
                release_shared()
            conn = self._own = Connection.start(self.backend, self.args(vehicles),
                                                str(self.sc.sumocfg_path), self.gui,
                                                self.gui_delay_ms)
        self.conn, self.api = conn, conn.api
        if conn.in_process:
            _open_world = self
        self.started = True
        try:
            return self._first_scene(init)
        except lost_errors() as exc:
            raise self._lost(exc, starting=True) from None

    def _first_scene(self, init: list[Placement]) -> Scene:
        """The first step (every vehicle inserted) and the scene at t = 0."""
        api = self.api
        api.simulationStep()  # inserts every vehicle at its departPos: the scene at t = 0
        ids = api.vehicle.getIDList()
        expected = {p.vid for p in init}
        if not expected <= set(ids):
            raise SumoError(f"{self.sc.name}: SUMO inserted {sorted(ids)}, expected "
                            f"{sorted(expected)}")
        traffic = [vid for vid in ids if vid not in expected]  # inserted by the flows
        ids = [p.vid for p in init]
        self.scripts = Scripts.of(self.sc, self.dt)
        speed_controlled = {EGO, *self.scripts.vids}
        self._offsets, self._lane_centres = self._route_frame(api)
        self._ids = tuple(p.vid for p in init if p.vid != EGO)
        self._placed = frozenset(self._ids)
        # one C call a step reads the scene (warnsim.sumo.direct); SUMO's own traffic, whose
        # vehicles come and go, and TraCI read through subscriptions (the same values)
        self._direct = None
        if (self.conn is not None and self.conn.in_process and not self.sc.traffic.active
                and not traffic):
            edges = list(self._offsets)
            self._direct = direct.reader((EGO, *self._ids), edges,
                                         [self._offsets[e] for e in edges],
                                         [self._lane_centres[e] for e in edges])
        for vid in ids:
            if self._direct is None:
                api.vehicle.subscribe(vid, _VARS)
            if vid in speed_controlled:
                api.vehicle.setSpeedMode(vid, 0)
            api.vehicle.setLaneChangeMode(vid, 0)
        types = {p.vid: p.vtype for p in init}
        self._len = np.array([types[v].length for v in self._ids])
        self._wid = np.array([types[v].width for v in self._ids])
        self._ego_len = types[EGO].length
        self._add_traffic(traffic)
        self._traffic = self.sc.traffic.active  # read every step
        self.k = 0
        self.collisions = []
        return self.scene()

    def _add_traffic(self, vids: Sequence[str]) -> None:
        """Subscribe to vehicles SUMO inserted by itself (flows, route files)."""
        if not vids:
            return
        api = self.api
        for vid in vids:
            api.vehicle.subscribe(vid, _VARS)
            if not self.sc.traffic.lane_change:
                api.vehicle.setLaneChangeMode(vid, 0)
        self._ids = (*self._ids, *vids)
        self._len = np.append(self._len, [api.vehicle.getLength(v) for v in vids])
        self._wid = np.append(self._wid, [api.vehicle.getWidth(v) for v in vids])

    def _sync_traffic(self) -> None:
        """After a step: the vehicles SUMO inserted join the scene, those that arrived leave
        it (only SUMO's own traffic may leave: a scenario vehicle leaving is an error)."""
        api = self.api
        gone = set(api.simulation.getArrivedIDList()) - self._placed
        if gone:
            keep = [i for i, v in enumerate(self._ids) if v not in gone]
            self._ids = tuple(self._ids[i] for i in keep)
            self._len, self._wid = self._len[keep], self._wid[keep]
        self._add_traffic([v for v in api.simulation.getDepartedIDList()
                           if v not in self._placed])

    def _route_frame(self, api: Any) -> tuple[dict[str, float], dict[str, tuple[float, ...]]]:
        """The route frame of the ego's route, read from SUMO once per network and route in a
        process (cached: it depends on nothing else)."""
        route = tuple(api.vehicle.getRoute(EGO))
        net = self.road.net_file
        key = (net, os.stat(net).st_mtime_ns, route)
        frame = ROUTE_FRAMES.get(key)
        if frame is None:
            frame = ROUTE_FRAMES[key] = route_frame(api, list(route))
        return frame

    def _lost(self, exc: BaseException, starting: bool = False) -> BaseException:
        """The error to raise for ``exc``, raised by a TraCI call: over TraCI, the SUMO
        process ended (killed, crashed, sumo-gui closed): a :class:`SumoError` saying
        when and how, with what it wrote on stderr; otherwise ``exc`` itself. ``starting``:
        in the first step, where SUMO quits on an error of its input (an output file it
        cannot open) as libsumo refuses to start."""
        shared = SharedSimulation.current
        conn = (shared.conn if shared is not None else None) if self.reusing else self._own
        proc = conn.proc if conn is not None else None
        if proc is None:  # libsumo: nothing was lost but the call
            return exc
        how, err = how_it_ended(proc)
        if starting and proc.returncode is not None and proc.returncode > 0 and err:
            return SumoError(f"SUMO refused {self.sc.sumocfg_path}: {err}")
        exe = Path(str(cast("list[str]", proc.args)[0])).name
        return SumoError(f"{self.sc.name}: the {exe} process ended "
                         f"at t = {self.t:.2f} s ({how})" + (f": {err}" if err else ""))

    def show_warning(self, warning: str) -> None:
        """In sumo-gui: the ego's colour says the last warning; a new one highlights it."""
        if not self.gui or not self.started:
            return
        if warning != "none":
            try:
                self.api.vehicle.setColor(EGO, WARNING_COLOURS[warning])
                self.api.vehicle.highlight(EGO, WARNING_COLOURS[warning], -1, 255, 0.5, 0)
            except lost_errors() as exc:
                raise self._lost(exc) from None

    def close(self, discard: bool = False) -> None:
        """End the episode. A shared simulation is emptied and kept for the next episode
        (``discard``: closed, e.g. after an error left it in an unknown state)."""
        global _open_world
        error: BaseException | None = None
        self._direct = None  # the library's binding may be another world's from now on
        if self.started:
            self.started = False
            if _open_world is self:
                _open_world = None
            if self.reusing and not discard:
                SharedSimulation.detach()
            elif self.reusing:
                release_shared()
            elif self._own is not None:
                try:
                    self._own.close()  # SUMO writes the ends of its outputs
                except lost_errors() as exc:
                    if not discard:  # the episode's own error, if any, says it already
                        error = self._lost(exc)
        if self._own is not None:
            self._own.reap()
            self._own = None
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None
            self._workdir = None
        if error is not None:
            raise error

    # ------------------------------------------------------------------ stepping
    @property
    def t(self) -> float:
        return self.k * self.dt

    def scene(self) -> Scene:
        """Read every vehicle in one pass (one C call, :mod:`warnsim.sumo.direct`, else
        subscriptions) into a :class:`Scene`."""
        if self._direct is not None:
            return self._direct_scene(self._direct.read())
        res = self.api.vehicle.getAllSubscriptionResults()
        ids, lengths, widths = self._ids, self._len, self._wid
        if len(res) != len(ids) + 1:
            gone = sorted({EGO, *self._placed} - set(res))
            if gone:
                raise SumoError(f"{self.sc.name}: vehicle(s) {', '.join(gone)} left the "
                                f"network at t = {self.t:.2f} s (the road ended: shorten the "
                                "scenario's duration or start the vehicles further back)")
            keep = [i for i, vid in enumerate(ids) if vid in res]  # traffic not yet read
            ids = tuple(ids[i] for i in keep)
            lengths, widths = lengths[keep], widths[keep]
        offsets, centres = self._offsets, self._lane_centres
        # one pass over the vehicles into one array (its rows the scene's s, y, v, a, vy)
        flat: list[float] = []
        lanes: list[int] = []
        for vid in ids:
            p, v, a, li, vy, py, edge = _READ(res[vid])
            if edge not in offsets:
                self._off_route(vid, edge)
            li = int(li)
            flat += (offsets[edge] + p, centres[edge][li] + py, v, a, vy)
            lanes.append(li)
        rows = np.array(flat, dtype=float).reshape(len(lanes), 5).T.copy()
        p, v, a, li, _, py, edge = _READ(res[EGO])
        if edge not in offsets:
            self._off_route(EGO, edge)
        ego_li = int(li)
        ego_lanes = centres[edge]
        return make_scene(self.t, offsets[edge] + p, v, a, ego_lanes[ego_li] + py, ego_li,
                          self._ego_len, ego_lanes[ego_li], self.sc.lane_width, ids, rows[0],
                          rows[2], rows[3], rows[1], rows[4], np.array(lanes, dtype=int),
                          lengths, widths, ego_lanes, self.scripts.states())

    def _direct_scene(self, bad: int) -> Scene:
        """The :class:`Scene` of the direct read's buffers (the same floats, arrays and
        order as the subscriptions' read)."""
        d = self._direct
        assert d is not None
        if bad:
            self._direct_refused()
        ego_s, ego_y, ego_v, ego_a, _ = d.out[:, 0].tolist()
        rows = d.out[:, 1:].copy()
        ego_li = int(d.lane[0])
        ego_lanes = self._lane_centres[d.edges[int(d.edge[0])]]
        return make_scene(self.t, ego_s, ego_v, ego_a, ego_y, ego_li, self._ego_len,
                          ego_lanes[ego_li], self.sc.lane_width, self._ids, rows[0], rows[2],
                          rows[3], rows[1], rows[4], d.lane[1:].copy(), self._len, self._wid,
                          ego_lanes, self.scripts.states())

    def _direct_refused(self) -> None:
        """The error of a direct read that could not read a vehicle: the subscriptions'
        read's, in its order (a vehicle gone first, then the others before the ego)."""
        d = self._direct
        assert d is not None
        vids = (EGO, *self._ids)
        gone = sorted(v for v, e in zip(vids, d.edge.tolist(), strict=True) if e == -2)
        if gone:
            raise SumoError(f"{self.sc.name}: vehicle(s) {', '.join(gone)} left the "
                            f"network at t = {self.t:.2f} s (the road ended: shorten the "
                            "scenario's duration or start the vehicles further back)")
        for i in (*range(1, len(vids)), 0):
            e = int(d.edge[i])
            if e == -1:
                self._off_route(vids[i], self.api.vehicle.getRoadID(vids[i]))
            if e == -3:
                raise SumoError(f"{self.sc.name}: vehicle {vids[i]} is on lane "
                                f"{int(d.lane[i])} of edge "
                                f"{self.api.vehicle.getRoadID(vids[i])!r} at t = "
                                f"{self.t:.2f} s, which the route frame does not have")

    def _off_route(self, vid: str, edge: str) -> None:
        raise SumoError(f"{self.sc.name}: vehicle {vid} is on edge {edge!r} at t = "
                        f"{self.t:.2f} s, off the ego's route "
                        f"({', '.join(e for e in self._offsets if not e.startswith(':'))})")

    def advance(self, ego_speed: float, commands: Sequence[tuple[str, Command]]) -> Scene:
        """Set the ego's speed for the coming step (m/s) and each scripted vehicle's command
        (:meth:`Scripts.step` of :attr:`scripts` on the scene at the step's start), step
        SUMO, return the new scene."""
        try:
            return self._advance(ego_speed, commands)
        except lost_errors() as exc:
            raise self._lost(exc) from None

    def _advance(self, ego_speed: float, commands: Sequence[tuple[str, Command]]) -> Scene:
        api = self.api
        direct_read = self._direct
        if direct_read is None:
            api.vehicle.setSpeed(EGO, float(ego_speed))
        for vid, cmd in commands:
            if cmd.lane_change is not None:
                api.vehicle.changeLane(vid, cmd.lane_change, self.sc.duration + 1.0)
            if cmd.lateral:
                api.vehicle.changeSublane(vid, cmd.lateral)
            api.vehicle.setSpeed(vid, cmd.speed)
        if direct_read is not None:  # the ego's speed, the step and the read in one C call
            bad = direct_read.advance(float(ego_speed))
        else:
            api.simulationStep()
        self.k += 1
        if self._traffic:  # never with the direct read
            self._sync_traffic()
        self.collisions_of_step()
        return self.scene() if direct_read is None else self._direct_scene(bad)

    def buffered_scene(self) -> Scene:
        """The scene of the direct read's last read (:mod:`warnsim.sumo.segment`'s steps)."""
        return self._direct_scene(0)

    def collisions_of_step(self) -> None:
        """Record the ego's collisions of the last step (as :meth:`advance` does)."""
        for c in self.api.simulation.getCollisions():
            if EGO in (c.collider, c.victim):
                self.collisions.append((c.collider, c.victim, c.type))

    @property
    def ego_collided(self) -> bool:
        return bool(self.collisions)


