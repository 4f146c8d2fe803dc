"""Every bad input through the CLI: one line on stderr naming the option or key, and its exit
status (2: bad input; 1: a SUMO failure or failed episodes; 0: a correct run).

The table is the place where every new feature adds its own bad inputs: a row is
``(id, argv, exit status, words the message must contain)``. ``{S}`` is the hard_brake
scenario, ``{OUT}`` a fresh output directory, ``{FILE}`` an existing plain file, ``{EXP:...}``
an experiment file made from ``runners/smoke.yaml`` with the replacements given after the
colon (``old=>new``, separated by ``|``), ``{DIR:...}`` a sweep's directory holding the given
``episodes.csv`` text (and a smoke ``experiment.yaml``; ``{EP_HEADER}`` in the text is the
episode columns' header, ``{EP_ROW}`` a row of them, ``{EP_ROW:COLUMN=VALUE}`` one with that
cell), ``{RUNDIR:...}`` the same as ``warnsim run --out`` leaves it, ``{BAREDIR:...}`` the
``episodes.csv`` alone, ``{EXPDIR:...}`` a sweep's directory whose ``experiment.yaml``
(:data:`EXPDIR_EXPERIMENT`, and an empty ``failures.csv``) ``{EP_ROW}`` belongs to,
``{BOTHDIR:...}`` that with one run's files beside it, ``{PLUG}`` the test plug-ins' file
``tests/plugins/bad_methods.py``, ``{PLUGDIR}`` its directory (also on ``sys.path``, for
plug-ins named as modules), ``{LONG}`` a path whose last name is longer than the system
allows, ``{LOOP}`` a symbolic link to itself,
``{R2}`` the plug-ins ``tests/plugins/review2.py``, ``{DATA}`` the directory
``tests/data/review2`` (small files: a UTF-16 YAML file, route files in other encodings),
``{XPO:...}`` an exposure file made from ``runners/exposure.yaml`` with the replacements given
(``old=>new``, separated by ``|``).

A row whose words begin with ``Traceback (most recent call last)`` is a plug-in whose own code
raised: its traceback, with none of warnsim's frames, then the one line.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from warnsim.cli import main

pytestmark = pytest.mark.slow  # left out of `make test-fast`

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "sumo_scenarios" / "hard_brake" / "scenario.yaml"
SMOKE = ROOT / "runners" / "smoke.yaml"
EXPOSURE = ROOT / "runners" / "exposure.yaml"
PLUG = ROOT / "tests" / "plugins" / "bad_methods.py"
PACKAGE = ROOT / "warnsim"
TRACEBACK = "Traceback (most recent call last)"
KILL = ROOT / "tests" / "plugins" / "kill_sumo.py"
DATA = ROOT / "tests" / "data" / "review2"
RUN = ["run", "{S}", "--out", "{OUT}"]
NONE = [*RUN, "--method", "none"]
SWEEP = ["sweep", "{EXP:}", "--out", "{OUT}", "--workers", "1"]
EVENTS = "events:" + EXPOSURE.read_text().split("\nevents:", 1)[1].split("\nattention:", 1)[0]
"""``runners/exposure.yaml``'s whole events block (to put another value in its place)."""


def _xpo(replacements: str) -> list[str]:
    """``warnsim exposure`` on ``{XPO:replacements}`` into ``{OUT}``."""
    return ["exposure", "{XPO:" + replacements + "}", "--out", "{OUT}"]


HARD_BRAKE_ONLY = ("scenarios:\n  - ../sumo_scenarios/hard_brake/scenario.yaml\n  - "
                   "../sumo_scenarios/cut_in/scenario.yaml=>scenarios:\n  - "
                   "../sumo_scenarios/hard_brake/scenario.yaml")
"""An {EXP:...} replacement: the smoke experiment on hard_brake alone."""

