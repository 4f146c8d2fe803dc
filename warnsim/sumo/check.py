"""Ask SUMO, at load time, about what only SUMO can judge in a scenario's traffic.

A scenario's flows (``traffic.flows``) are written into SUMO XML by the SUMO adapter, and
its route files (``traffic.route_files``, the SUMO configuration's own route files and
additional files) are SUMO's to read: whether SUMO accepts a ``departSpeed``, a flow id, a
speed-factor distribution, or a vehicle on an edge the network lacks is SUMO's rule, which
warnsim does not copy. :func:`check_sumo` asks SUMO instead, before any episode runs:

0. (every scenario) a scripted or background vehicle id of other than letters, digits,
   ``_``, ``.`` and ``-`` is given to SUMO as a vehicle of a tiny run on the network
   (:func:`_check_ids`): SUMO's verdict on it (a space, ``&``, ``<`` ...), named
   ``background.0.id``;
1. the route files are parsed with ``sumolib`` from their bytes (well-formed XML in the
   encoding their declaration names, UTF-8 without one, else one line naming the file, the
   line and the column), and no vehicle, trip or flow of theirs has the id of a scenario
   vehicle (``ego``, ``dangerous``, the scripted and background ids), nor a flow of theirs
   a name SUMO gives its vehicles (``FLOW.N``) that is a scenario vehicle's id;
2. a **dry run**: SUMO loads the network, the configuration's route and additional files,
   ``traffic.route_files`` and the flows as :meth:`warnsim.sumo.world.SumoWorld._routes_xml`
   writes them (the scenario's own vehicles left out, so the verdict does not depend on the
   gap), the route files whole (``--route-steps 0``: a vehicle departing after the episode
   is judged too), and runs two steps past the first insertion of the last flow to begin,
   or with route files' vehicles (which depart at times of their own) the whole episode.
   It runs in
   a subprocess -- the ``sumo`` binary (:func:`warnsim.sumo.launch.sumo_binary`) where it is
   libsumo's SUMO version, else libsumo in a fresh Python -- so that it never disturbs this
   process's own simulation. SUMO's first error becomes a
   :class:`~warnsim.config.ConfigError` naming the scenario file and the key it comes from
   (``traffic.flows.0.depart_speed``, ``traffic.route_files.1``, ``sumocfg``): the flow or
   route file SUMO's message names (a flow, its vType, a vehicle of it, a route file's
   name or one of its ids); else ``sumocfg`` if SUMO refuses the configuration without the
   traffic; else the flow or route file SUMO refuses alone (these runs only on failure);
3. the speed factor: SUMO reads a flow's ``speed_factor`` (its own error if it cannot) and
   writes back what it read (its saved state at t = 0); every vehicle of the flow must get
   a factor > 0 (its desired speed is the factor times v0: a factor <= 0 inserts vehicles
   that never move, or none). The smallest factor is SUMO's mean where its deviation is 0
   (a number: warnsim writes ``speedDev 0``), else its lower bound (none: unbounded, refused). A
   distribution must end with ``)``: SUMO takes the last character for it without looking,
   so ``norm(1,`` would silently be read as ``norm(1)``.

The dry run sees what SUMO meets with the traffic alone: an error that only the scenario's
own vehicles or warnsim's commands would bring about still fails that episode at run time.
Verdicts are cached by content (the files' bytes and the generated XML), so a sweep asks
SUMO once per distinct traffic; a scenario without flows, route files of its own, demand in
its configuration's route files or additional files asks nothing (the paper's scenarios pay
nothing). That the configuration's additional files
exist is :func:`warnsim.sumo.network.read_road`'s check.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import re
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any
from xml.etree import ElementTree

from warnsim.config import ConfigError
from warnsim.scenario.script import MAX_SPEED
from warnsim.scenario.spec import FlowSpec, Scenario
from warnsim.sumo.network import DEMAND_TAGS, Road

DRY_RUN_TIMEOUT = 300.0
"""s: a dry run longer than this is reported as an error rather than waited for."""

_ATTRIBUTES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("depart_speed", ("departspeed", "departure speed", "depart speed")),
    ("depart_pos", ("departpos", "departure position", "depart position")),
    ("depart_lane", ("departlane", "departure lane", "depart lane")),
    ("speed_factor", ("speedfactor", "distribution")),
    ("vehs_per_hour", ("vehsperhour",)),
    ("begin", ("begin",)),
    ("end", ("'end'", " end ")),
    ("id", (" id ", "id '")),
)
"""A flow's keys and how SUMO's messages name the XML attribute warnsim writes for each."""

_LIBSUMO_RUN = """\
import sys
import libsumo
args = sys.argv[1:]
end = float(args[args.index("--end") + 1])
try:
    libsumo.start(["sumo", *args])
    while libsumo.simulation.getTime() < end - 1e-9:
        libsumo.simulationStep()
    libsumo.close()
