"""The SUMO simulation a process keeps between episodes (``sumo_shared.SharedSimulation``):
the same bytes as a SUMO started for each episode, for every method and every example
network, and a clean fresh start wherever it cannot serve."""

from __future__ import annotations

import os
from pathlib import Path

import libsumo
import pytest

from warnsim.config import load_config
from warnsim.episode import run_episode
from warnsim.methods import METHODS, make_method
from warnsim.methods.simple import Schedule
from warnsim.outputs import write_steps
from warnsim.scenario import load_scenario
from warnsim.sumo import shared as sumo_shared
from warnsim.sumo.launch import SumoError
from warnsim.sumo.shared import release_shared
from warnsim.sumo.world import SumoWorld
from warnsim.warning import WarningLevel

pytestmark = pytest.mark.slow  # left out of `make test-fast`

ROOT = Path(__file__).resolve().parents[1]
SC = ROOT / "sumo_scenarios"
PAPER = {n: SC / n / "scenario.yaml" for n in ("hard_brake", "cut_in")}
OTHERS = {"curved_cut_in": SC / "curved" / "cut_in.yaml", "merge": SC / "merge" / "scenario.yaml",
          "ccrb": f"{SC / 'protocols' / 'euro_ncap_ccr.yaml'}#ccrb_6_12",
          "passing": f"{SC / 'protocols' / 'nuisance.yaml'}#passing_adjacent"}
CFG = load_config(None, {"estimator.initial_belief": {"blind": 0.99, "safe": 0.01}})


def _method(name: str):  # type: ignore[no-untyped-def]
    if name == "schedule":
        return Schedule([(0.5, WarningLevel.voice), (1.5, WarningLevel.alarm)])
    return make_method(name)


def _bytes(tmp: Path, result) -> tuple:  # type: ignore[no-untyped-def]
    """Everything an episode writes: its row, its steps.csv, its decision log."""
    path = tmp / "steps.csv"
    write_steps(path, result)
    return repr(result.summary), path.read_bytes(), repr(result.decisions)


def _both(tmp_path: Path, sc, method: str, seed: int, gap: float | None):  # type: ignore[no-untyped-def]
    shared = run_episode(sc, CFG, _method(method), seed=seed, d_gap=gap)
    assert sumo_shared.SharedSimulation.current is not None  # it did run in the shared one
    fresh = run_episode(sc, CFG, _method(method), seed=seed, d_gap=gap, reuse_sumo=False)
    assert sumo_shared.SharedSimulation.current is None  # a fresh start closes the shared one
    return _bytes(tmp_path, shared), _bytes(tmp_path, fresh)


@pytest.mark.parametrize("name", list(PAPER))
def test_every_method_gives_the_same_bytes_as_a_fresh_sumo(tmp_path: Path, name: str) -> None:
    sc = load_scenario(PAPER[name])
    for method in METHODS:
        for gap, seed in ((8.5, 3), (18.5, 11)):
            a, b = _both(tmp_path, sc, method, seed, gap)
            assert a == b, (name, method, gap)


@pytest.mark.parametrize("name", list(OTHERS))
def test_the_other_networks_give_the_same_bytes_as_a_fresh_sumo(tmp_path: Path,
                                                                name: str) -> None:
    sc = load_scenario(OTHERS[name])
    for method in ("none", "pomdp", "ttc"):
        a, b = _both(tmp_path, sc, method, 5, None)
        assert a == b, (name, method)


def test_episodes_in_a_row_run_on_and_match_fresh_ones(tmp_path: Path) -> None:
    """Several episodes in the same simulation (SUMO's clock runs on), switching scenario
    and gap between them, each equal to its fresh run."""
    release_shared()
    runs = [(PAPER["hard_brake"], 8.5, 0), (PAPER["hard_brake"], 13.5, 1),
            (PAPER["cut_in"], 13.5, 2), (PAPER["cut_in"], 13.5, 3), (PAPER["hard_brake"], 18.5, 4)]
    shared = []
    for path, gap, seed in runs:
        r = run_episode(load_scenario(path), CFG, make_method("pomdp"), seed=seed, d_gap=gap)
        shared.append(_bytes(tmp_path, r))
    assert libsumo.simulation.getTime() > 8.0  # the last episode was not the first in it
    for (path, gap, seed), got in zip(runs, shared, strict=True):
        r = run_episode(load_scenario(path), CFG, make_method("pomdp"), seed=seed, d_gap=gap,
                        reuse_sumo=False)
        assert _bytes(tmp_path, r) == got, (path.parent.name, gap, seed)