CASES: list[tuple[str, list[str], int, tuple[str, ...]]] = [
    # --- exposure runs (warnsim exposure): every key of the file, and the options
    ('exposure: unknown top-level key',
     _xpo('seed: 2027=>seed: 2027\nspeed: 3'), 2,
     ('speed: unknown key', 'allowed: name')),
    ('exposure: name missing',
     _xpo('name: exposure\n=>'), 2,
     ('name: is required',)),
    ('exposure: negative seed',
     _xpo('seed: 2027=>seed: -1'), 2,
     ('seed: must be an integer >= 0',)),
    ('exposure: drives 0',
     _xpo('drives: 600=>drives: 0'), 2,
     ('drives: must be an integer >= 1',)),
    ('exposure: duration too long',
     _xpo('duration: 600.0=>duration: 1.0e6'), 2,
     ('duration: must be a number of seconds in [1, 86400]',)),
    ('exposure: no methods',
     _xpo('methods: [none, ttc, pomdp]=>methods: []'), 2,
     ('methods: must be a non-empty list',)),
    ('exposure: a method twice',
     _xpo('methods: [none, ttc, pomdp]=>methods: [none, none]'), 2,
     ('methods: names a method twice',)),
    ('exposure: unknown method',
     _xpo('methods: [none, ttc, pomdp]=>methods: [none, magic]'), 2,
     ('methods.1:', "unknown method 'magic'")),
    ('exposure: config not a path',
     _xpo('config: null=>config: 3'), 2,
     ('config: must be a YAML path or null',)),
    ('exposure: missing config file',
     _xpo('config: null=>config: nope.yaml'), 2,
     ('nope.yaml: file not found',)),
    ('exposure: set not a mapping',
     _xpo('config: null=>config: null\nset: [1]'), 2,
     ('set: must be a mapping',)),
    ('exposure: set a bad value',
     _xpo('config: null=>config: null\nset: {planner.horizon: -1}'), 2,
     ('set.planner.horizon: must be in [1, 40]',)),
    ('exposure: the oracle predictor',
     _xpo('config: null=>config: null\nset: {planner.predictor: oracle}'), 2,
     ('set.planner.predictor: must be causal',)),
    ('exposure: road unknown key',
     _xpo('  warm_up: 60.0=>  warmup: 60.0'), 2,
     ('road.warmup: unknown key',)),
    ('exposure: missing network',
     _xpo('ring.net.xml=>nope.net.xml'), 2,
     ('road.network: no such network file',)),
    ('exposure: a network that is not a ring',
     _xpo('exposure/ring.net.xml=>hard_brake/road.net.xml'), 2,
     ('road.network:', 'is not a ring: it has no edge north, south')),
    ('exposure: lane width 0',
     _xpo('  lane_width: 3.5=>  lane_width: 0'), 2,
     ('road.lane_width: must be in (0, inf)',)),
    ('exposure: negative warm-up',
     _xpo('  warm_up: 60.0=>  warm_up: -1'), 2,
     ('road.warm_up: must be in [0, 3600]',)),
    ('exposure: scene range too short',
     _xpo('  scene_range: 200.0=>  scene_range: 1'), 2,
     ('road.scene_range: must be in [10, 2000]',)),
    ('exposure: negative vehicles',
     _xpo('  vehicles: 40 =>  vehicles: -1 '), 2,
     ('traffic.vehicles: must be in [0, 5000]',)),
    ('exposure: truck share above 1',
     _xpo('  truck_share: 0.1=>  truck_share: 1.5'), 2,
     ('traffic.truck_share: must be in [0, 1]',)),
    ('exposure: sigma above 1',
     _xpo('  sigma: 0.5 =>  sigma: 2 '), 2,
     ('traffic.sigma: must be in [0, 1]',)),
    ('exposure: speed factor not a string',
     _xpo('  speed_factor: normc(1,0.1,0.2,2)=>  speed_factor: 1'), 2,
     ('traffic.speed_factor: must be a string',)),
    ('exposure: truck speed factor not a string',
     _xpo('  truck_speed_factor: normc(0.8,0.05,0.5,1)=>  truck_speed_factor: [1]'), 2,
     ('traffic.truck_speed_factor: must be a string',)),
    ('exposure: lane change not a boolean',
     _xpo('  lane_change: true =>  lane_change: yes please '), 2,
     ('traffic.lane_change: must be true or false',)),
    ('exposure: lane change duration negative',
     _xpo('  lane_change_duration: 3.0=>  lane_change_duration: -3'), 2,
     ('traffic.lane_change_duration: must be in [0, 20]',)),
    ('exposure: ego lane off the ring',
     _xpo('ego: {lane: 1,=>ego: {lane: 3,'), 2,
     ('ego.lane: must be a lane of the ring (0-2), got 3',)),
    ('exposure: ego desired speed 0',
     _xpo('desired_speed: 33.33=>desired_speed: 0'), 2,
     ('ego.desired_speed: must be in (0, 70]',)),
    ('exposure: ego length',
     _xpo('desired_speed: 33.33}=>desired_speed: 33.33, length: 0.1}'), 2,
     ('ego.length: must be in [0.5, 20]',)),
    ('exposure: ego width',
     _xpo('desired_speed: 33.33}=>desired_speed: 33.33, width: 9}'), 2,
     ('ego.width: must be in [0.5, 4]',)),
    ('exposure: events not a mapping',
     _xpo(f"{EVENTS}=>events: [1]"), 2,
     ('events: must be a mapping name -> event',)),
    ("exposure: an event's unknown key",
     _xpo('rate_per_hour: 6, target: leader=>rate_per_hour: 6, aim: leader'), 2,
     ('events.hard_brake.aim: unknown key',)),
    ('exposure: negative event rate',
     _xpo('rate_per_hour: 6, target: leader=>rate_per_hour: -6, target: leader'), 2,
     ('events.hard_brake.rate_per_hour: must be in [0, 3600]',)),
    ('exposure: unknown event target',
     _xpo('target: leader=>target: behind'), 2,
     ('events.hard_brake.target: must be one of leader, ahead',)),
    ('exposure: event within 0',
     _xpo('within: 100=>within: 0'), 2,
     ('events.hard_brake.within: must be in (0, 2000]',)),
    ('exposure: event decel inverted',
     _xpo('decel: [4, 8]=>decel: [8, 4]'), 2,
     ('events.hard_brake.decel: must have 0 <= lo <= hi',)),
    ('exposure: event decel too hard',
     _xpo('decel: [4, 8]=>decel: [4, 15]'), 2,
     ('events.hard_brake.decel: must lie in (0, 12]',)),
    ('exposure: event decel not a pair',
     _xpo('decel: [4, 8]=>decel: 4'), 2,
     ('events.hard_brake.decel: must be [lo, hi]',)),
    ('exposure: event speed drop negative',
     _xpo('speed_drop: [10, 30]=>speed_drop: [-1, 30]'), 2,
     ('events.hard_brake.speed_drop: must have 0 <= lo <= hi',)),
    ('exposure: event hold not numbers',
     _xpo('hold: [1, 5]=>hold: [a, b]'), 2,
     ('events.hard_brake.hold: must be [lo, hi]',)),
    ('exposure: attention unknown key',
     _xpo('  reaction: 0.5 =>  reactoin: 0.5 '), 2,
     ('attention.reactoin: unknown key',)),
    ('exposure: glance mean 0',
     _xpo('off_road: {mean: 1.1,=>off_road: {mean: 0,'), 2,
     ('attention.off_road.mean: must be in (0, 60]',)),
    ('exposure: glance sd negative',
     _xpo('sd: 0.5, max: 6.7=>sd: -0.5, max: 6.7'), 2,
     ('attention.off_road.sd: must be in [0, 60]',)),
    ('exposure: glance max below the mean',
     _xpo('sd: 0.5, max: 6.7=>sd: 0.5, max: 1.0'), 2,
     ('attention.off_road.max: must be above the mean (1.1 s)',)),
    ('exposure: on-road interval max',
     _xpo('max: 120.0}=>max: 9000.0}'), 2,
     ('attention.on_road.max: must be in (0, 3600]',)),
    ('exposure: reaction too long',
     _xpo('  reaction: 0.5 =>  reaction: 9 '), 2,
     ('attention.reaction: must be in [0, 5]',)),
    ('exposure: conflict TTC 0',
     _xpo('conflict_ttc: 1.5=>conflict_ttc: 0'), 2,
     ('definitions.conflict_ttc: must be in (0, 10]',)),
    ('exposure: conflict gap negative',
     _xpo('conflict_gap: 1.0=>conflict_gap: -1'), 2,
     ('definitions.conflict_gap: must be in [0, 60]',)),
    ('exposure: alert gap 0',
     _xpo('alert_gap: 2.0=>alert_gap: 0'), 2,
     ('definitions.alert_gap: must be in (0, 60]',)),
    ('exposure: nuisance window',
     _xpo('nuisance_window: 5.0=>nuisance_window: 99'), 2,
     ('definitions.nuisance_window: must be in [0, 60]',)),
    ('exposure: unknown definition',
     _xpo('nuisance_window: 5.0}=>nuisance_window: 5.0, window: 1}'), 2,
     ('definitions.window: unknown key',)),
    ("exposure: no such file", ["exposure", "{OUT}/nope.yaml", "--out", "{OUT}"], 2,
     ("nope.yaml: file not found",)),
    ("exposure: malformed YAML", ["exposure", "{FILE}", "--out", "{OUT}"], 2,
     ("malformed YAML",)),
    ("exposure: --workers 0", ["exposure", "{XPO:}", "--out", "{OUT}", "--workers", "0"], 2,
     ("--workers must be >= 1",)),
    ("exposure: --scheduler without dask", ["exposure", "{XPO:}", "--out", "{OUT}",
                                             "--scheduler", "h:1"], 2,
     ("--scheduler is only for --executor dask",)),
    ("exposure: unknown executor", ["exposure", "{XPO:}", "--out", "{OUT}", "--executor",
                                    "ray"], 2, ("--executor", "invalid choice")),
    ("exposure: --out a file", ["exposure", "{XPO:}", "--out", "{FILE}"], 2, ("--out",)),
    ("bench exposure: -n 0", ["bench", "exposure", "-n", "0"], 2,
     ("bench exposure: -n must be >= 1",)),
    ("bench scaling: -n 0", ["bench", "scaling", "-n", "0"], 2,
     ("bench scaling: -n must be >= 1",)),
    ("schema: unknown kind", ["schema", "exposures"], 2, ("invalid choice", "exposure")),
    # --- files and names
    ("missing scenario", ["run", "{OUT}/nope.yaml", "--method", "none", "--out", "{OUT}"], 2,
     ("nope.yaml: file not found",)),
    ("unknown method", [*RUN, "--method", "magic"], 2,
     ("--method:", "unknown method 'magic'; available: none, schedule")),
    ("argparse: gap not a number", [*NONE, "--gap", "abc"], 2, ("--gap", "invalid float")),
    ("argparse: missing --out", ["run", "{S}", "--method", "none"], 2, ("--out",)),
    ("run --out is a file", [*NONE[:3], "{FILE}", *NONE[4:]], 2, ("--out", "not a directory")),
    ("sweep --out is a file", ["sweep", "{EXP:}", "--out", "{FILE}"], 2,
     ("--out", "not a directory")),
    # --- configuration overrides
    ("unknown config key", [*NONE, "--set", "planner.horizn=3"], 2,
     ("--set planner.horizn=3", "planner.horizn: unknown key")),
    ("out of range", [*NONE, "--set", "planner.horizon=-1"], 2, ("must be in [1, 40]",)),
    ("horizon explodes", [*NONE, "--set", "planner.horizon=1000"], 2,
     ("planner.horizon", "must be in [1, 40]")),
    ("lookahead explodes", [*NONE, "--set", "planner.horizon=39", "--set", "planner.dt=1.0"],
     2, ("planner.horizon", "at most 20 s")),
    ("T_D explodes pomdp_delay", [*RUN, "--method", "pomdp_delay", "--set", "driver.T_D=5"], 2,
     ("driver.T_D", "pomdp_delay needs floor(T_D / planner.dt) <= 6")),
    ("T_D beyond 10 s", [*NONE, "--set", "driver.T_D=11"], 2, ("driver.T_D", "at most 10 s")),
    ("malformed --set value", [*NONE, "--set", "planner.horizon=[1"], 2,
     ("--set planner.horizon=[1", "not valid YAML")),
    ("--set without =", [*NONE, "--set", "planner.horizon"], 2, ("KEY=VALUE",)),
    ("negative seed", [*NONE, "--seed", "-1"], 2, ("--seed", ">= 0")),
    ("dt not a multiple of the step", [*NONE, "--set", "planner.dt=0.25"], 2,
     ("planner.dt", "whole multiple")),
    # --- the scenario and its geometry
    ("unknown scenario key", [*NONE, "--set", "scenario.ego.sped=3"], 2,
     ("ego.sped: unknown key",)),
    ("base_dir is not a key", [*NONE, "--set", "scenario.base_dir=x"], 2,
     ("base_dir: unknown key",)),
    ("negative gap", [*NONE, "--gap", "-2"], 2, ("--gap", "dangerous.d_gap", ">= 0 m")),
    ("infinite gap", [*NONE, "--gap", "inf"], 2, ("--gap", "dangerous.d_gap", "finite")),
    ("NaN gap", [*NONE, "--gap", "nan"], 2, ("--gap", "dangerous.d_gap", "finite")),
    ("gap beyond the road", [*NONE, "--gap", "2000"], 2,
     ("--gap", "dangerous.d_gap", "would depart beyond the end", "the route's first edge")),
    ("leader runs off the road", [*NONE, "--gap", "1000"], 2,
     ("dangerous.d_gap", "beyond the end", "at its initial speed")),
    ("ego beyond the road", [*NONE, "--set", "scenario.ego.position=1150"], 2,
     ("--set scenario.ego.position=1150", "ego.position", "beyond the end")),
    ("ego before the road", [*NONE, "--set", "scenario.ego.position=10"], 2,
     ("scenario.yaml: background.0.offset", "before the road begins", "ego.position")),
    ("ego lane missing", [*NONE, "--set", "scenario.ego.lane=5"], 2,
     ("ego.lane", "lane 5 does not exist", "2 lane(s)")),
    ("leader lane missing", [*NONE, "--set", "scenario.dangerous.lane=4"], 2,
     ("dangerous.lane", "lane 4 does not exist")),
    ("background lane missing",
     [*NONE, "--set", "scenario.background=[{id: b, lane: 7, offset: -30}]"], 2,
     ("background.0.lane", "lane 7 does not exist")),
    ("background overlaps the ego",
     [*NONE, "--set", "scenario.background=[{id: b, lane: 0, offset: 2.0}]"], 2,
     ("background.0.offset", "overlaps 'ego' at t = 0")),
    ("speed above the road's limit", [*NONE, "--set", "scenario.ego.speed=60"], 2,
     ("ego.speed", "must be in [0, 50]")),
    ("manoeuvre after the episode",
     [*NONE, "--set", "scenario.dangerous.manoeuvre.start=9"], 2,
     ("dangerous.manoeuvres.0.start", "before the end of the episode")),
    ("NaN in a manoeuvre", [*NONE, "--set", "scenario.dangerous.manoeuvre.decel=.nan"], 2,
     ("dangerous.manoeuvre.decel", "finite")),
    # --- manoeuvre sequences and triggers
    ("unknown manoeuvre", [*NONE, "--set", "scenario.dangerous.manoeuvre={type: swerve}"], 2,
     ("dangerous.manoeuvre.type", "must be one of")),
    ("start and trigger", [*NONE, "--set", "scenario.dangerous.manoeuvre={type: hold, "
                                           "duration: 1, start: 0, trigger: {gap_below: 5}}"],
     2, ("dangerous.manoeuvre.trigger", "not both")),
    ("something after a stop", [*NONE, "--set", "scenario.dangerous.manoeuvre=[{type: stop, "
                                                "decel: 3}, {type: hold, duration: 1}]"], 2,
     ("dangerous.manoeuvre.1", "nothing can follow a stop")),
    ("two trigger kinds", [*NONE, "--set", "scenario.dangerous.manoeuvre={type: hold, "
                                           "duration: 1, trigger: {gap_below: 5, "
                                           "ttc_below: 2}}"], 2,
     ("dangerous.manoeuvre.trigger", "exactly one of")),
    ("negative trigger", [*NONE, "--set", "scenario.dangerous.manoeuvre={type: hold, "
                                          "duration: 1, trigger: {gap_below: -5}}"], 2,
     ("trigger.gap_below", ">= 0")),
    ("trigger on a missing vehicle",
     [*NONE, "--set", "scenario.dangerous.manoeuvre={type: hold, duration: 1, "
                      "trigger: {gap_below: 5, to: ghost}}"], 2,
     ("dangerous.manoeuvres.0.trigger.to", "no vehicle 'ghost'")),
    ("cut_out to a missing lane",
     [*NONE, "--set", "scenario.dangerous.manoeuvre={type: cut_out, to_lane: 3, duration: 2}"],
     2, ("dangerous.manoeuvres.0.to_lane", "lane 3 does not exist")),
    ("lane changes of two durations",
     [*NONE, "--set", "scenario.dangerous.manoeuvre=[{type: cut_out, to_lane: 1, duration: 2}, "
                      "{type: cut_in, duration: 3}]"], 2, ("same duration",)),
    ("manoeuvre and manoeuvres", [*NONE, "--set", "scenario.dangerous.manoeuvres=[]"], 2,
     ("dangerous.manoeuvre", "not both")),
    ("scripted id taken",
     [*NONE, "--set", "scenario.scripted=[{id: follower, lane: 1, offset: 90}]"], 2,
     ("background.0.id", "used twice")),
    ("episode too long", [*NONE, "--set", "scenario.duration=100000"], 2,
     ("duration", "at most 100000")),
    ("lane width is not the network's", [*NONE, "--set", "scenario.lane_width=3.5"], 2,
     ("lane_width", "3.2 m wide")),
    ("missing SUMO configuration", [*NONE, "--set", "scenario.sumocfg=missing.sumocfg"], 2,
     ("sumocfg", "not found")),
    # --- the schedule
    ("schedule: not an instant", [*RUN, "--method", "schedule", "--schedule", "0.3:voice"], 2,
     ("--schedule", "not a decision instant")),
    ("schedule: unknown warning", [*RUN, "--method", "schedule", "--schedule", "0:beep"], 2,
     ("--schedule", "unknown warning 'beep'")),
    ("schedule: infinite time", [*RUN, "--method", "schedule", "--schedule", "inf:alarm"], 2,
     ("--schedule", "finite")),
    ("schedule: NaN time", [*RUN, "--method", "schedule", "--schedule", "nan:alarm"], 2,
     ("--schedule", "finite")),
    ("schedule: the episode's end", [*RUN, "--method", "schedule", "--schedule", "8.0:alarm"],
     2, ("--schedule", "from 0 to 7.5 s")),
    ("schedule: a time twice", [*RUN, "--method", "schedule", "--schedule", "0:voice,0:text"],
     2, ("--schedule", "given twice")),
    ("schedule: no time", [*RUN, "--method", "schedule", "--schedule", "alarm"], 2,
     ("--schedule",)),
    ("schedule: missing", [*RUN, "--method", "schedule"], 2, ("needs --schedule",)),
    ("schedule: wrong method", [*NONE, "--schedule", "0:alarm"], 2,
     ("--schedule is only for --method schedule",)),
    # --- a population that the old rejection sampler could not draw: a correct run now
    ("degenerate truncation runs",
     [*NONE, "--set", "driver.T_D={dist: normal, mean: 1, std: 0.3, low: 1, high: 1}"], 0, ()),
    # --- experiments: every error at load time, exit 2, before any episode runs
    ("experiment: NaN gap", [*SWEEP[:1], "{EXP:gaps: [8.5, 18.5]=>gaps: [.nan]}", *SWEEP[2:]],
     2, ("gaps.0", "finite")),
    ("experiment: gap twice",
     [*SWEEP[:1], "{EXP:gaps: [8.5, 18.5]=>gaps: [13.5, 13.5]}", *SWEEP[2:]], 2,
     ("gaps.1", "given twice")),
    ("experiment: replicate twice",
     [*SWEEP[:1], "{EXP:seeds: 4=>seed_list: [3, 3]}", *SWEEP[2:]], 2,
     ("seed_list.1", "given twice")),
    ("experiment: method twice",
     [*SWEEP[:1], "{EXP:rule_reissue]=>pomdp]}", *SWEEP[2:]], 2, ("methods.1", "given twice")),
    ("experiment: grid value twice",
     [*SWEEP[:1], "{EXP:[0.8, 1.2]=>[0.8, 0.8]}", *SWEEP[2:]], 2,
     ("grid.driver.T_D.1", "given twice")),
    ("experiment: unknown key in set",
     [*SWEEP[:1], "{EXP:grid:=>set: {planner.horizn: 3}\ngrid:}", *SWEEP[2:]], 2,
     ("smoke.yaml: set.planner.horizn: unknown key",)),
    ("experiment: bad grid value",
     [*SWEEP[:1], "{EXP:driver.T_D: [0.8, 1.2]=>planner.horizon: [4, -1]}", *SWEEP[2:]], 2,
     ("grid value -1", "grid.planner.horizon: must be in [1, 40]")),
    ("experiment: scenario key in set",
     [*SWEEP[:1], "{EXP:grid:=>set: {scenario.ego.lane: 3}\ngrid:}", *SWEEP[2:]], 2,
     ("set.scenario.ego.lane", "lane 3 does not exist")),
    ("experiment: gap beyond the road",
     [*SWEEP[:1], "{EXP:gaps: [8.5, 18.5]=>gaps: [8.5, 5000]}", *SWEEP[2:]], 2,
     ("gaps.1", "beyond the end")),
    ("experiment: pomdp_delay's T_D on the grid",
     [*SWEEP[:1], "{EXP:pomdp,=>pomdp_delay,|[0.8, 1.2]=>[0.8, 4.0]}", *SWEEP[2:]], 2,
     ("method pomdp_delay", "driver.T_D=4.0", "pomdp_delay needs")),
    ("experiment: too many seeds", [*SWEEP[:1], "{EXP:seeds: 4=>seeds: 1000000000}",
                                    *SWEEP[2:]], 2, ("seeds", "an integer in [1, 10000000]")),
    ("experiment: malformed YAML", [*SWEEP[:1], "{EXP:gaps: [8.5, 18.5]=>gaps: [8.5}",
                                    *SWEEP[2:]], 2, ("malformed YAML at line",)),
    ("experiment: malformed scenario YAML",
     [*SWEEP[:1], "{EXP:../sumo_scenarios/hard_brake/scenario.yaml=>{FILE}}", *SWEEP[2:]], 2,
     ("afile.yaml", "malformed YAML")),
    ("sweep: --scheduler without dask", [*SWEEP, "--scheduler", "tcp://127.0.0.1:1"], 2,
     ("--scheduler is only for --executor dask",)),
    ("sweep: no scheduler there", [*SWEEP, "--executor", "dask", "--scheduler",
                                   "tcp://127.0.0.1:1", "--connect-timeout", "1"], 2,
     ("--scheduler", "tcp://127.0.0.1:1", "no Dask scheduler answered within 1 s")),
    ("sweep: zero workers", [*SWEEP[:-1], "0"], 2, ("--workers must be >= 1",)),
    ("sweep: no connect timeout", [*SWEEP, "--connect-timeout", "0"], 2,
     ("--connect-timeout must be > 0 s",)),
    # --- the causal predictor and the take-over
    ("causal priors not summing to 1", [*NONE, "--set", "causal.priors.decay=0.9"], 2,
     ("causal.priors", "must sum to 1")),
    ("causal time constant", [*NONE, "--set", "causal.accel_tau=0"], 2,
     ("causal.accel_tau", "must be in (0, inf)")),
    ("unknown predictor", [*NONE, "--set", "planner.predictor=psychic"], 2,
     ("planner.predictor", "must be one of oracle, causal")),
    ("unknown take-over", [*NONE, "--set", "takeover.model=brake"], 2,
     ("takeover.model", "must be one of aeb, reflex")),
    ("AEB jerk", [*NONE, "--set", "takeover.jerk_max=0"], 2,
     ("takeover.jerk_max", "must be in (0, inf)")),
    ("scripted not a list", [*NONE, "--set", "scenario.scripted=3"], 2,
     ("scripted", "must be a list of vehicles")),
    ("scripted vehicle type", [*NONE, "--set",
                               "scenario.scripted=[{id: s, lane: 1, offset: 90, vtype: bus}]"],
     2, ("scripted.0.vtype", "unknown vehicle type 'bus'")),
    # --- driver presets, the human car following, the simulated drivers apart (truth)
    ("unknown preset", [*NONE, "--set", "driver.preset=textbook"], 2,
     ("driver.preset", "must be one of paper, literature")),
    ("unknown preset of the drivers", [*NONE, "--set", "truth.driver.preset=textbook"], 2,
     ("truth.driver.preset", "must be one of paper, literature")),
    ("unknown car following", [*NONE, "--set", "driver.car_following=gipps"], 2,
     ("driver.car_following", "must be one of idm, idm_cah")),
    ("coolness above 1", [*NONE, "--set", "driver.cah_coolness=1.5"], 2,
     ("driver.cah_coolness", "must be in [0, 1]")),
    ("zero jerk limit", [*NONE, "--set", "driver.jerk_max=0"], 2,
     ("driver.jerk_max", "must be in (0, inf)")),
    ("non-responder share above 1", [*NONE, "--set", "driver.non_responder_share=1.2"], 2,
     ("driver.non_responder_share", "must be in [0, 1]")),
    ("negative brake deceleration", [*NONE, "--set", "driver.brake_decel=-4"], 2,
     ("driver.brake_decel", "must be a finite number >= 0")),
    ("zero brake deceleration", [*NONE, "--set", "driver.brake_decel=0"], 2,
     ("driver.brake_decel", "positive nominal")),
    ("truth: an unknown section", [*NONE, "--set", "truth.planner={horizon: 3}"], 2,
     ("truth.planner", "unknown key; allowed: driver, idm, transition")),
    ("truth: not a mapping", [*NONE, "--set", "truth=3"], 2,
     ("truth", "must be a mapping of driver, idm, transition")),
    ("truth: a bad value", [*NONE, "--set", "truth.driver.T_D=-1"], 2,
     ("truth.driver.T_D", "must be a finite number >= 0")),
    ("truth: an unknown key", [*NONE, "--set", "truth.driver.reaction=1"], 2,
     ("truth.driver.reaction", "unknown key")),
    ("truth: a transition row", [*NONE, "--set", "truth.transition.SAFE.alarm={SAFE: 0.5}"], 2,
     ("truth.transition.SAFE.alarm", "must sum to 1")),
    ("experiment: a bad preset",
     [*SWEEP[:1], "{EXP:methods: [=>set: {driver.preset: textbook}\nmethods: [}",
      *SWEEP[2:]], 2, ("driver.preset", "must be one of paper, literature")),
    # --- SUMO-native traffic
    ("traffic: a flow's unknown type",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f, vtype: bus}]}"], 2,
     ("traffic.flows.0.vtype", "unknown vehicle type 'bus'")),
    ("traffic: a flow on a lane the road lacks",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f, depart_lane: '7'}]}"], 2,
     ("traffic.flows.0.depart_lane", "lane 7 does not exist")),
    ("traffic: an unknown key", [*NONE, "--set", "scenario.traffic={flow: []}"], 2,
     ("traffic.flow", "unknown key; allowed: flows, route_files, lane_change")),
    ("traffic: a missing route file", [*NONE, "--set", "scenario.traffic={route_files: [x.xml]}"],
     2, ("traffic.route_files.0", "not found")),
    ("traffic: lane_change not a boolean", [*NONE, "--set", "scenario.traffic.lane_change=3"],
     2, ("traffic.lane_change", "must be true or false")),
    ("traffic: a flow ending after the episode",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f, end: 99}]}"], 2,
     ("traffic.flows.0.end", "at most the episode's end")),
    ("traffic: a flow of no vehicles",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f, vehs_per_hour: 0}]}"], 2,
     ("traffic.flows.0.vehs_per_hour", "must be in (0, 20000]")),
    # --- routes and departures on other edges
    ("the ego's route with a missing edge", [*NONE, "--set", "scenario.route=road nowhere"], 2,
     ("scenario.route", "has edge 'nowhere'")),
    ("a background departure on a missing edge",
     [*NONE, "--set", "scenario.background=[{id: b, vtype: car, depart: {edge: x, route: x}}]"],
     2, ("background.0.depart.edge", "does not exist")),
    ("a scripted departure beyond its edge",
     [*NONE, "--set", "scenario.scripted=[{id: s, vtype: car, depart: {edge: road, "
                      "pos: 5000, route: road}}]"], 2,
     ("scripted.0.depart.pos", "must put the vehicle on edge 'road'")),
    # --- plug-in methods
    ("plug-in: no module", [*RUN, "--method", "no_such_pkg.mod:X"], 2,
     ("--method", "cannot import module 'no_such_pkg.mod'",)),
    ("plug-in: no file", [*RUN, "--method", "{OUT}/nope.py:X"], 2, ("nope.py not found",)),
    ("plug-in: no class", [*RUN, "--method", "{PLUG}:Missing"], 2,
     ("has no attribute 'Missing'",)),
    ("plug-in: not a method", [*RUN, "--method", "{PLUG}:NotAMethod"], 2,
     ("not a subclass of warnsim.methods.WarningMethod",)),
    ("plug-in: a function", [*RUN, "--method", "{PLUG}:not_a_class"], 2,
     ("not a subclass of warnsim.methods.WarningMethod",)),
    ("plug-in: abstract", [*RUN, "--method", "{PLUG}:Abstract"], 2,
     ("does not implement decide",)),
    ("plug-in: no name", [*RUN, "--method", "{PLUG}:NoName"], 2, ("must set name = '...'",)),
    ("plug-in: a built-in's name", [*RUN, "--method", "{PLUG}:Builtin"], 2,
     ("name 'pomdp' is a built-in method's",)),
    ("plug-in: a file that does not import", [*RUN, "--method", "{FILE}:X"], 2,
     ("cannot import module",)),
    ("experiment: an unknown plug-in",
     [*SWEEP[:1], "{EXP:methods: [pomdp, rule_reissue]=>methods: [pomdp, {PLUG}:Nope]}",
      *SWEEP[2:]], 2, ("methods.1", "has no attribute 'Nope'")),
    ("experiment: two methods, one name",
     [*SWEEP[:1], "{EXP:methods: [pomdp, rule_reissue]=>methods: [{PLUG}:Quiet, {PLUG}:Twin]}",
      *SWEEP[2:]], 2, ("methods.1", "is named 'quiet_text', as methods.0 is")),
    # --- SUMO's outputs, the TraCI backend, the GUI, schemas
    ("unknown SUMO output", [*NONE, "--sumo-output", "fcd,emissions"], 2,
     ("--sumo-output fcd,emissions", "unknown output 'emissions'", "fcd, ssm, collision")),
    ("a SUMO output twice", [*NONE, "--sumo-output", "fcd,fcd"], 2, ("given twice",)),
    ("unknown backend", [*NONE, "--backend", "jupedsim"], 2, ("invalid choice",)),
    ("the GUI without TraCI", [*NONE, "--gui"], 2, ("--gui needs --backend traci",)),
    ("a negative GUI delay", [*NONE, "--backend", "traci", "--gui", "--gui-delay", "-5"], 2,
     ("--gui-delay must be >= 0",)),
    ("sweep: unknown SUMO output", [*SWEEP, "--sumo-output", "xml"], 2,
     ("unknown output 'xml'",)),
    ("sweep: negative output replicates", [*SWEEP, "--sumo-output", "fcd",
                                           "--sumo-output-replicates", "-1"], 2,
     ("--sumo-output-replicates must be >= 1",)),
    ("unknown schema", ["schema", "protocol"], 2, ("invalid choice",)),
    ("schema into a directory", ["schema", "config", "--out", "{DIR:a,b\n}"], 2,
     ("is a directory",)),
    # --- protocol families
    ("a family without its case", [*NONE[:1], "{FAM:}", *NONE[2:]], 2,
     ("name a case as nuisance.yaml#CASE", "steady_following")),
    ("an unknown case", [*NONE[:1], "{FAM:}#nope", *NONE[2:]], 2,
     ("no case 'nope'; cases: steady_following",)),
    ("a case of a plain scenario", [*NONE[:1], "{S}#nope", *NONE[2:]], 2,
     ("is a scenario file, not a protocol family",)),
    ("a case's kind", [*NONE[:1], "{FAM:kind: nuisance=>kind: boring}#steady_following",
                       *NONE[2:]], 2, ("cases.steady_following.kind", "hazard, nuisance")),
    ("a case's unknown key", [*NONE[:1], "{FAM:    kind: nuisance=>    knd: x}#steady_following",
                              *NONE[2:]], 2, ("cases.steady_following.knd", "unknown key")),
    ("a bad pass criterion",
     [*NONE[:1], "{FAM:{no_warning: true, no_collision: true}=>{no_warnings: true}}"
                 "#steady_following", *NONE[2:]], 2,
     ("cases.steady_following.pass.no_warnings", "unknown key")),
    ("a bad key in a case's set",
     [*NONE[:1], "{FAM:dangerous.manoeuvres: [{type: accelerate=>dangerous.manoevres: "
                 "[{type: accelerate}#lead_accelerating_away", *NONE[2:]], 2,
     ("cases.lead_accelerating_away.set.dangerous.manoevres", "unknown key")),
    ("a family without a source", [*NONE[:1], "{FAM:source: warnsim=>sourc: warnsim}#quiet",
                                   *NONE[2:]], 2, ("sourc", "unknown key of a protocol family")),
    ("experiment: an unknown case",
     [*SWEEP[:1], "{EXP:../sumo_scenarios/hard_brake/scenario.yaml=>"
                  "../sumo_scenarios/protocols/nuisance.yaml#nope}", *SWEEP[2:]], 2,
     ("scenarios.0", "has no case 'nope'")),
    # --- reports
    ("report: no directory", ["report", "{OUT}/nothing"], 2, ("is not a directory",)),
    ("report: every episode failed", ["report", "{DIR:EMPTY}"], 2, ("has no episodes",)),
    ("report: an unrelated CSV", ["report", "{DIR:a,b\n1,2\n}"], 2,
     ("not a warnsim episodes.csv", "missing columns scenario")),
    # --- benchmarks
    ("bench: negative n", ["bench", "planner", "-n", "-1"], 2, ("-n must be >= 1",)),
    ("bench: zero n", ["bench", "episode", "-n", "0"], 2, ("-n must be >= 1",)),
    ("bench: unknown benchmark", ["bench", "everything"], 2, ("invalid choice",)),
    # --- issue 24: plug-ins
    # decide's value: a WarningLevel or its integer 0-4; anything else stops the run (exit 1)
    ("plug-in: decide returns True", [*RUN, "--method", "{PLUG}:ReturnsTrue"], 1,
     ("warnsim: error: method 'returns_true' (", "bad_methods.py:ReturnsTrue)",
      "decide returned bool True at t = 0 s", "a bool is not a warning",
      "WarningLevel.none, WarningLevel.text", "integer value 0-4")),
    ("plug-in: decide returns 7", [*RUN, "--method", "{PLUG}:ReturnsSeven"], 1,
     ("method 'returns_seven'", "decide returned int 7 at t = 0 s", "integer value 0-4")),
    ("plug-in: decide returns a name", [*RUN, "--method", "{PLUG}:ReturnsName"], 1,
     ("method 'returns_name'", "decide returned str 'alarm'", "WarningLevel['alarm']")),
    ("plug-in: decide returns None", [*RUN, "--method", "{PLUG}:ReturnsNone"], 1,
     ("method 'returns_none'", "decide returned NoneType None")),
    ("plug-in: decide returns 3.7", [*RUN, "--method", "{PLUG}:ReturnsFloat"], 1,
     ("method 'returns_float'", "decide returned float 3.7")),
    ("plug-in: decide returns an index: a correct run",
     [*RUN, "--method", "{PLUG}:ReturnsIndex"], 0, ()),
    ("plug-in: last_decision returns a list", [*RUN, "--method", "{PLUG}:LogsAList"], 1,
     ("method 'logs_a_list'", "last_decision returned list at t = 0 s", "must return a dict")),
    ("plug-in: last_decision logs t", [*RUN, "--method", "{PLUG}:LogsTheTime"], 1,
     ("method 'logs_the_time'", "last_decision returned the key 't'", "other than 't' and "
      "'chosen'")),
    # the constructor is called with no arguments: one that needs some is refused at load
    ("plug-in: a constructor with an argument", [*RUN, "--method", "{PLUG}:NeedsArgument"], 2,
     ("--method", "NeedsArgument", "cannot be built without arguments",
      "NeedsArgument(threshold)")),
    ("experiment: a constructor with an argument",
     [*SWEEP[:1], "{EXP:methods: [pomdp, rule_reissue]=>methods: [pomdp, "
                  "{PLUG}:NeedsArgument]}", *SWEEP[2:]], 2,
     ("smoke.yaml: methods.1", "cannot be built without arguments")),
    # a plug-in's own code raised: its traceback (none of warnsim's frames), then one line
    ("plug-in: check raises", [*RUN, "--method", "{PLUG}:ChecksRaise"], 1,
     ("Traceback (most recent call last)", "bad_methods.py", "in check",
      "ValueError: no limit for 'hard_brake' in ['cut_in']",
      "warnsim: error: method 'check_raises' (",
      "check raised ValueError: no limit")),
    ("plug-in: reset raises", [*RUN, "--method", "{PLUG}:ResetRaises"], 1,
     ("Traceback (most recent call last)", "in reset", "ZeroDivisionError",
      "warnsim: error: method 'reset_raises' (", "reset raised ZeroDivisionError")),
    ("plug-in: decide raises", [*RUN, "--method", "{PLUG}:DecideRaises"], 1,
     ("Traceback (most recent call last)", "in decide", "IndexError",
      "warnsim: error: method 'decide_raises' (", "decide raised IndexError")),
    ("experiment: check raises at load",
     [*SWEEP[:1], "{EXP:methods: [pomdp, rule_reissue]=>methods: [pomdp, "
                  "{PLUG}:ChecksRaise]}", *SWEEP[2:]], 1,
     ("Traceback (most recent call last)", "in check", "method 'check_raises' (",
      "check raised ValueError")),
    # a module that ends the interpreter as it is imported: one line, exit 2
    ("plug-in: sys.exit on import", [*RUN, "--method", "{PLUGDIR}/exits_on_import.py:X"], 2,
     ("--method:", "exits_on_import.py", "called sys.exit(3) (SystemExit) while being "
      "imported")),
    ("experiment: sys.exit on import",
     [*SWEEP[:1], "{EXP:methods: [pomdp, rule_reissue]=>methods: [pomdp, "
                  "{PLUGDIR}/exits_on_import.py:X]}", *SWEEP[2:]], 2,
     ("smoke.yaml: methods.1", "exits_on_import.py", "called sys.exit(3)")),
    ("plug-in: sys.exit on import of a module", [*RUN, "--method", "exits_on_import:X"], 2,
     ("--method:", "module 'exits_on_import' called sys.exit(3)")),
    # --- issue 24: options and outputs
    # (a read-only --out, --gui without a display, and a display that does not open need the
    # environment set up: tests/test_options_outputs.py)
    ("run --out under a file", [*NONE[:3], "{FILE}/run", *NONE[4:]], 2,
     ("--out ", "afile.yaml/run: ", "afile.yaml is a file, not a directory")),
    ("run --out where no directory can be made", [*NONE[:3], "/proc/warnsim/run", *NONE[4:]],
     2, ("--out /proc/warnsim/run: not writable: cannot create directory /proc/warnsim",)),
    ("sweep --out under a file", [*SWEEP[:3], "{FILE}/sweep", *SWEEP[4:]], 2,
     ("--out ", "afile.yaml is a file, not a directory")),
    ("sweep --resume --out under a file", [*SWEEP[:3], "{FILE}/sweep", *SWEEP[4:], "--resume"],
     2, ("--out ", "afile.yaml is a file, not a directory")),
    ("sweep --out where no directory can be made",
     [*SWEEP[:3], "/proc/warnsim/sweep", *SWEEP[4:]], 2,
     ("--out /proc/warnsim/sweep: not writable: cannot create directory /proc/warnsim",)),
    ("report DIR under a file", ["report", "{FILE}/x"], 2, ("is not a directory",)),
    ("schema --out under a file", ["schema", "config", "--out", "{FILE}/s.json"], 2,
     ("--out ", "afile.yaml is a file, not a directory")),
    ("schema --out in a missing directory", ["schema", "config", "--out", "{OUT}/none/s.json"],
     2, ("--out ", "its directory ", "does not exist")),
    ("schema --out where no file can be made", ["schema", "config", "--out", "/proc/s.json"], 2,
     ("--out /proc/s.json: not writable: cannot create a file in /proc",)),
    ("--gui-delay without --gui", [*NONE, "--gui-delay", "150"], 2,
     ("--gui-delay is only for --gui",)),
    ("an infinite GUI delay", [*NONE, "--backend", "traci", "--gui", "--gui-delay", "inf"], 2,
     ("--gui-delay must be >= 0 ms and finite",)),
    ("sweep: --sumo-output-replicates without --sumo-output",
     [*SWEEP, "--sumo-output-replicates", "2"], 2,
     ("--sumo-output-replicates is only for --sumo-output",)),
    ("sweep: --connect-timeout without --scheduler", [*SWEEP, "--connect-timeout", "5"], 2,
     ("--connect-timeout is only for --scheduler",)),
    ("sweep: an infinite connect timeout", [*SWEEP, "--executor", "dask", "--scheduler",
                                            "tcp://127.0.0.1:1", "--connect-timeout", "inf"],
     2, ("--connect-timeout must be > 0 s and finite",)),
    # --- issue 27: the compiled loop (an "ENV:NAME=VALUE" first item sets the environment)
    ("environment: WARNSIM_LOOP not one it knows", ["ENV:WARNSIM_LOOP=fast", *NONE], 2,
     ("the environment: WARNSIM_LOOP: is 'fast'; allowed: compiled, python (or unset)",)),
    ("TraCI: the sumo process killed mid-episode",
     [*RUN, "--method", f"{KILL}:KillSumo", "--backend", "traci"], 1,
     ("warnsim: SUMO error: hard_brake: the sumo process ended at t = 1.00 s "
      "(killed by signal SIGKILL)",)),
    # --- issue 24: reports and pairing
    ("experiment: a driver value for one method changes its drivers",
     [*SWEEP[:1], "{EXP:methods: [pomdp, rule_reissue]=>methods: [pomdp, rule_reissue]\n"
                  "method_set: {pomdp: {driver.T_R: 0.9}}}", *SWEEP[2:]], 2,
     ("smoke.yaml: method_set.pomdp.driver.T_R", "changes the simulated drivers",
      "pin the drivers with truth.*")),
    ("experiment: the car for one method",
     [*SWEEP[:1], "{EXP:methods: [pomdp, rule_reissue]=>methods: [pomdp, rule_reissue]\n"
                  "method_set: {rule_reissue: {vehicle.decel_max: 6.0}}}", *SWEEP[2:]], 2,
     ("smoke.yaml: method_set.rule_reissue.vehicle.decel_max", "(or the car)")),
    ("experiment: a scenario key for one method",
     [*SWEEP[:1], "{EXP:methods: [pomdp, rule_reissue]=>methods: [pomdp, rule_reissue]\n"
                  "method_set: {pomdp: {scenario.ego.speed: 12}}}", *SWEEP[2:]], 2,
     ("smoke.yaml: method_set.pomdp.scenario.ego.speed", "paired on the same scenario",
      "grid")),
    ("experiment: a scenario mapping for one method",
     [*SWEEP[:1], "{EXP:methods: [pomdp, rule_reissue]=>methods: [pomdp, rule_reissue]\n"
                  "method_set: {rule_reissue: {scenario: {ego: {speed: 12}}}}}", *SWEEP[2:]],
     2, ("method_set.rule_reissue.scenario:", "sets the scenario for one method")),
    ("experiment: the simulated drivers for one method",
     [*SWEEP[:1], "{EXP:methods: [pomdp, rule_reissue]=>methods: [pomdp, rule_reissue]\n"
                  "method_set: {pomdp: {truth.driver.T_D: 2.0}}}", *SWEEP[2:]],
     2, ("method_set.pomdp.truth.driver.T_D", "sets the simulated drivers for one method")),
    ("report: one run's folder", ["report", "{RUNDIR:{EP_HEADER}\n{EP_ROW}\n}"], 2,
     ("run_dir: is one run's output (warnsim run --out", "a sweep's")),
    ("report: no experiment.yaml", ["report", "{BAREDIR:{EP_HEADER}\n{EP_ROW}\n}"], 2,
     ("bare_dir: holds no experiment.yaml", "not a sweep's directory")),
    ("report: a last row cut mid-line", ["report", "{DIR:{EP_HEADER}\n{EP_ROW}\nhard_brake,m}"],
     2, ("episodes.csv: line 3: ends without a newline", "cut short")),
    ("report: a header cut short", ["report", "{DIR:scenario,method,d_gap}"], 2,
     ("not a warnsim episodes.csv", "missing columns seed")),
    ("report: a row with fewer fields", ["report", "{DIR:{EP_HEADER}\n{EP_ROW}\n"
                                                   "hard_brake,ttc,13.5\n{EP_ROW}\n}"], 2,
     ("episodes.csv: line 3: has 3 fields, the header 28",)),
    ("report: a row with more fields", ["report", "{DIR:{EP_HEADER}\n{EP_ROW},0\n}"], 2,
     ("episodes.csv: line 2: has 29 fields, the header 28",)),
    ("report: a blank line", ["report", "{DIR:{EP_HEADER}\n{EP_ROW}\n\n{EP_ROW}\n}"], 2,
     ("episodes.csv: line 3: has 0 fields",)),
    ("report: a reward that is not a number",
     ["report", "{DIR:{EP_HEADER}\n{EP_ROW}\n{EP_ROW:reward_traj=-70x}\n}"], 2,
     ("episodes.csv: line 3: reward_traj is '-70x', not a number",)),
    ("report: an empty seed", ["report", "{DIR:{EP_HEADER}\n{EP_ROW:seed=}\n}"], 2,
     ("episodes.csv: line 2: seed is empty",)),
    ("report: an empty method", ["report", "{DIR:{EP_HEADER}\n{EP_ROW:method=}\n}"], 2,
     ("episodes.csv: line 2: method is empty",)),
    # --- issue 24: SUMO at load time
    ("traffic: a departSpeed SUMO refuses",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f, depart_speed: banana}]}"], 2,
     ("traffic.flows.0.depart_speed", "SUMO refuses it", "'banana'")),
    ("traffic: a negative departSpeed",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f, depart_speed: '-5'}]}"], 2,
     ("traffic.flows.0.depart_speed", "SUMO refuses it", "'-5'")),
    ("traffic: a departPos SUMO refuses",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f, depart_pos: banana}]}"], 2,
     ("traffic.flows.0.depart_pos", "SUMO refuses it", "departPos")),
    ("traffic: a flow id with a space", [*NONE, "--set", "scenario.traffic={flows: [{id: 'f g'}]}"],
     2, ("traffic.flows.0.id", "SUMO refuses it", "invalid characters")),
    ("traffic: a departSpeed above the flow's maxSpeed",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f, depart_speed: '45', "
                      "desired_speed: 20}]}"], 2,
     ("traffic.flows.0.depart_speed", "too high", "maxSpeed 20 m/s")),
    ("traffic: a truncated speed factor",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f, speed_factor: 'norm(1,'}]}"], 2,
     ("traffic.flows.0.speed_factor", "ends with ')'")),
    ("traffic: a negative speed factor",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f, speed_factor: '-1'}]}"], 2,
     ("traffic.flows.0.speed_factor", "SUMO reads it as", "must be > 0")),
    ("traffic: a zero speed factor",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f, speed_factor: '0'}]}"], 2,
     ("traffic.flows.0.speed_factor", "speed factor 0", "must be > 0")),
    ("traffic: a speed factor SUMO cannot read, in the second flow",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f}, {id: g, speed_factor: banana}]}"], 2,
     ("traffic.flows.1.speed_factor", "SUMO refuses it", "distribution")),
    ("traffic: a route file that is not XML",
     [*NONE, "--set", "scenario.traffic={route_files: [{FILE}]}"], 2,
     ("traffic.route_files.0", "afile.yaml is not valid XML")),
    ("traffic: a malformed route file",
     [*NONE, "--set",
      "scenario.traffic={route_files: ['{ROU:<routes><vehicle id=\"x\"</routes>}']}"], 2,
     ("traffic.route_files.0", "is not valid XML", "line 1")),
    ("traffic: a route file's vehicle on a missing edge",
     [*NONE, "--set", "scenario.traffic={route_files: ['{ROU:<routes><vehicle id=\"x\" "
                      "depart=\"0\"><route edges=\"nowhere\"/></vehicle></routes>}']}"], 2,
     ("traffic.route_files.0", "SUMO refuses it", "'nowhere'")),
    ("traffic: a route file's vehicle named ego",
     [*NONE, "--set", "scenario.traffic={route_files: ['{ROU:<routes><vehicle id=\"ego\" "
                      "depart=\"0\" route=\"road\"/></routes>}']}"], 2,
     ("traffic.route_files.0", "vehicle 'ego'", "the ego's")),
    ("traffic: a route file's vehicle with a scripted vehicle's id",
     [*NONE, "--set", "scenario.scripted=[{id: s, lane: 1, offset: 90}]", "--set",
      "scenario.traffic={route_files: ['{ROU:<routes><trip id=\"s\" depart=\"3\" "
      "from=\"road\" to=\"road\"/></routes>}']}"], 2,
     ("traffic.route_files.0", "trip 's'", "scripted.0's")),
    ("traffic: a route file's vehicle too fast for its type, departing at 7 s",
     [*NONE, "--set", "scenario.traffic={route_files: ['{ROU:<routes><vType id=\"slow\" "
                      "maxSpeed=\"20\"/><vehicle id=\"late\" type=\"slow\" depart=\"7\" "
                      "route=\"road\" departSpeed=\"30\" departPos=\"20\"/></routes>}']}"],
     2, ("traffic.route_files.0", "SUMO refuses it", "too high for the vehicle type 'slow'")),
    ("traffic: a route file SUMO accepts runs",
     [*NONE, "--set", "scenario.traffic={route_files: ['{ROU:<routes><vehicle id=\"x\" "
                      "depart=\"1\" route=\"road\" departPos=\"20\"/></routes>}']}"], 0,
     ()),
    ("sumocfg: a missing additional file",
     [*NONE[:1], "{SC:<route-files value=\"road.rou.xml\"/>=><route-files value=\"road.rou.xml"
                 "\"/><additional-files value=\"gone.add.xml\"/>}", *NONE[2:]], 2,
     ("sumocfg", "additional-files", "gone.add.xml not found")),
    ("sumocfg: an additional file SUMO refuses",
     [*NONE[:1], "{SC:<route-files value=\"road.rou.xml\"/>=><route-files value=\"road.rou.xml"
                 "\"/><additional-files value=\"{ROU:<additional><e1Detector id=\"d\" "
                 "lane=\"nowhere_0\" pos=\"1\" period=\"1\" file=\"d.xml\"/>"
                 "</additional>}\"/>}", *NONE[2:]], 2,
     ("sumocfg", "SUMO refuses", "'nowhere_0' is not known")),
    ("sumocfg: a vehicle named ego in the configuration's route files",
     [*NONE[:1], "{SC:value=\"road.rou.xml\"=>value=\"road.rou.xml,{ROU:<routes><vehicle "
                 "id=\"ego\" depart=\"0\" route=\"road\"/></routes>}\"}", *NONE[2:]], 2,
     ("sumocfg", "vehicle 'ego' of", "the ego's")),
    ("experiment: a malformed route file, before any episode",
     [*SWEEP[:1], "{EXP:grid:=>set: {scenario.traffic: {route_files: ['{ROU:<routes><vehicle "
                  "</routes>}']}}\ngrid:}", *SWEEP[2:]], 2,
     ("set.scenario.traffic", "traffic.route_files.0", "is not valid XML")),
    ("experiment: a flow SUMO refuses, before any episode",
     [*SWEEP[:1], "{EXP:grid:=>set: {scenario.traffic: {flows: [{id: f, depart_speed: x}]}}"
                  "\ngrid:}", *SWEEP[2:]], 2,
     ("set.scenario.traffic", "traffic.flows.0.depart_speed", "SUMO refuses it")),
    # --- issue 24: scenario
    ("a trigger on the vehicle itself",
     [*NONE, "--set", "scenario.dangerous.manoeuvre={type: hold, duration: 1, "
                      "trigger: {gap_below: 5, to: dangerous}}"], 2,
     ("--set scenario.dangerous.manoeuvre=", "dangerous.manoeuvres.0.trigger.to",
      "is the vehicle itself ('dangerous')")),
    ("a scripted vehicle's trigger on itself",
     [*NONE, "--set", "scenario.scripted=[{id: s, lane: 1, offset: 90, manoeuvres: [{type: "
                      "hold, duration: 1, trigger: {ttc_below: 2, to: s}}]}]"], 2,
     ("scripted.0.manoeuvres.0.trigger.to", "is the vehicle itself ('s')")),
    ("experiment: a trigger on the vehicle itself",
     [*SWEEP[:1], "{EXP:grid:=>set: {scenario.dangerous.manoeuvre: {type: hold, duration: 1, "
                  "trigger: {ttc_below: 2, to: dangerous}}}\ngrid:}", *SWEEP[2:]], 2,
     ("smoke.yaml: set.scenario.dangerous.manoeuvres.0.trigger.to", "is the vehicle itself")),
    ("a trigger on the ego",
     [*NONE, "--set", "scenario.dangerous.manoeuvre={type: hold, duration: 1, "
                      "trigger: {gap_below: 5, to: ego}}"], 2,
     ("dangerous.manoeuvres.0.trigger.to", "the ego cannot be")),
    ("a brake above the speed",
     [*NONE, "--set", "scenario.dangerous.manoeuvre.target_speed=20"], 2,
     ("--set scenario.dangerous.manoeuvre.target_speed=20",
      "dangerous.manoeuvres.0.target_speed", "would raise the speed it begins at (12 m/s")),
    ("an accelerate below the speed",
     [*NONE, "--set", "scenario.dangerous.manoeuvre={type: accelerate, target_speed: 2, "
                      "accel: 1}"], 2,
     ("dangerous.manoeuvres.0.target_speed", "would lower the speed it begins at (12 m/s")),
    ("a brake above the speed the one before left",
     [*NONE, "--set", "scenario.dangerous.manoeuvre=[{type: brake, target_speed: 4, decel: 3},"
                      " {type: brake, target_speed: 6, decel: 3}]"], 2,
     ("dangerous.manoeuvres.1.target_speed", "(4 m/s, dangerous.manoeuvres.0.target_speed)")),
    ("experiment: a brake above the speed",
     [*SWEEP[:1], "{EXP:grid:=>set: {scenario.dangerous.speed: 5}\ngrid:}", *SWEEP[2:]], 2,
     ("dangerous.manoeuvres.0.target_speed", "(5 m/s, dangerous.speed)")),
    ("a scripted vehicle without an id",
     [*NONE, "--set", "scenario.scripted=[{id: '', lane: 1, offset: 90}]"], 2,
     ("scripted.0.id", "must be a non-empty vehicle id")),
    ("a background vehicle without an id",
     [*NONE, "--set", "scenario.background=[{id: '', lane: 1, offset: 90}]"], 2,
     ("background.0.id", "must be a non-empty vehicle id")),
    ("a scripted id of a flow's vehicle",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f}]}", "--set",
      "scenario.scripted=[{id: f.0, lane: 1, offset: 90}]"], 2,
     ("scripted.0.id", "'f.0' is the id SUMO gives a vehicle of flow 'f'")),
    ("a background id of a flow's vehicle",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f}]}", "--set",
      "scenario.background=[{id: f.12, lane: 1, offset: 90}]"], 2,
     ("background.0.id", "'f.12' is the id SUMO gives a vehicle of flow 'f'")),
    ("a flow departing beyond its edge",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f, depart_pos: '99999'}]}"], 2,
     ("traffic.flows.0.depart_pos", "on the first edge of its route", "(0 to ", "'99999'")),
    ("a flow departing before its edge",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f, depart_pos: '-5'}]}"], 2,
     ("traffic.flows.0.depart_pos", "on the first edge of its route")),
    # --- issue 24: sweep faults
    ("sweep: zero episode timeout", [*SWEEP, "--episode-timeout", "0"], 2,
     ("--episode-timeout must be a finite number of seconds > 0, got 0.0",)),
    ("sweep: negative episode timeout", [*SWEEP, "--episode-timeout", "-1"], 2,
     ("--episode-timeout must be a finite number of seconds > 0, got -1.0",)),
    ("sweep: NaN episode timeout", [*SWEEP, "--episode-timeout", "nan"], 2,
     ("--episode-timeout must be a finite number of seconds > 0, got nan",)),
    ("sweep: infinite episode timeout", [*SWEEP, "--episode-timeout", "inf"], 2,
     ("--episode-timeout must be a finite number", "got inf (leave it out for no timeout)")),
    ("sweep: episode timeout not a number", [*SWEEP, "--episode-timeout", "soon"], 2,
     ("--episode-timeout", "invalid float value: 'soon'")),
    ("sweep: episode timeout with dask", [*SWEEP, "--executor", "dask", "--scheduler",
                                          "tcp://127.0.0.1:1", "--episode-timeout=-inf"], 2,
     ("--episode-timeout must be a finite number of seconds > 0, got -inf",)),
    ("run: zero episode timeout", [*NONE, "--episode-timeout", "0"], 2,
     ("--episode-timeout must be a finite number of seconds > 0, got 0.0",)),
    ("run: NaN episode timeout", [*NONE, "--episode-timeout", "NaN"], 2,
     ("--episode-timeout must be a finite number of seconds > 0, got nan",)),
    ("run: negative episode timeout", [*NONE, "--episode-timeout", "-0.5"], 2,
     ("--episode-timeout must be a finite number of seconds > 0, got -0.5",)),
    # --- issue 22: sensors
    ("sensors: unknown sensor", [*NONE, "--set", "sensors.lidar.range_max=50"], 2,
     ("--set sensors.lidar.range_max=50", "sensors.lidar: unknown key; allowed: preset, "
      "radar, camera, tracker")),
    ("sensors: unknown radar key", [*NONE, "--set", "sensors.radar.rnge_max=50"], 2,
     ("sensors.radar.rnge_max: unknown key; allowed: enabled, range_max, fov",)),
    ("sensors: unknown tracker key", [*NONE, "--set", "sensors.tracker.hold=2"], 2,
     ("sensors.tracker.hold: unknown key; allowed: confirm, coast, jerk_sigma, "
      "manoeuvre_jerk_sigma, manoeuvre_switch, lateral_sigma",)),
    ("sensors: not a mapping", [*NONE, "--set", "sensors=3"], 2,
     ("sensors: must be a mapping, got int",)),
    ("sensors: radar not a mapping", [*NONE, "--set", "sensors.radar=[1]"], 2,
     ("sensors.radar: must be a mapping, got list",)),
    ("sensors: unknown preset", [*NONE, "--set", "sensors.preset=perfect"], 2,
     ("--set sensors.preset='perfect'", "sensors.preset: must be one of ideal, production, "
      "got 'perfect'")),
    ("sensors: preset not a name", [*NONE, "--set", "sensors.preset=1"], 2,
     ("sensors.preset: must be one of ideal, production, got 1",)),
    ("sensors: preset in a mapping", [*NONE, "--set", "sensors={preset: best}"], 2,
     ("sensors.preset: must be one of ideal, production, got 'best'",)),
    ("sensors: enabled not a bool", [*NONE, "--set", "sensors.radar.enabled=maybe"], 2,
     ("sensors.radar.enabled: must be true or false, got 'maybe'",)),
    ("sensors: occlusion not a bool", [*NONE, "--set", "sensors.camera.occlusion=1"], 2,
     ("sensors.camera.occlusion: must be true or false, got 1",)),
    ("sensors: zero range", [*NONE, "--set", "sensors.radar.range_max=0"], 2,
     ("sensors.radar.range_max: must be in (0, .inf], got 0.0",)),
    ("sensors: negative range", [*NONE, "--set", "sensors.camera.range_max=-5"], 2,
     ("sensors.camera.range_max: must be in (0, .inf], got -5.0",)),
    ("sensors: NaN range", [*NONE, "--set", "sensors.radar.range_max=.nan"], 2,
     ("sensors.radar.range_max: must be a number or .inf, got nan",)),
    ("sensors: range not a number", [*NONE, "--set", "sensors.radar.range_max=far"], 2,
     ("sensors.radar.range_max: must be a number, got str 'far'",)),
    ("sensors: zero fov", [*NONE, "--set", "sensors.radar.fov=0"], 2,
     ("sensors.radar.fov: must be in (0, 360], got 0.0",)),
    ("sensors: fov above 360", [*NONE, "--set", "sensors.camera.fov=361"], 2,
     ("sensors.camera.fov: must be in (0, 360], got 361.0",)),
    ("sensors: infinite fov", [*NONE, "--set", "sensors.camera.fov=.inf"], 2,
     ("sensors.camera.fov: must be finite, got inf",)),
    ("sensors: p_detect above 1", [*NONE, "--set", "sensors.radar.p_detect=1.5"], 2,
     ("sensors.radar.p_detect: must be in [0, 1], got 1.5",)),
    ("sensors: negative p_detect", [*NONE, "--set", "sensors.camera.p_detect=-0.1"], 2,
     ("sensors.camera.p_detect: must be in [0, 1], got -0.1",)),
    ("sensors: p_detect_occluded above 1",
     [*NONE, "--set", "sensors.radar.p_detect_occluded=2"], 2,
     ("sensors.radar.p_detect_occluded: must be in [0, 1], got 2.0",)),
    ("sensors: negative range noise", [*NONE, "--set", "sensors.radar.sigma_range=-1"], 2,
     ("sensors.radar.sigma_range: must be in [0, inf), got -1.0",)),
    ("sensors: range noise fraction above 1",
     [*NONE, "--set", "sensors.camera.sigma_range_frac=2"], 2,
     ("sensors.camera.sigma_range_frac: must be in [0, 1], got 2.0",)),
    ("sensors: negative range-rate noise",
     [*NONE, "--set", "sensors.radar.sigma_range_rate=-0.1"], 2,
     ("sensors.radar.sigma_range_rate: must be in [0, inf), got -0.1",)),
    ("sensors: NaN lateral noise", [*NONE, "--set", "sensors.camera.sigma_lateral=.nan"], 2,
     ("sensors.camera.sigma_lateral: must be finite, got nan",)),
    ("sensors: negative latency", [*NONE, "--set", "sensors.radar.latency=-0.1"], 2,
     ("sensors.radar.latency: must be in [0, 2], got -0.1",)),
    ("sensors: latency beyond 2 s", [*NONE, "--set", "sensors.camera.latency=3"], 2,
     ("sensors.camera.latency: must be in [0, 2], got 3.0",)),
    ("sensors: latency not a multiple of the step",
     [*NONE, "--set", "sensors.radar.latency=0.15"], 2,
     ("sensors.radar.latency: must be a whole multiple of the scenario's step_length (0.1 s), "
      "got 0.15",)),
    ("sensors: latency not a multiple of the scenario's step",
     [*NONE, "--set", "sensors.preset=ideal", "--set", "sensors.camera.latency=0.1", "--set",
      "scenario.step_length=0.25",
      "--set", "scenario.duration=8.0", "--set", "planner.dt=0.5"], 2,
     ("sensors.camera.latency: must be a whole multiple of the scenario's step_length "
      "(0.25 s), got 0.1",)),
    ("experiment: sensor latency not a multiple of the step",
     [*SWEEP[:1], "{EXP:grid:=>set: {sensors.camera.latency: 0.05}\ngrid:}", *SWEEP[2:]], 2,
     ("smoke.yaml (method pomdp, scenario hard_brake", "sensors.camera.latency",
      "whole multiple of the scenario's step_length (0.1 s), got 0.05")),
    ("experiment: unknown sensor preset on the grid",
     [*SWEEP[:1], "{EXP:driver.T_D: [0.8, 1.2]=>sensors.preset: [ideal, noisy]}",
      *SWEEP[2:]], 2, ("grid value 'noisy'", "sensors.preset: must be one of ideal, "
                       "production")),
    ("sensors: negative false-target rate", [*NONE, "--set", "sensors.radar.false_rate=-1"],
     2, ("sensors.radar.false_rate: must be in [0, 10], got -1.0",)),
    ("sensors: false-target rate too high", [*NONE, "--set", "sensors.radar.false_rate=100"],
     2, ("sensors.radar.false_rate: must be in [0, 10], got 100.0",)),
    ("sensors: zero false-target duration",
     [*NONE, "--set", "sensors.camera.false_duration=0"], 2,
     ("sensors.camera.false_duration: must be in (0, 10], got 0.0",)),
    ("sensors: confirm zero", [*NONE, "--set", "sensors.tracker.confirm=0"], 2,
     ("sensors.tracker.confirm: must be in [1, 50]",)),
    ("sensors: confirm not an integer", [*NONE, "--set", "sensors.tracker.confirm=1.5"], 2,
     ("sensors.tracker.confirm: must be an integer, got float 1.5",)),
    ("sensors: negative coast", [*NONE, "--set", "sensors.tracker.coast=-1"], 2,
     ("sensors.tracker.coast: must be in [0, 50]",)),
    ("aeb: independent not a boolean", [*NONE, "--set", "aeb.independent=maybe"], 2,
     ("aeb.independent: must be true or false, got 'maybe'",)),
    ("aeb: negative trigger margin", [*NONE, "--set", "aeb.trigger_margin=-1"], 2,
     ("aeb.trigger_margin: must be in [0, 2], got -1.0",)),
    ("aeb: trigger margin too long", [*NONE, "--set", "aeb.trigger_margin=3"], 2,
     ("aeb.trigger_margin: must be in [0, 2], got 3.0",)),
    ("aeb: negative minimum speed", [*NONE, "--set", "aeb.min_speed=-2"], 2,
     ("aeb.min_speed: must be in [0, 70], got -2.0",)),
    ("aeb: unknown key", [*NONE, "--set", "aeb.brake=1"], 2,
     ("aeb.brake: unknown key; allowed: independent, trigger_margin, min_speed",)),
    ("estimator: no deceleration points", [*NONE, "--set", "estimator.brake_decel_points=0"],
     2, ("estimator.brake_decel_points: must be in [1, 25]",)),
    ("estimator: too many deceleration points",
     [*NONE, "--set", "estimator.brake_decel_points=26"], 2,
     ("estimator.brake_decel_points: must be in [1, 25]",)),
    ("estimator: deceleration points not an integer",
     [*NONE, "--set", "estimator.brake_decel_points=2.5"], 2,
     ("estimator.brake_decel_points: must be an integer, got float 2.5",)),
    ("planner: negative risk bound", [*NONE, "--set", "planner.max_collision_risk=-0.1"], 2,
     ("planner.max_collision_risk: must be in [0, 1], got -0.1",)),
    ("planner: risk bound above one", [*NONE, "--set", "planner.max_collision_risk=2"], 2,
     ("planner.max_collision_risk: must be in [0, 1], got 2.0",)),
    ("planner: risk bound not a number", [*NONE, "--set", "planner.max_collision_risk=low"],
     2, ("planner.max_collision_risk:",)),
    ("sensors: zero jerk sigma", [*NONE, "--set", "sensors.tracker.jerk_sigma=0"], 2,
     ("sensors.tracker.jerk_sigma: must be in (0, 1000], got 0.0",)),
    ("sensors: manoeuvre jerk sigma not a number",
     [*NONE, "--set", "sensors.tracker.manoeuvre_jerk_sigma=fast"], 2,
     ("sensors.tracker.manoeuvre_jerk_sigma:",)),
    ("sensors: negative manoeuvre jerk sigma",
     [*NONE, "--set", "sensors.tracker.manoeuvre_jerk_sigma=-5"], 2,
     ("sensors.tracker.manoeuvre_jerk_sigma: must be in (0, 1000], got -5.0",)),
    ("sensors: manoeuvre switch above one half",
     [*NONE, "--set", "sensors.tracker.manoeuvre_switch=0.7"], 2,
     ("sensors.tracker.manoeuvre_switch: must be in [0, 0.5], got 0.7",)),
    ("sensors: infinite lateral sigma", [*NONE, "--set", "sensors.tracker.lateral_sigma=.inf"],
     2, ("sensors.tracker.lateral_sigma: must be finite, got inf",)),
    ("sensors: camera occlusion sees through",
     [*NONE, "--set", "sensors.camera.occlusion=true", "--set",
      "sensors.camera.p_detect_occluded=0.5"], 2,
     ("sensors.camera: occlusion is true, so p_detect_occluded must be 0 (a camera does not "
      "see through a vehicle), got 0.5",)),
    ("sensors: camera occlusion with the ideal p_detect_occluded",
     [*NONE, "--set", "sensors.preset=ideal", "--set", "sensors.camera.occlusion=true"], 2,
     ("--set sensors.camera.occlusion=True", "p_detect_occluded must be 0", "got 1.0")),
    ("sensors: production camera made to see through",
     [*NONE, "--set", "sensors.preset=production", "--set",
      "sensors.camera.p_detect_occluded=0.3"], 2,
     ("sensors.camera: occlusion is true, so p_detect_occluded must be 0", "got 0.3")),
    ("sensors: no sensor fitted",
     [*NONE, "--set", "sensors.radar.enabled=false", "--set", "sensors.camera.enabled=false"],
     2, ("sensors: at least one of radar.enabled and camera.enabled must be true",)),
    ("sensors: config prints a bad key", ["config", "--set", "sensors.camera.fov=-1"], 2,
     ("sensors.camera.fov: must be in (0, 360], got -1.0",)),
    # --- issue 22: driver monitoring
    ("dms: not a mapping", [*NONE, "--set", "driver_monitoring=camera"], 2,
     ("driver_monitoring: must be a mapping, got str",)),
    ("dms: unknown key", [*NONE, "--set", "driver_monitoring.rate=10"], 2,
     ("driver_monitoring.rate: unknown key; allowed: enabled, p_eyes_on, accuracy, latency, "
      "dropout",)),
    ("dms: enabled not a bool", [*NONE, "--set", "driver_monitoring.enabled=yes please"], 2,
     ("driver_monitoring.enabled: must be true or false, got 'yes please'",)),
    ("dms: enabled a number", [*NONE, "--set", "driver_monitoring.enabled=1"], 2,
     ("driver_monitoring.enabled: must be true or false, got 1",)),
    ("dms: p_eyes_on not a mapping", [*NONE, "--set", "driver_monitoring.p_eyes_on=0.8"], 2,
     ("driver_monitoring.p_eyes_on: must be a mapping, got float",)),
    ("dms: p_eyes_on unknown behaviour",
     [*NONE, "--set", "driver_monitoring.p_eyes_on.delay=0.5"], 2,
     ("driver_monitoring.p_eyes_on.delay: unknown key; allowed: safe, blind, brake",)),
    ("dms: p_eyes_on.safe above 1", [*NONE, "--set", "driver_monitoring.p_eyes_on.safe=1.2"],
     2, ("driver_monitoring.p_eyes_on.safe: must be in [0, 1], got 1.2",)),
    ("dms: p_eyes_on.blind negative",
     [*NONE, "--set", "driver_monitoring.p_eyes_on.blind=-0.1"], 2,
     ("driver_monitoring.p_eyes_on.blind: must be in [0, 1], got -0.1",)),
    ("dms: p_eyes_on.brake NaN", [*NONE, "--set", "driver_monitoring.p_eyes_on.brake=.nan"],
     2, ("driver_monitoring.p_eyes_on.brake: must be finite, got nan",)),
    ("dms: p_eyes_on.safe a word",
     [*NONE, "--set", "driver_monitoring.p_eyes_on.safe=mostly"], 2,
     ("driver_monitoring.p_eyes_on.safe: must be a number, got str 'mostly'",)),
    ("dms: accuracy below chance", [*NONE, "--set", "driver_monitoring.accuracy=0.3"], 2,
     ("driver_monitoring.accuracy: must be in [0.5, 1], got 0.3",)),
    ("dms: accuracy above 1", [*NONE, "--set", "driver_monitoring.accuracy=93"], 2,
     ("driver_monitoring.accuracy: must be in [0.5, 1], got 93.0",)),
    ("dms: accuracy infinite", [*NONE, "--set", "driver_monitoring.accuracy=.inf"], 2,
     ("driver_monitoring.accuracy: must be finite, got inf",)),
    ("dms: negative latency", [*NONE, "--set", "driver_monitoring.latency=-0.1"], 2,
     ("driver_monitoring.latency: must be in [0, 2], got -0.1",)),
    ("dms: latency beyond 2 s", [*NONE, "--set", "driver_monitoring.latency=5"], 2,
     ("driver_monitoring.latency: must be in [0, 2], got 5.0",)),
    ("dms: latency not a number", [*NONE, "--set", "driver_monitoring.latency=fast"], 2,
     ("driver_monitoring.latency: must be a number, got str 'fast'",)),
    ("dms: latency not a multiple of the step",
     [*NONE, "--set", "driver_monitoring.enabled=true", "--set",
      "driver_monitoring.latency=0.15"], 2,
     ("driver_monitoring.latency: must be a whole multiple of the scenario's step_length "
      "(0.1 s), got 0.15",)),
    ("experiment: dms latency not a multiple of the step",
     [*SWEEP[:1], "{EXP:grid:=>set: {driver_monitoring.enabled: true, "
      "driver_monitoring.latency: 0.05}\ngrid:}", *SWEEP[2:]], 2,
     ("smoke.yaml (method pomdp, scenario hard_brake", "driver_monitoring.latency",
      "whole multiple of the scenario's step_length (0.1 s), got 0.05")),
    ("dms: dropout above 1", [*NONE, "--set", "driver_monitoring.dropout=1.5"], 2,
     ("driver_monitoring.dropout: must be in [0, 1], got 1.5",)),
    ("dms: negative dropout", [*NONE, "--set", "driver_monitoring.dropout=-0.05"], 2,
     ("driver_monitoring.dropout: must be in [0, 1], got -0.05",)),
    ("dms: truth may not set the camera", [*NONE, "--set",
                                           "truth.driver_monitoring.enabled=true"], 2,
     ("truth.driver_monitoring", "unknown key")),
    ("dms: config prints a bad key", ["config", "--set", "driver_monitoring.dropout=2"], 2,
     ("driver_monitoring.dropout: must be in [0, 1], got 2.0",)),
    # --- issue 24: review, outputs and reports
    ("run: --out a sweep's directory",
     ["run", "{S}", "--method", "none", "--out", "{EXPDIR:{EP_HEADER}\n{EP_ROW}\n}"], 2,
     ("--out ", "exp_dir: holds a sweep's results (experiment.yaml)", "choose another --out")),
    ("report: a sweep's directory with one run's files in it",
     ["report", "{BOTHDIR:{EP_HEADER}\n{EP_ROW}\n{EP_ROW:seed=18}\n}"], 2,
     ("both_dir: holds both a sweep's files (experiment.yaml) and one run's",
      "steps.csv, timing.csv, scenario.yaml, config.yaml")),
    ("report: an episode on two lines",
     ["report", "{EXPDIR:{EP_HEADER}\n{EP_ROW}\n{EP_ROW}\n}"], 2,
     ("exp_dir/episodes.csv: line 3: the episode (scenario hard_brake, method ttc, d_gap 13.5, "
      "seed 17) is on line 2 too",)),
    ("report: a method the experiment has not",
     ["report", "{EXPDIR:{EP_HEADER}\n{EP_ROW}\n{EP_ROW:method=m}\n}"], 2,
     ("exp_dir/episodes.csv: line 3: method 'm' is not one of experiment.yaml's methods "
      "(none, ttc)",)),
    ("report: a d_gap the experiment has not",
     ["report", "{EXPDIR:{EP_HEADER}\n{EP_ROW}\n{EP_ROW:d_gap=8.5}\n}"], 2,
     ("exp_dir/episodes.csv: line 3: d_gap 8.5 is not one of experiment.yaml's gaps (13.5)",)),
    ("report: a cell short of its replicates",
     ["report", "{EXPDIR:{EP_HEADER}\n{EP_ROW}\n}"], 2,
     ("exp_dir/episodes.csv: cell scenario hard_brake, d_gap 13.5, method none: 0 episode(s) "
      "+ 0 failure(s) in failures.csv, but experiment.yaml has 2 (2 replicate(s))",)),
    ("report: grid columns the experiment has not",
     ["report", "{DIR:{EP_HEADER}\n{EP_ROW}\n}"], 2,
     ("sweep_dir/episodes.csv: line 1: its grid columns are none, experiment.yaml's grid "
      "['driver.T_D']",)),
    ("run: --out ''", ["run", "{S}", "--method", "none", "--out", ""], 2,
     ("--out: is empty; give a directory",)),
    ("sweep: --out ''", ["sweep", "{EXP:}", "--out", ""], 2,
     ("--out: is empty; give a directory",)),
    ("report: DIR ''", ["report", ""], 2, ("report DIR: is empty; give a directory",)),
    ("schema: --out ''", ["schema", "config", "--out", ""], 2,
     ("--out: is empty; give a file name",)),
    ("run: --out name too long", ["run", "{S}", "--method", "none", "--out", "{LONG}"], 2,
     ("--out ", "File name too long")),
    ("sweep: --out name too long", ["sweep", "{EXP:}", "--out", "{LONG}"], 2,
     ("--out ", "File name too long")),
    ("report: DIR name too long", ["report", "{LONG}"], 2,
     ("report DIR ", "cannot be used: File name too long")),
    ("schema: --out name too long", ["schema", "config", "--out", "{LONG}"], 2,
     ("--out ", "File name too long")),
    ("run: scenario name too long", ["run", "{LONG}", "--method", "none", "--out", "{OUT}"], 2,
     ("aaaa: File name too long",)),
    ("sweep: experiment name too long", ["sweep", "{LONG}", "--out", "{OUT}"], 2,
     ("aaaa: File name too long",)),
    ("run: --config name too long", [*NONE, "--config", "{LONG}"], 2,
     ("aaaa: File name too long",)),
    ("run: plug-in file name too long",
     ["run", "{S}", "--method", "{LONG}.py:X", "--out", "{OUT}"], 2,
     ("--method ", "aaaa.py:X: cannot be used: File name too long")),
    ("run: --out through a loop of links", ["run", "{S}", "--method", "none", "--out",
                                            "{LOOP}/x"], 2,
     ("--out ", "loop is a broken symbolic link")),
    ("report: DIR a loop of links", ["report", "{LOOP}"], 2,
     ("loop: is not a directory",)),
    ("run: plug-in file a loop of links",
     ["run", "{S}", "--method", "{LOOP}.py:X", "--out", "{OUT}"], 2,
     ("--method: ", "loop.py:X'", "not found")),
    ("run: scenario under a file", ["run", "{FILE}/s.yaml", "--method", "none", "--out",
                                    "{OUT}"], 2, ("afile.yaml/s.yaml: file not found",)),
    ("sweep: --sumo-output-replicates 0",
     [*SWEEP, "--sumo-output", "fcd", "--sumo-output-replicates", "0"], 2,
     ("--sumo-output-replicates must be >= 1, got 0", "give no --sumo-output")),
    # --- issue 22: defaults
    ("defaults: the production latency on a 0.25 s step",
     [*NONE, "--set", "scenario.step_length=0.25", "--set", "scenario.duration=8.0", "--set",
      "planner.dt=0.5"], 2,
     ("sensors.radar.latency: must be a whole multiple of the scenario's step_length (0.25 s), "
      "got 0.1 (sensors.preset production's value: set sensors.radar.latency to a multiple "
      "of the step)",)),
    ("defaults: a whole camera section over the production one",
     [*NONE, "--set", "sensors.camera={p_detect_occluded: 0.5}"], 2,
     ("--set sensors.camera={'p_detect_occluded': 0.5}: sensors.camera: occlusion is true, so "
      "p_detect_occluded must be 0", "got 0.5")),
    ("defaults: a null sensor preset", [*NONE, "--set", "sensors.preset=null"], 2,
     ("--set sensors.preset=None: sensors.preset: must be one of ideal, production, got None",)),
    ("defaults: an unknown predictor", [*NONE, "--set", "planner.predictor=script"], 2,
     ("planner.predictor: must be one of", "got 'script'")),
    # --- issue 24: review, loaders and SUMO
    ("review: a background id of a route file's flow vehicle",
     [*NONE, "--set", "scenario.traffic={route_files: [{DATA}/gflow.rou.xml]}", "--set",
      "scenario.background=[{id: g.0, lane: 1, offset: 90}]"], 2,
     ("background.0.id", "'g.0' is the id SUMO gives a vehicle of flow 'g'", "gflow.rou.xml")),
    ("review: a scripted id of a flow in the configuration's route files",
     [*NONE[:1], "{SC:value=\"road.rou.xml\"=>value=\"road.rou.xml,{DATA}/gflow.rou.xml\"}",
      *NONE[2:], "--set", "scenario.scripted=[{id: g.3, lane: 1, offset: 90}]"], 2,
     ("scripted.0.id", "'g.3' is the id SUMO gives a vehicle of flow 'g'", "gflow.rou.xml")),
    ("review: FLOW.01 is no flow vehicle's id (SUMO writes no leading zero): runs",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f}]}", "--set",
      "scenario.background=[{id: f.01, lane: 1, offset: 90}]"], 0, ()),
    ("review: an ISO-8859-1 route file runs",
     [*NONE, "--set", "scenario.traffic={route_files: [{DATA}/latin1.rou.xml]}"], 0, ()),
    ("review: a route file not in its encoding",
     [*NONE, "--set", "scenario.traffic={route_files: [{DATA}/nonutf.rou.xml]}"], 2,
     ("traffic.route_files.0", "nonutf.rou.xml is not valid XML", "encoding", "line 2")),
    ("review: a UTF-16 scenario", ["run", "{DATA}/bin.yaml", "--method", "none", "--out",
                                   "{OUT}"], 2, ("bin.yaml: not UTF-8 text",)),
    ("review: a UTF-16 experiment", ["sweep", "{DATA}/bin.yaml", "--out", "{OUT}"], 2,
     ("bin.yaml: not UTF-8 text",)),
    ("review: a UTF-16 --config", [*NONE, "--config", "{DATA}/bin.yaml"], 2,
     ("bin.yaml: not UTF-8 text",)),
    ("review: a directory as the scenario", ["run", "{DATA}", "--method", "none", "--out",
                                             "{OUT}"], 2, ("review2: is a directory",)),
    ("review: a directory as the experiment", ["sweep", "{DATA}", "--out", "{OUT}"], 2,
     ("review2: is a directory",)),
    ("review: a directory as --config", [*NONE, "--config", "{DATA}"], 2,
     ("review2: is a directory",)),
    ("review: a directory as the experiment's config",
     [*SWEEP[:1], "{EXP:name: smoke=>name: smoke\nconfig: {DATA}}", *SWEEP[2:]], 2,
     ("smoke.yaml: config: configuration file", "is a directory")),
    ("review: a directory as an experiment's scenario",
     [*SWEEP[:1], "{EXP:../sumo_scenarios/cut_in/scenario.yaml=>{DATA}}", *SWEEP[2:]], 2,
     ("scenarios.1: scenario file", "is a directory")),
    ("review: a plug-in check that never returns, bounded by --episode-timeout",
     [*SWEEP[:1], "{EXP:methods: [pomdp, rule_reissue]=>methods: [none, {R2}:HangCheck]}",
      *SWEEP[2:], "--episode-timeout", "1"], 2,
     ("smoke.yaml: methods.1: method", "HangCheck': its check() did not return within "
      "--episode-timeout 1 s",)),
    ("review: a plug-in constructor that never returns, bounded by --episode-timeout",
     [*SWEEP[:1], "{EXP:methods: [pomdp, rule_reissue]=>methods: [none, {R2}:HangInit]}",
      *SWEEP[2:], "--episode-timeout", "1"], 2,
     ("smoke.yaml: methods.1: method", "HangInit': building it (import and constructor) did "
      "not return within --episode-timeout 1 s",)),
    ("review: run, a plug-in constructor that never returns",
     [*RUN, "--method", "{R2}:HangInit", "--episode-timeout", "1"], 2,
     ("--method: method", "HangInit': building it (import and constructor) did not return "
      "within --episode-timeout 1 s",)),
    ("review: a plug-in check's ConfigError on a grid point",
     [*SWEEP[:1], "{EXP:methods: [pomdp, rule_reissue]=>methods: [none, {R2}:ShortHorizon]|"
                  "driver.T_D: [0.8, 1.2]=>planner.horizon: [4, 6]|" + HARD_BRAKE_ONLY + "}",
      *SWEEP[2:]], 2,
     ("smoke.yaml (method ", "ShortHorizon, scenario hard_brake, planner.horizon=6): "
      "shorthorizon: planner.horizon: must be <= 5",)),
    ("review: a background id with a space",
     [*NONE, "--set", "scenario.background=[{id: a b, lane: 1, offset: 90}]"], 2,
     ("background.0.id: 'a b': SUMO refuses it as a vehicle id", "invalid characters")),
    ("review: a scripted id with a space",
     [*NONE, "--set", "scenario.scripted=[{id: s 1, lane: 1, offset: 90}]"], 2,
     ("scripted.0.id: 's 1': SUMO refuses it as a vehicle id", "invalid characters")),
    ("review: a background id with XML's special characters",
     [*NONE, "--set", "scenario.background=[{id: 'a&b<c', lane: 1, offset: 90}]"], 2,
     ("background.0.id: 'a&b<c': SUMO refuses it", "invalid characters")),
    ("review: the speed a brake begins at, from --set",
     [*NONE, "--set", "scenario.dangerous.speed=7"], 2,
     ("--set scenario.dangerous.speed=7: dangerous.speed: dangerous.manoeuvres.0.target_speed:"
      " a brake to 8 m/s would raise the speed it begins at (7 m/s, dangerous.speed)",)),
    ("review: the speed a brake begins at, from the experiment's set",
     [*SWEEP[:1], "{EXP:grid:=>set: {scenario.dangerous.speed: 7}\ngrid:|" + HARD_BRAKE_ONLY
      + "}", *SWEEP[2:]], 2,
     ("smoke.yaml: set.scenario.dangerous.speed: dangerous.manoeuvres.0.target_speed",)),
    ("review: the speed a brake begins at, from a grid value",
     [*SWEEP[:1], "{EXP:driver.T_D: [0.8, 1.2]=>scenario.dangerous.speed: [12.0, 7.0]|"
      + HARD_BRAKE_ONLY + "}",
      *SWEEP[2:]], 2,
     ("smoke.yaml (grid value 7.0): grid.scenario.dangerous.speed: "
      "dangerous.manoeuvres.0.target_speed",)),
    ("review: a second flow beginning after the episode",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f}, {id: g, begin: 20}]}"], 2,
     ("traffic.flows.1.begin: must be before the episode's end (8 s), got 20",)),
    ("review: a speed factor unbounded below",
     [*NONE, "--set", "scenario.traffic={flows: [{id: f, speed_factor: 'norm(1,0.1)'}]}"], 2,
     ("traffic.flows.0.speed_factor", "unbounded below", "norm(1,0.1,0.2,2)")),
    # --- issue 26: OpenSCENARIO files ({XOSC:N|old=>new}: a copy of ALKS template 4_N)
    ("xosc: an element outside the subset",
     ["run", "{XOSC:4_1_cut_in_no_collision|<LaneChangeAction>=><LateralDistanceAction>|"
      "</LaneChangeAction>=></LateralDistanceAction>}", "--method", "none", "--out", "{OUT}"],
     2, ("template.xosc:180: LateralDistanceAction: is not supported in LateralAction",
         "warnsim reads: LaneChangeAction, LaneOffsetAction")),
    ("xosc: a lane offset of another shape",
     ["run", "{XOSC:1_2_swerving_lead_vehicle|dynamicsShape=\"sinusoidal\"=>"
      "dynamicsShape=\"cubic\"}", "--method", "none", "--out", "{OUT}"], 2,
     ("LaneOffsetActionDynamics.dynamicsShape: 'cubic' is not supported; allowed: sinusoidal",)),
    ("xosc: a pedestrian that walks",
     ["run", "{XOSC:2_3_crossing_pedestrian}", "--method", "none", "--out", "{OUT}"], 2,
     ("template.xosc:158: FollowTrajectoryAction: is not supported",)),
    ("xosc: malformed XML",
     ["run", "{XOSC:4_1_cut_in_no_collision|</Storyboard>=>}", "--method", "none", "--out",
      "{OUT}"], 2, ("template.xosc:", "XML: not well-formed: mismatched tag")),
    ("xosc: the OpenDRIVE file missing",
     ["run", "{XOSC:4_1_cut_in_no_collision|alks_road_straight.xodr=>nope.xodr}", "--method",
      "none", "--out", "{OUT}"], 2, ("LogicFile.filepath: OpenDRIVE file", "nope.xodr not found")),
    ("xosc: a catalog entry not found",
     ["run", "{XOSC:4_1_cut_in_no_collision|entryName=\"car_ego\"=>entryName=\"car_egoo\"}",
      "--method", "none", "--out", "{OUT}"], 2,
     ("CatalogReference.entryName: catalog 'vehicle_catalog' has no entry 'car_egoo'",
      "entries: bus, car, car_ego")),
    ("xosc: a parameter never declared",
     ["run", "{XOSC:4_1_cut_in_no_collision|\"$CutInVehicle_Model\"=>\"$NoSuchModel\"}",
      "--method", "none", "--out", "{OUT}"], 2,
     ("CatalogReference.entryName: parameter $NoSuchModel is not declared",)),
    ("xosc: an expression that does not evaluate",
     ["run", "{XOSC:4_1_cut_in_no_collision|/ 3.6=>/ 0}", "--method", "none", "--out",
      "{OUT}"], 2, ("ValueConstraint.value: expression", "does not evaluate: division by zero")),
    ("xosc: a parameter outside its constraints",
     ["run", "{XOSC:4_1_cut_in_no_collision|parameterType=\"double\" value=\"60.0\"=>"
      "parameterType=\"double\" value=\"70.0\"}", "--method", "none", "--out", "{OUT}"], 2,
     ("the parameters break their constraints", "Ego_InitSpeed_Ve0_kph = 70.0 meets none")),
    ("xosc: a variation's run out of range",
     ["run", "{VAR:6_2_lateral_detection_range}#7", "--method", "none", "--out", "{OUT}"], 2,
     ("variation.xosc: is a variation of 2 runs", "K from 0 to 1 (got '7')")),
    ("xosc: a concrete scenario named as a run",
     ["run", "{XOSC:4_1_cut_in_no_collision}#3", "--method", "none", "--out", "{OUT}"], 2,
     ("is a concrete OpenSCENARIO scenario, not a variation: drop '#3'",)),
    ("xosc: no ego",
     ["import", "{XOSC:4_1_cut_in_no_collision}", "--ego", "Nobody", "--out", "{OUT}"], 2,
     ("Entities: no entity 'Nobody' (--ego); entities: Ego, CutInVehicle",)),
    ("xosc: only the ego",
     ["run", "{XOSC:1_1_free_driving}", "--method", "none", "--out", "{OUT}"], 2,
     ("Storyboard: no entity besides the ego (Ego) starts ahead of it or in another lane",)),
    ("sweep: --variation-sample with an experiment YAML",
     [*SWEEP, "--variation-sample", "3"], 2,
     ("--variation-sample is only for an OpenSCENARIO file given as the experiment",)),
    ("sweep: --variation-sample 0",
     ["sweep", "{VAR:6_1_forward_detection_range}", "--out", "{OUT}", "--variation-sample",
      "0"], 2, ("--variation-sample must be >= 1, got 0",)),
    ("scenario: a lateral offset out of its lane",
     [*NONE, "--set", "scenario.dangerous.lateral_offset=2.0"], 2,
     ("dangerous.lateral_offset", "outside its lane 0 (3.2 m wide: at most 1.6 m")),
    ("scenario: a lateral offset beyond any lane",
     [*NONE, "--set", "scenario.dangerous.lateral_offset=9"], 2,
     ("dangerous.lateral_offset", "must be in [-5, 5], got 9.0")),
    ("scenario: a negative gap in the ego's lane",
     [*NONE, "--set", "scenario.dangerous.d_gap=-3"], 2,
     ("dangerous.d_gap", ">= 0 m in the ego's lane (negative only in another lane")),
    ("scenario: a lane offset of 0",
     [*NONE, "--set", "scenario.dangerous.manoeuvre={type: lane_offset, offset: 0, "
                      "duration: 1}"], 2, ("manoeuvre.offset", "not 0")),
    ("scenario: a lane offset beside a lane change",
     [*NONE, "--set", "scenario.dangerous.manoeuvre={type: cut_out, to_lane: 1, duration: 1}",
      "--set", "scenario.scripted=[{id: s, lane: 1, offset: 60, speed: 11, vtype: car, "
               "manoeuvres: [{type: lane_offset, offset: 1, duration: 1}]}]"], 2,
     ("scripted.0.manoeuvres", "exclude each other")),
    ("scenario: a lane change's target speed without its rate",
     [*NONE, "--set", "scenario.dangerous.manoeuvre={type: cut_out, to_lane: 1, duration: 1, "
                      "target_speed: 5}"], 2,
     ("manoeuvre.accel", "takes target_speed and accel together")),
    ("export: not an .xosc file name",
     ["export", "{S}", "--out", "{DATA}/case.yaml"], 2, ("must be a .xosc file name",)),
    ("export: a scenario SUMO's traffic drives",
     ["export", "{S}", "--out", "{DATA}/case.xosc"], 2,
     ("background: SUMO drives these vehicles",)),
    ("run: --ego with a scenario YAML", [*NONE, "--ego", "Hero"], 2,
     ("--ego is only for an OpenSCENARIO scenario",)),
    ("run: --ego naming no entity",
     ["run", "{XOSC:4_1_cut_in_no_collision}", "--ego", "Nobody", "--method", "none", "--out",
      "{OUT}"], 2, ("no entity 'Nobody' (--ego)",)),
    ("experiment: a variation sample of 0",
     [*SWEEP[:1], "{EXP:name: smoke=>name: smoke\nvariation_sample: 0}", *SWEEP[2:]], 2,
     ("variation_sample: must be an integer >= 1",)),
]