except Exception as exc:
    print("Error: " + " ".join(str(exc).split()), file=sys.stderr)
    sys.exit(1)
"""
"""The dry run where no ``sumo`` binary of libsumo's version is installed: libsumo in a
fresh Python process."""

_VERDICTS: dict[str, tuple[str, str] | None] = {}
"""Verdicts by content digest (:func:`_digest`): ``None`` (accepted) or (key, reason)."""


def needs_check(sc: Scenario, road: Road) -> bool:
    """Whether the scenario has anything for SUMO to judge (else :func:`check_sumo` costs
    nothing): flows, route files of its own, demand in its configuration's route files, or
    additional files."""
    return bool(sc.traffic.active or road.demand or road.additional_files)


def check_sumo(sc: Scenario, road: Road, source: str) -> None:
    """Ask sumolib and SUMO about the scenario's traffic and SUMO files (see the module);
    what SUMO refuses is a :class:`ConfigError` naming ``source`` and the key."""
    verdict = _check_ids(sc, road)
    if verdict is not None:
        raise ConfigError(source, *verdict)
    if not needs_check(sc, road):
        return
    verdict = _verdict(sc, road)
    if verdict is not None:
        raise ConfigError(source, *verdict)


# --------------------------------------------------------------------------- vehicle ids
_PLAIN_ID = re.compile(r"[A-Za-z0-9_.\-]+")
"""Ids of letters, digits, ``_``, ``.`` and ``-``: SUMO accepts these (every other id is
asked of SUMO, :func:`_check_ids`)."""

_ID_VERDICTS: dict[tuple[str, str, tuple[str, ...]], tuple[str, str] | None] = {}
""":func:`_check_ids`'s verdicts by (network, edge, the ids asked)."""


def _check_ids(sc: Scenario, road: Road) -> tuple[str, str] | None:
    """Whether SUMO accepts the scripted and background vehicles' ids (its rule, e.g. no
    space and none of ``|\\'";,<>&``): an id of anything but letters, digits, ``_``,
    ``.`` and ``-`` is given to SUMO as a vehicle of a tiny run on the network alone (the
    ids written as the SUMO adapter writes them, XML-quoted); the id SUMO refuses is
    (``scripted.N.id`` / ``background.N.id``, SUMO's message), else ``None``. The plain
    ids -- all of the paper's -- ask nothing."""
    from xml.sax.saxutils import quoteattr

    named = [*((f"scripted.{i}.id", v.id) for i, v in enumerate(sc.scripted.vehicles)),
             *((f"background.{i}.id", b.id) for i, b in enumerate(sc.background.vehicles))]
    odd = [(k, v) for k, v in named if not _PLAIN_ID.fullmatch(v)]
    if not odd:
        return None
    ask = (road.net_file, road.edge, tuple(v for _, v in odd))
    if ask not in _ID_VERDICTS:
        verdict = None
        with tempfile.TemporaryDirectory(prefix="warnsim-ids-") as tmp:
            routes = Path(tmp) / "ids.rou.xml"
            routes.write_text("<routes>\n" + f'  <route id="__ids" edges={quoteattr(road.edge)}/>\n'
                              + "".join(f'  <vehicle id={quoteattr(v)} depart="0" route="__ids"/>\n'
                                        for _, v in odd) + "</routes>\n")
            try:
                proc = subprocess.run(
                    [*_command(), "-n", road.net_file, "-r", str(routes), "--end", "0.1",
                     "--no-step-log", "true", "--no-warnings", "true"],
                    capture_output=True, text=True, timeout=DRY_RUN_TIMEOUT,
                    stdin=subprocess.DEVNULL)
                error = _first_error(proc.stderr)
            except subprocess.TimeoutExpired:
                error = None  # the dry run or the episode reports SUMO's trouble
            if error is not None:
                for key, vid in odd:
                    if f"'{vid}'" in error:
                        verdict = key, f"{vid!r}: SUMO refuses it as a vehicle id: {error}"
                        break
        _ID_VERDICTS[ask] = verdict
    return _ID_VERDICTS[ask]