def test_a_failed_episode_discards_the_shared_simulation(tmp_path: Path) -> None:
    sc = load_scenario(PAPER["hard_brake"]).with_gap(13.5)
    run_episode(sc, CFG, make_method("none"), seed=0)
    assert sumo_shared.SharedSimulation.current is not None
    with pytest.raises(SumoError, match="left the network"), SumoWorld(sc, 0) as world:
        scene = world.reset()
        for _ in range(2000):  # the ego drives off the end of the road
            scene = world.advance(50.0, world.scripts.step(world.t, scene))
    assert sumo_shared.SharedSimulation.current is None
    after = run_episode(sc, CFG, make_method("none"), seed=0)
    fresh = run_episode(sc, CFG, make_method("none"), seed=0, reuse_sumo=False)
    assert _bytes(tmp_path, after) == _bytes(tmp_path, fresh)


def test_what_needs_a_fresh_sumo_gets_one(tmp_path: Path) -> None:
    """SUMO's own traffic (its draws follow the episode's seed), SUMO outputs (written at
    SUMO's close), extra SUMO options and the GUI start a SUMO for the episode alone."""
    motorway = load_scenario(SC / "motorway" / "scenario.yaml")
    hard = load_scenario(PAPER["hard_brake"])
    assert SumoWorld(hard, 0).reusing
    assert not SumoWorld(motorway, 0).reusing
    assert not SumoWorld(hard, 0, extra_args=["--device.ssm.explicit", "ego"]).reusing
    assert not SumoWorld(hard, 0, reuse=False).reusing
    assert SumoWorld(hard, 0, backend="traci").reusing
    assert not SumoWorld(hard, 0, backend="traci", gui=True).reusing
    out = {"fcd": str(tmp_path / "fcd.xml")}
    run_episode(hard, CFG, make_method("none"), seed=1, d_gap=13.5)
    r = run_episode(hard, CFG, make_method("none"), seed=1, d_gap=13.5, sumo_outputs=out)
    assert sumo_shared.SharedSimulation.current is None
    # the insertion step and every step the episode ran, in a SUMO of its own
    assert (tmp_path / "fcd.xml").read_text().count("<timestep") == len(r.steps) + 1


def test_a_changed_network_file_restarts_the_shared_simulation(tmp_path: Path) -> None:
    from scenes import scenario_copy

    path = scenario_copy(SC / "hard_brake", "reuse") / "scenario.yaml"
    sc = load_scenario(path).with_gap(13.5)
    run_episode(sc, CFG, make_method("none"), seed=0)
    first = sumo_shared.SharedSimulation.current
    run_episode(sc, CFG, make_method("none"), seed=0)
    assert sumo_shared.SharedSimulation.current is first
    net = Path(path).parent / "road.net.xml"
    mtime = net.stat().st_mtime_ns + 10**9
    os.utime(net, ns=(mtime, mtime))  # a new modification time (as an edit gives it)
    run_episode(sc, CFG, make_method("none"), seed=0)
    assert sumo_shared.SharedSimulation.current is not first


def test_traci_episodes_share_one_sumo_process_and_match_libsumo(tmp_path: Path) -> None:
    sc = load_scenario(PAPER["cut_in"])
    got = []
    for backend in ("traci", "traci", "libsumo"):
        r = run_episode(sc, CFG, make_method("pomdp"), seed=6, d_gap=8.5, backend=backend)
        got.append(_bytes(tmp_path, r))
        if backend == "traci":
            proc = sumo_shared.SharedSimulation.current.conn.proc  # type: ignore[union-attr]
            assert proc is not None and proc.poll() is None  # the sumo process lives on
            if len(got) == 1:
                first = proc
            else:
                assert proc is first
    assert first.poll() is not None  # libsumo's episode closed the TraCI simulation
    assert got[0] == got[1] == got[2]