def _edited(body: str, pairs: str, once: bool = False) -> str:
    """``body`` with each ``old=>new`` of ``pairs`` (``|``-separated) replaced (``once``: its
    first occurrence only); each ``old`` must be there."""
    for pair in filter(None, pairs.split("|")):
        old, new = pair.split("=>")
        assert old in body, old
        body = body.replace(old, new, 1 if once else -1)
    return body


def _expand(arg: str, tmp: Path) -> str:
    out = tmp / "out"
    text = arg.replace("{S}", str(SCENARIO)).replace("{OUT}", str(out))
    afile = tmp / "afile.yaml"
    afile.write_text("a: [unclosed\n")
    text = text.replace("{FILE}", str(afile)).replace("{PLUG}", str(PLUG))
    text = text.replace("{PLUGDIR}", str(PLUG.parent))
    text = text.replace("{LONG}", str(tmp / ("a" * 300)))  # a name longer than NAME_MAX
    if "{LOOP}" in text:  # a symbolic link to itself
        loop = tmp / "loop"
        if not loop.is_symlink():
            loop.symlink_to(loop)
        text = text.replace("{LOOP}", str(loop))
    text = text.replace("{R2}", str(PLUG.parent / "review2.py")).replace("{DATA}", str(DATA))
    m = re.fullmatch(r"\{(XOSC|VAR):([^|}]*)((?:\|[^}]*)?)\}(#.*)?", text, flags=re.S)
    if m:  # a copy of the ALKS files, one template or variation file changed
        work = tmp / "alks"
        if not work.exists():
            shutil.copytree(ROOT / "sumo_scenarios" / "alks", work)
        folder = work / "concrete_scenarios" if m.group(1) == "XOSC" else work
        kind = "template" if m.group(1) == "XOSC" else "variation"
        path = folder / f"alks_scenario_4_{m.group(2)}_{kind}.xosc"
        body = path.read_text(encoding="utf-8-sig")
        body = _edited(body, m.group(3), once=True)
        path.write_text(body)
        return str(path) + (m.group(4) or "")
    m = re.fullmatch(r"\{XPO:(.*)\}", text, flags=re.S)
    if m:  # the exposure runner, its network made absolute
        body = EXPOSURE.read_text().replace(
            "../sumo_scenarios", str(ROOT / "sumo_scenarios"))
        body = _edited(body, m.group(1), once=True)
        path = tmp / "exposure.yaml"
        path.write_text(body)
        return str(path)
    m = re.fullmatch(r"\{FAM:(.*)\}(#.*)?", text, flags=re.S)
    if m:
        fam = ROOT / "sumo_scenarios" / "protocols" / "nuisance.yaml"
        body = fam.read_text().replace("sumocfg: protocols.sumocfg",
                                       f"sumocfg: {fam.parent / 'protocols.sumocfg'}")
        body = _edited(body, m.group(1), once=True)
        path = tmp / "nuisance.yaml"
        path.write_text(body)
        return str(path) + (m.group(2) or "")
    # {ROU:text}: a file holding the text (a route file; one per row), also inside {EXP:...}
    # and {SC:...}; {SC:...}: a copy of the hard_brake scenario whose .sumocfg has the
    # replacements given as for {EXP:...}
    rou = tmp / "given.rou.xml"
    for m in re.finditer(r"\{ROU:(.*?)\}", text, flags=re.S):
        rou.write_text(m.group(1) + "\n")
    text = re.sub(r"\{ROU:(.*?)\}", lambda _: str(rou), text, flags=re.S)
    m = re.fullmatch(r"\{SC:(.*)\}", text, flags=re.S)
    if m:
        work = tmp / "hard_brake"
        shutil.copytree(SCENARIO.parent, work)
        cfg = work / "hard_brake.sumocfg"
        body = cfg.read_text()
        body = _edited(body, m.group(1))
        cfg.write_text(body)
        return str(work / "scenario.yaml")
    m = re.fullmatch(r"\{EXP:(.*)\}", text, flags=re.S)
    if m:
        body = SMOKE.read_text()
        body = _edited(body, m.group(1))
        path = tmp / "smoke.yaml"
        path.write_text(body.replace("../sumo_scenarios", str(ROOT / "sumo_scenarios")))
        return str(path)
    m = re.fullmatch(r"\{(DIR|RUNDIR|BAREDIR|EXPDIR|BOTHDIR):(.*)\}", text, flags=re.S)
    if m:
        d = tmp / {"DIR": "sweep_dir", "RUNDIR": "run_dir", "BAREDIR": "bare_dir",
                   "EXPDIR": "exp_dir", "BOTHDIR": "both_dir"}[m.group(1)]
        d.mkdir(exist_ok=True)
        from warnsim.rows import EPISODE_COLUMNS

        csv = ",".join(EPISODE_COLUMNS) + "\n" if m.group(2) == "EMPTY" else m.group(2)
        csv = csv.replace("{EP_HEADER}", ",".join([*EPISODE_COLUMNS, "replicate"]))
        csv = re.sub(r"\{EP_ROW(?::(\w+)=([^}]*))?\}", lambda r: _episode_row(*r.groups()),
                     csv)
        (d / "episodes.csv").write_text(csv)
        if m.group(1) == "DIR":  # a sweep writes its experiment.yaml first
            (d / "experiment.yaml").write_text(SMOKE.read_text().replace(
                "../sumo_scenarios", str(ROOT / "sumo_scenarios")))
        elif m.group(1) in ("EXPDIR", "BOTHDIR"):  # a sweep {EP_ROW} belongs to
            (d / "experiment.yaml").write_text(EXPDIR_EXPERIMENT.format(scenario=SCENARIO))
            (d / "failures.csv").write_text("scenario,d_gap,method,replicate,seed,error\n")
        if m.group(1) in ("RUNDIR", "BOTHDIR"):  # what `warnsim run --out` writes there
            for name in ("steps.csv", "timing.csv", "config.yaml", "scenario.yaml"):
                (d / name).write_text("")
        return str(d)
    return text