# --------------------------------------------------------------------------- route files
def _taken(sc: Scenario) -> dict[str, str]:
    """The scenario's vehicle ids, each with whose it is."""
    return {"ego": "the ego's", "dangerous": "the dangerous vehicle's",
            **{v.id: f"scripted.{i}'s" for i, v in enumerate(sc.scripted.vehicles)},
            **{b.id: f"background.{i}'s" for i, b in enumerate(sc.background.vehicles)}}


def _open_xml(path: str) -> Any:
    """A route file as bytes (gzip-aware): the XML parser decodes it by its XML declaration's
    encoding (UTF-8 without one), as SUMO does, so a valid ISO-8859-1 file is read and an
    undecodable one is a parse error."""
    from sumolib.miscutils import openz

    return openz(path, "rb")


def _flow_vehicle(vid: str) -> str | None:
    """The flow a vehicle id ``FLOW.N`` would be SUMO's name for (N an integer without
    leading zeros), else ``None``."""
    m = re.fullmatch(r"(.+)\.(0|[1-9][0-9]*)", vid)
    return m.group(1) if m else None


def _check_files(sc: Scenario, road: Road) -> tuple[str, str] | None:
    """What sumolib finds in the route files (malformed XML, a scenario vehicle's id, a
    scenario vehicle id that SUMO gives a vehicle of a route file's flow), and a
    distribution without its ``)``: (key, reason), else ``None``."""
    import sumolib

    taken = _taken(sc)
    keys = {"ego": "ego", "dangerous": "dangerous",
            **{v.id: f"scripted.{i}.id" for i, v in enumerate(sc.scripted.vehicles)},
            **{b.id: f"background.{i}.id" for i, b in enumerate(sc.background.vehicles)}}
    by_flow: dict[str, list[str]] = {}
    for vid in keys:
        flow = _flow_vehicle(vid)
        if flow is not None:
            by_flow.setdefault(flow, []).append(vid)
    files = [*((f"traffic.route_files.{i}", f) for i, f in enumerate(sc.traffic_files)),
             *(("sumocfg", f) for f in road.route_files)]
    for key, path in files:
        try:
            with _open_xml(path) as fh:
                for element in sumolib.xml.parse(fh, list(DEMAND_TAGS)):
                    vid = element.getAttributeSecure("id", None)
                    if vid in taken:
                        return key, (f"{element.name} {vid!r} of {path}: the id is "
                                     f"{taken[vid]} (the ids of the scenario's vehicles are "
                                     "taken)")
                    if element.name == "flow" and vid in by_flow:
                        clash = by_flow[vid][0]
                        return keys[clash], (f"id {clash!r} is the id SUMO gives a vehicle of "
                                             f"flow {vid!r} of {path} ({vid}.0, {vid}.1, "
                                             "...); choose another")
        except ElementTree.ParseError as exc:
            return key, (f"route file {path} is not valid XML (or not in the encoding its XML "
                         f"declaration names, UTF-8 without one): {exc}")
    for i, f in enumerate(sc.traffic.flows):
        text = f.speed_factor.strip()
        if "(" in text and not text.endswith(")"):
            return (f"traffic.flows.{i}.speed_factor", f"{text!r}: a distribution ends with "
                    "')' (SUMO reads the last character as it without looking), e.g. "
                    "norm(1,0.1,0.8,1.2)")
    return None


# --------------------------------------------------------------------------- the dry run
def _end(sc: Scenario, road: Road) -> float:
    """Where the dry run ends (SUMO's time, s): with vehicles of route files (each departs at
    a time of its own), the episode's end; else two steps past the first insertion of the
    last flow to begin."""
    if sc.traffic_files or road.demand:
        return sc.duration
    begin = max((f.begin for f in sc.traffic.flows), default=0.0)
    return round(begin / sc.step_length + 2) * sc.step_length


def _digest(sc: Scenario, road: Road, xml: str) -> str:
    """What the verdict depends on: the files' bytes, the flows' XML, the step, the run's end,
    the lane-change duration and the scenario's vehicle ids."""
    h = hashlib.sha256()
    for part in (xml, repr(sc.step_length), repr(_end(sc, road)), repr(sc.lane_change_duration),
                 repr(sorted(_taken(sc).items()))):
        h.update(part.encode() + b"\0")
    for path in (str(sc.sumocfg_path), road.net_file, *road.route_files, *sc.traffic_files,
                 *road.additional_files):
        h.update(path.encode() + b"\0" + Path(path).read_bytes() + b"\0")
    return h.hexdigest()