def test_two_traci_worlds_open_at_once_each_get_a_simulation() -> None:
    sc = load_scenario(PAPER["hard_brake"]).with_gap(13.5)
    with SumoWorld(sc, 0, backend="traci") as a, SumoWorld(sc, 0, backend="traci") as b:
        sa, sb = a.reset(), b.reset()
        assert a.reusing and not b.reusing
        for _ in range(10):
            sa = a.advance(sa.ego_v, a.scripts.step(a.t, sa))
            sb = b.advance(sb.ego_v, b.scripts.step(b.t, sb))
        assert sa.ego_s == sb.ego_s and sa.s.tobytes() == sb.s.tobytes()
    assert not sumo_shared.SharedSimulation.busy()


def test_vehicles_in_the_configurations_route_files_get_a_fresh_sumo(tmp_path: Path) -> None:
    """A vehicle the sumocfg's own route file defines is in every episode, as with a SUMO
    started per episode (a shared simulation would insert it in the first one only)."""
    from scenes import scenario_copy

    work = scenario_copy(SC / "hard_brake", "demand")
    rou = work / "road.rou.xml"
    text = rou.read_text()
    rou.write_text(text.replace("</routes>", '    <vehicle id="parked" route="road" depart="0" '
                                'departPos="900" departSpeed="0"/>\n</routes>'))
    sc = load_scenario(work / "scenario.yaml").with_gap(13.5)
    world = SumoWorld(sc, 0)
    assert not world.reusing
    for _ in range(2):
        with SumoWorld(sc, 0) as w:
            assert "parked" in w.reset().ids
    plain = load_scenario(PAPER["hard_brake"])
    assert SumoWorld(plain, 0).reusing


def test_traffic_lights_or_additional_files_get_a_fresh_sumo() -> None:
    """State that runs with SUMO's clock (a traffic light's program, a detector) would start
    each shared episode elsewhere in its cycle: such a configuration is never shared."""
    from scenes import scenario_copy

    work = scenario_copy(SC / "hard_brake", "clocked")
    cfg = work / "hard_brake.sumocfg"
    (work / "extra.add.xml").write_text("<additional/>\n")
    cfg.write_text(cfg.read_text().replace(
        '<route-files value="road.rou.xml"/>',
        '<route-files value="road.rou.xml"/>\n        <additional-files value="extra.add.xml"/>'))
    sc = load_scenario(work / "scenario.yaml").with_gap(13.5)
    assert not SumoWorld(sc, 0).reusing
    r = run_episode(sc, CFG, make_method("none"), seed=2)
    assert sumo_shared.SharedSimulation.current is None
    assert r.summary == run_episode(load_scenario(PAPER["hard_brake"]).with_gap(13.5), CFG,
                                    make_method("none"), seed=2).summary


def test_the_reason_for_a_fresh_sumo_is_said() -> None:
    """``fresh_reason`` names why; a sweep says it once per scenario that starts SUMO per
    episode (the motorway's flows), and nothing for the others."""
    import io

    from warnsim.experiment import load_experiment
    from warnsim.sumo.shared import fresh_reason
    from warnsim.sweep import _say_fresh_starts

    hard = load_scenario(PAPER["hard_brake"])
    assert fresh_reason(hard) is None
    assert "traffic" in fresh_reason(load_scenario(SC / "motorway" / "scenario.yaml"))
    assert "options" in fresh_reason(hard, ["--device.ssm.explicit", "ego"])
    assert "GUI" in fresh_reason(hard, gui=True)
    assert "reuse_sumo=False" in fresh_reason(hard, reuse=False)
    out = io.StringIO()
    _say_fresh_starts(load_experiment(ROOT / "runners" / "networks.yaml"), out)
    lines = out.getvalue().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sweep: motorway: SUMO is started for every")
