"""SUMO asked at load time (:mod:`warnsim.sumo.check`): once per distinct traffic, nothing
for scenarios without any, the same verdicts with libsumo in place of the ``sumo`` binary,
by the files' content, and without disturbing the process's own simulation. The bad inputs
themselves are rows of ``tests/test_bad_inputs.py`` (issue 24: SUMO at load time)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from warnsim.config import ConfigError
from warnsim.scenario import load_scenario
from warnsim.sumo import check as sumo_check
from warnsim.sumo import launch as sumo_launch
from warnsim.sumo import world as sumo_world
from warnsim.sumo.network import read_road

ROOT = Path(__file__).resolve().parents[1]
SC = ROOT / "sumo_scenarios"
HARD = SC / "hard_brake" / "scenario.yaml"
MOTORWAY = SC / "motorway" / "scenario.yaml"
sumo_binary_real = sumo_launch.sumo_binary()
SHIPPED = [p for p in sorted(SC.glob("*/*.yaml")) if p.parent.name != "protocols"]


@pytest.fixture()
def asks(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """The scenario names of every dry run SUMO is asked for (an empty verdict cache)."""
    calls: list[str] = []
    real = sumo_check.dry_run

    def counting(sc):  # type: ignore[no-untyped-def]
        calls.append(sc.name)
        return real(sc)

    monkeypatch.setattr(sumo_check, "_VERDICTS", {})
    monkeypatch.setattr(sumo_check, "dry_run", counting)
    return calls


def test_a_sweep_asks_sumo_once_per_distinct_traffic(asks: list[str], tmp_path: Path) -> None:
    """A sweep over gaps and a grid of scenario values loads the motorway many times; SUMO
    judges its traffic once. Other traffic is asked again."""
    from warnsim.experiment import load_experiment
    from warnsim.sweep import check_experiment

    exp = tmp_path / "exp.yaml"
    exp.write_text(f"name: x\nseeds: 1\nscenarios: [{MOTORWAY}]\ngaps: [20, 25, 30]\n"
                   "methods: [none, ttc]\ngrid:\n  scenario.ego.speed: [19, 20, 21]\n")
    check_experiment(load_experiment(exp))
    assert asks == ["motorway"]
    load_scenario(MOTORWAY, {"traffic": {"flows": [{"id": "traffic", "vehs_per_hour": 3600}]}})
    assert asks == ["motorway", "motorway"]
    load_scenario(MOTORWAY).with_gap(22.0)
    assert len(asks) == 2


@pytest.mark.parametrize("path", SHIPPED, ids=[f"{p.parent.name}/{p.name}" for p in SHIPPED])
def test_scenarios_without_traffic_ask_nothing(path: Path, asks: list[str]) -> None:
    """The paper's scenarios (no flows, route files, demand or additional files) pay nothing;
    the motorway (flows) is asked, and SUMO accepts it."""
    sc = load_scenario(path)
    road = read_road(sc.sumocfg_path, str(path), sc.route)
    assert sumo_check.needs_check(sc, road) == (sc.name == "motorway")
    assert asks == (["motorway"] if sc.name == "motorway" else [])


def test_the_verdict_follows_the_files_content(asks: list[str], tmp_path: Path) -> None:
    """A route file rewritten in place is judged again (the cache is by its bytes)."""
    rf = tmp_path / "traffic.rou.xml"
    over = {"traffic": {"route_files": [str(rf)]}}
    rf.write_text('<routes><vehicle id="x" depart="1" route="road" departPos="20"/></routes>')
    load_scenario(HARD, over)
    load_scenario(HARD, over)
    assert len(asks) == 1
    rf.write_text('<routes><vehicle id="x" depart="1"><route edges="nowhere"/></vehicle>'
                  '</routes>')
    with pytest.raises(ConfigError, match=r"traffic\.route_files\.0: .*'nowhere'"):
        load_scenario(HARD, over)
    assert len(asks) == 2


def test_a_route_file_is_judged_whole(tmp_path: Path) -> None:
    """A vehicle on a missing edge far down a route file (after vehicles that SUMO would load
    only as the simulation reaches them) is found at load time too."""
    rf = tmp_path / "day.rou.xml"
    rf.write_text('<routes>\n<vehicle id="a" depart="1000" route="road"/>\n'
                  '<vehicle id="b" depart="1100" route="road"/>\n<vehicle id="late" '
                  'depart="5000"><route edges="nowhere"/></vehicle>\n</routes>\n')
    with pytest.raises(ConfigError, match=r"traffic\.route_files\.0: .*'nowhere'"):
        load_scenario(HARD, {"traffic": {"route_files": [str(rf)]}})


BAD = [({"traffic": {"flows": [{"id": "f", "depart_speed": "banana"}]}},
        "traffic.flows.0.depart_speed"),
       ({"traffic": {"flows": [{"id": "f", "depart_speed": "45", "desired_speed": 20}]}},
        "traffic.flows.0.depart_speed"),
       ({"traffic": {"flows": [{"id": "f", "speed_factor": "-1"}]}},
        "traffic.flows.0.speed_factor")]


def _verdicts() -> list[str]:
    out = []
    for over, _ in BAD:
        with pytest.raises(ConfigError) as info:
            load_scenario(HARD, over)
        out.append(str(info.value))
    return out


def test_without_the_sumo_binary_libsumo_judges(monkeypatch: pytest.MonkeyPatch) -> None:
    """Where the ``sumo`` binary is not installed, libsumo in a fresh Python gives the same
    one-line verdicts, and accepts what the binary accepts."""
    monkeypatch.setattr(sumo_check, "_VERDICTS", {})
    with_binary = _verdicts()
    assert [key in v for v, (_, key) in zip(with_binary, BAD, strict=True)] == [True] * 3

    def no_binary(gui: bool = False) -> str:
        raise sumo_launch.SumoError("not installed")

    monkeypatch.setattr(sumo_launch, "sumo_binary", no_binary)
    assert sumo_check._command()[1] == "-c"
    monkeypatch.setattr(sumo_check, "_VERDICTS", {})
    assert _verdicts() == with_binary
    load_scenario(MOTORWAY)


def test_a_sumo_binary_of_another_version_is_not_asked(monkeypatch: pytest.MonkeyPatch,
                                                        tmp_path: Path) -> None:
    """A ``sumo`` on PATH that is not libsumo's SUMO could judge otherwise than the SUMO the
    episodes run in: libsumo judges instead."""
    fake = tmp_path / "sumo"
    fake.write_text("#!/bin/sh\necho 'Eclipse SUMO sumo 0.0.1'\n")
    fake.chmod(0o755)
    monkeypatch.setattr(sumo_launch, "sumo_binary", lambda gui=False: str(fake))
    assert sumo_check._command()[1:2] == ["-c"]
    monkeypatch.setattr(sumo_launch, "sumo_binary", lambda gui=False: sumo_binary_real)
    assert sumo_check._command() == [sumo_binary_real]


def test_the_dry_run_leaves_the_running_simulation_alone() -> None:
    """An episode in this process's libsumo goes on exactly as without a dry run between two
    of its steps (the dry run is another process)."""
    sc = load_scenario(HARD).with_gap(13.5)

    def episode(interrupt: bool) -> list[tuple[float, ...]]:
        out = []
        with sumo_world.SumoWorld(sc, 3, reuse=False) as w:
            s = w.reset()
            for k in range(20):
                if interrupt and k == 5:
                    sumo_check._VERDICTS.clear()
                    load_scenario(MOTORWAY)
                s = w.advance(10.0, w.scripts.step(w.t, s))
                out.append((s.ego_s, s.ego_v, *s.s, *s.v))
        return out

    assert episode(True) == episode(False)


@pytest.mark.parametrize(("read", "low"), [
    ("norm(1.000000,0.000000)", 1.0), ("normc(-1.000000,0.000000)", -1.0), ("0.5", 0.5),
    ("norm(1.0,0.1,0.8,1.2)", 0.8), ("normc(1,0.1,0.2)", 0.2), ("norm(1,0.3)", -math.inf)])
def test_the_smallest_speed_factor_of_what_sumo_read(read: str, low: float) -> None:
    """SUMO's reading of a speed factor, as it writes it back: a deviation of 0 draws the
    mean, else the lower bound, none unbounded below."""
    assert sumo_check._smallest_factor(read) == low