def _verdict(sc: Scenario, road: Road) -> tuple[str, str] | None:
    from warnsim.sumo.world import SumoWorld

    xml = SumoWorld(sc, 0)._routes_xml([])
    key = _digest(sc, road, xml)
    if key not in _VERDICTS:
        _VERDICTS[key] = _check_files(sc, road) or _judge(sc)
    return _VERDICTS[key]


_SAME_SUMO: dict[str, bool] = {}
"""Per ``sumo`` binary: whether it is the SUMO version libsumo is (asked once a process)."""


def _command() -> list[str]:
    """The dry run's command: the ``sumo`` binary where it is libsumo's SUMO version (it
    starts in a fraction of libsumo's import), else libsumo in a fresh Python."""
    import libsumo

    from warnsim.sumo.launch import SumoError, sumo_binary

    try:
        binary = sumo_binary()
    except SumoError:  # no eclipse-sumo package: libsumo, the one hard dependency
        binary = None
    if binary is not None and binary not in _SAME_SUMO:
        try:
            out = subprocess.run([binary, "--version"], capture_output=True, text=True,
                                 timeout=60, stdin=subprocess.DEVNULL).stdout
        except (OSError, subprocess.TimeoutExpired):
            out = ""
        version = libsumo.getVersion()[1].split()[-1]
        _SAME_SUMO[binary] = bool(out) and out.splitlines()[0].split()[-1] == version
    if binary is not None and _SAME_SUMO[binary]:
        return [binary]
    return [sys.executable, "-c", _LIBSUMO_RUN]