EXPDIR_EXPERIMENT = """name: small
seed: 7
seed_list: [0, 1]
scenarios: [{scenario}]
gaps: [13.5]
methods: [none, ttc]
config: null
set: {{}}
grid: {{}}
grid_drivers: same
method_set: {{}}
"""
"""``{EXPDIR:...}``'s experiment.yaml, as a sweep writes it: {EP_ROW} (hard_brake, ttc,
13.5) is one of its episodes; its cells want two each (replicates 0 and 1)."""


def _episode_row(column: str | None = None, value: str | None = None) -> str:
    """A plausible row of ``{EP_HEADER}`` (``{EP_ROW:COLUMN=VALUE}``: with that cell)."""
    from warnsim.rows import EPISODE_COLUMNS

    cells = {c: "0" for c in (*EPISODE_COLUMNS, "replicate")}
    cells.update(scenario="hard_brake", method="ttc", d_gap="13.5", seed="17",
                 collision_time="", reward_traj="-700.5", min_ttc="inf")
    if column is not None:
        cells[column] = value or ""
    return ",".join(cells.values())


@pytest.mark.parametrize(("argv", "status", "needles"), [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_bad_input(argv: list[str], status: int, needles: tuple[str, ...], tmp_path: Path,
                   capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(PLUG.parent))
    while argv and argv[0].startswith("ENV:"):
        name, _, value = argv[0][len("ENV:"):].partition("=")
        monkeypatch.setenv(name, value)
        argv = argv[1:]
    args = [_expand(a, tmp_path) for a in argv]
    try:
        code = main(args)
    except SystemExit as exc:  # argparse exits by itself
        code = int(exc.code or 0)
    err = capsys.readouterr().err
    assert code == status, (args, err)
    user_traceback = needles[:1] == (TRACEBACK,)
    if user_traceback:  # the plug-in's frames only, then the one line
        assert err.startswith(TRACEBACK) and f'File "{PACKAGE}' not in err, err
        assert err.count("warnsim: error: ") == 1, err
        assert err.splitlines()[-1].startswith("warnsim: error: "), err
    else:
        assert "Traceback" not in err
    if status == 2 or (status == 1 and args[0] == "run" and not user_traceback):
        assert err.count("\n") == 1, err
        assert err.startswith("warnsim: SUMO error: " if status == 1 and "SUMO error" in err
                              else "warnsim: error: "), err
    for needle in needles:
        assert needle in err, (needle, err)
    if args[0] == "sweep" and (status == 2 or user_traceback):
        assert not (tmp_path / "out" / "parts").exists()  # refused before any episode ran