def dry_run(sc: Scenario) -> tuple[str | None, dict[str, str]]:
    """Run SUMO on the scenario's traffic alone (see the module): (its first error message or
    ``None``, the ``speedFactor`` SUMO read for each flow, by flow id)."""
    from warnsim.sumo.world import SumoWorld

    world = SumoWorld(sc, 0)
    with tempfile.TemporaryDirectory(prefix="warnsim-check-") as tmp:
        vehicles = Path(tmp) / "flows.rou.xml"
        vehicles.write_text(world._routes_xml([]))
        state = Path(tmp) / "state.xml"
        args = [*world.args(vehicles)[1:], "--end", repr(_end(sc, world.road)),
                "--route-steps", "0", "--save-state.times", "0", "--save-state.files", str(state),
                "--save-state.precision", "6"]
        try:
            proc = subprocess.run([*_command(), *args], capture_output=True, text=True,
                                  timeout=DRY_RUN_TIMEOUT, stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            return f"SUMO's dry run did not end within {DRY_RUN_TIMEOUT:g} s", {}
        error = _first_error(proc.stderr)
        if error is None and proc.returncode != 0:
            error = f"SUMO exited with status {proc.returncode}"
        factors: dict[str, str] = {}
        if error is None and state.is_file():
            types = {f"__flow_{f.id}": f.id for f in sc.traffic.flows}
            for node in ElementTree.parse(state).getroot().iter("vType"):
                if node.get("id") in types:
                    factors[types[node.get("id", "")]] = node.get("speedFactor", "1")
    return error, factors


def _first_error(stderr: str) -> str | None:
    """SUMO's first ``Error:`` message, its continuation lines joined."""
    messages: list[list[str]] = []
    current: list[str] | None = None
    for line in stderr.splitlines():
        if line.startswith("Error: "):
            current = [line[len("Error: "):].strip()]
            messages.append(current)
        elif line.startswith(("Warning:", "Quitting", "Error")) or not line.strip():
            current = None
        elif current is not None:
            current.append(line.strip())
    return " ".join(messages[0]) if messages else None


def _judge(sc: Scenario) -> tuple[str, str] | None:
    error, factors = dry_run(sc)
    if error is not None:
        key, reason = _locate(sc, error)
        flow = key.split(".")[2] if key.startswith("traffic.flows.") else None
        if key.endswith(".depart_speed") and "too high" in error and flow is not None:
            f = sc.traffic.flows[int(flow)]
            reason += (f" (the flow's vehicles have maxSpeed {f.desired_speed or MAX_SPEED:g} "
                       "m/s: its desired_speed, else the road's limit)")
        return key, reason
    for i, f in enumerate(sc.traffic.flows):
        read = factors.get(f.id)
        if read is None:
            continue
        low = _smallest_factor(read)
        if low == -math.inf:
            return (f"traffic.flows.{i}.speed_factor",
                    f"{f.speed_factor!r}: SUMO reads it as {read}, a distribution unbounded "
                    "below (no lower bound), so a vehicle of this flow may get a speed factor "
                    "<= 0; it must be > 0 for every vehicle (its desired speed is the factor "
                    "times v0): bound it, norm(mean,dev,min,max) with min > 0, e.g. "
                    "norm(1,0.1,0.2,2)")
        if not low > 0:
            return (f"traffic.flows.{i}.speed_factor",
                    f"{f.speed_factor!r}: SUMO reads it as {read}, so a vehicle of this flow "
                    f"gets the speed factor {low:g}; it must be > 0 for every vehicle (its "
                    "desired speed is the factor times v0), e.g. 1 or norm(1,0.1,0.8,1.2)")
    return None


def _smallest_factor(read: str) -> float:
    """The smallest factor SUMO draws from a distribution as SUMO writes it back: a number,
    or ``norm(mean,dev[,min[,max]])``; a deviation of 0 draws the mean, else the lower bound
    (none given: unbounded below)."""
    text = read.strip()
    if "(" not in text:
        return float(text)
    params = [float(p) for p in text[text.index("(") + 1:text.rindex(")")].split(",")]
    if len(params) < 2 or params[1] == 0:
        return params[0]
    return params[2] if len(params) > 2 else -math.inf


def _named_flow(sc: Scenario, error: str) -> int | None:
    """The index of the flow SUMO's message names (the flow, its vType or a vehicle of it)."""
    for i, f in enumerate(sc.traffic.flows):
        if any(p in error for p in (f"flow '{f.id}'", f"id '{f.id}'", f"'__flow_{f.id}'",
                                    f"'{f.id}.")):
            return i
    return None


def _demand_ids(path: str) -> set[str]:
    """The ids of a route file's vehicles, trips, flows, persons and containers."""
    import sumolib

    try:
        with _open_xml(path) as fh:
            return {e.id for e in sumolib.xml.parse(fh, list(DEMAND_TAGS))
                    if e.hasAttribute("id")}
    except ElementTree.ParseError:
        return set()


def _flow_key(i: int, error: str) -> str:
    low = error.lower()
    for key, names in _ATTRIBUTES:
        if any(n in low for n in names):
            return f"traffic.flows.{i}.{key}"
    return f"traffic.flows.{i}"


def _alone(sc: Scenario, flows: tuple[FlowSpec, ...], files: tuple[str, ...]) -> Scenario:
    return dataclasses.replace(sc, traffic=dataclasses.replace(sc.traffic, flows=flows,
                                                               route_files=files))


def _locate(sc: Scenario, error: str) -> tuple[str, str]:
    """(the key SUMO's error comes from, the reason): the flow or route file the message
    names; else the configuration if SUMO refuses it without the scenario's traffic; else
    the flow or route file that SUMO refuses alone."""
    reason = f"SUMO refuses it: {error}"
    i = _named_flow(sc, error)
    if i is not None:
        return _flow_key(i, error), reason
    for j, path in enumerate(sc.traffic_files):
        if Path(path).name in error or any(f"'{v}'" in error or f"'{v}." in error
                                           for v in _demand_ids(path)):
            return f"traffic.route_files.{j}", reason
    candidates: list[tuple[Callable[[], Scenario], Callable[[str], str]]] = [
        *((lambda f=f: _alone(sc, (f,), ()), lambda e, i=i: _flow_key(i, e))
          for i, f in enumerate(sc.traffic.flows)),
        *((lambda rf=rf: _alone(sc, (), (rf,)), lambda _e, j=j: f"traffic.route_files.{j}")
          for j, rf in enumerate(sc.traffic.route_files))]
    base = dry_run(_alone(sc, (), ()))[0] if candidates else error
    if base is not None:
        return "sumocfg", f"SUMO refuses {sc.sumocfg_path}: {base}"
    if len(candidates) == 1:
        return candidates[0][1](error), reason
    for variant, key in candidates:
        alone = dry_run(variant())[0]
        if alone is not None:
            return key(alone), f"SUMO refuses it: {alone}"
    return "traffic", f"SUMO refuses the flows and route files together: {error}"


__all__ = ["DRY_RUN_TIMEOUT", "check_sumo", "dry_run", "needs_check"]
