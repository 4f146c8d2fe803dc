"""Scenes in the ego's route coordinates: the paper's scenarios on a curved road and on a road
of two edges reproduce the straight road's episodes, for every method; bad routes are one
error naming the SUMO configuration."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from warnsim.cli import main
from warnsim.config import ConfigError, load_config, to_plain
from warnsim.episode import run_episode
from warnsim.methods import METHODS, make_method
from warnsim.scenario import load_scenario
from warnsim.sumo.launch import sumo_binary
from warnsim.sumo.world import SumoWorld

pytestmark = pytest.mark.slow  # left out of `make test-fast`

ALONE = {"aeb.independent": False}
"""The warning system alone: no independent AEB layer (``aeb.independent``) to save the
unwarned driver."""


ROOT = Path(__file__).resolve().parents[1]
NAMES = ("hard_brake", "cut_in")
METHOD_NAMES = [m for m in METHODS if m != "schedule"]


def _straight(name: str):
    return load_scenario(ROOT / "sumo_scenarios" / name / "scenario.yaml")


def _compare(a, b, method: str, gap: float, seed: int, tol: float) -> None:
    ra = run_episode(a, load_config(), make_method(method), seed=seed, d_gap=gap)
    rb = run_episode(b, load_config(), make_method(method), seed=seed, d_gap=gap)
    for key, va in ra.summary.as_dict().items():
        vb = rb.summary.as_dict()[key]
        if key == "scenario":
            continue
        if isinstance(va, float):
            assert va == pytest.approx(vb, rel=tol, abs=tol, nan_ok=True), (method, key)
        else:
            assert va == vb, (method, key)
    sa, sb = pd.DataFrame(ra.steps), pd.DataFrame(rb.steps)
    assert list(sa.warning) == list(sb.warning) and list(sa.true_mode) == list(sb.true_mode)
    assert (sa.ego_s - sb.ego_s).abs().max() <= tol * 1e3
    if tol == 0.0:
        assert ra.decisions == rb.decisions


@pytest.mark.parametrize("name", NAMES)
def test_the_curved_road_reproduces_the_straight_road_for_every_method(name: str) -> None:
    """An arc of 1000 m radius (sumo_scenarios/curved/): the same lanes in SUMO's lane
    coordinates, so the episodes are the straight road's exactly (tolerance 0)."""
    curved = load_scenario(ROOT / "sumo_scenarios" / "curved" / f"{name}.yaml")
    assert curved.name == f"{name}_curved"
    for method in METHOD_NAMES:
        for gap in (8.5, 18.5):
            _compare(_straight(name), curved, method, gap, seed=1, tol=0.0)


def _netconvert(tmp: Path, split_x: float, added_right: bool = False) -> Path:
    """A straight two-lane road of two edges joined at ``split_x``, route ``a b``; with
    ``added_right`` the second edge has a third lane added on the right (as an on-ramp's
    acceleration lane), the first edge's lanes joining its lanes 1 and 2."""
    (tmp / "road.nod.xml").write_text(
        '<nodes><node id="start" x="0" y="0" type="priority"/>'
        f'<node id="mid" x="{split_x}" y="0" type="priority"/>'
        '<node id="end" x="1200" y="0" type="priority"/></nodes>')
    (tmp / "road.edg.xml").write_text(
        '<edges><edge id="a" from="start" to="mid" numLanes="2" speed="50" width="3.2"/>'
        f'<edge id="b" from="mid" to="end" numLanes="{3 if added_right else 2}" speed="50" '
        'width="3.2"/></edges>')
    (tmp / "road.con.xml").write_text(
        '<connections>' + ('<connection from="a" to="b" fromLane="0" toLane="1"/>'
                           '<connection from="a" to="b" fromLane="1" toLane="2"/>'
                           if added_right else '') + '</connections>')
    (tmp / "road.rou.xml").write_text('<routes><route id="road" edges="a b"/></routes>')
    netconvert = str(Path(sumo_binary()).with_name("netconvert"))
    subprocess.run([netconvert, "--node-files", "road.nod.xml", "--edge-files",
                    "road.edg.xml", "--connection-files", "road.con.xml", "-o",
                    "road.net.xml"], cwd=tmp, check=True, capture_output=True)
    cfg = tmp / "split.sumocfg"
    cfg.write_text('<configuration><input><net-file value="road.net.xml"/>'
                   '<route-files value="road.rou.xml"/></input></configuration>')
    return cfg


@pytest.mark.parametrize(("name", "split_x"), [("hard_brake", 215.0), ("cut_in", 230.0)])
def test_a_route_of_two_edges_reproduces_the_one_edge_road(tmp_path: Path, name: str,
                                                          split_x: float) -> None:
    """Vehicles cross the junction during the episode; positions along the route add
    the first edge and the junction's internal lane (0.1 m here): the same episodes to
    floating-point rounding (1e-9)."""
    cfg = _netconvert(tmp_path, split_x)
    split = load_scenario(ROOT / "sumo_scenarios" / name / "scenario.yaml",
                          {"sumocfg": str(cfg)})
    for method in ("none", "ttc", "rule", "pomdp", "pomdp_delay"):
        _compare(_straight(name), split, method, 13.5, seed=3, tol=1e-9)
    with SumoWorld(split.with_gap(13.5), 3) as world:  # vehicles do cross the junction
        first = last = world.reset()
        for _ in range(split.n_steps):
            last = world.advance(first.ego_v, world.scripts.step(world.t, last))
    crossed = (first.s < split_x) & (last.s > split_x)
    assert crossed.sum() >= 2 and last.ego_s > split_x


def test_a_lane_added_on_the_right_keeps_the_lanes_lined_up(tmp_path: Path) -> None:
    """The ego's lane is index 0 on the first edge and 1 on the second: in route coordinates
    it is the same lane, and the hard brake's episodes are the one-edge road's."""
    cfg = _netconvert(tmp_path, 215.0, added_right=True)
    added = load_scenario(ROOT / "sumo_scenarios" / "hard_brake" / "scenario.yaml",
                          {"sumocfg": str(cfg)})
    for method in ("ttc", "rule", "pomdp"):
        _compare(_straight("hard_brake"), added, method, 13.5, seed=3, tol=1e-9)
    with SumoWorld(added.with_gap(13.5), 3) as world:
        scene = world.reset()
        for _ in range(added.n_steps):
            scene = world.advance(scene.ego_v, world.scripts.step(world.t, scene))
        assert scene.ego_lane == 1 and scene.ego_lane_y == pytest.approx(1.6)
        assert scene.lane_ys == pytest.approx((-1.6, 1.6, 4.8))


def test_bad_routes_are_one_error_naming_the_configuration(tmp_path: Path, capsys) -> None:
    cfg = _netconvert(tmp_path, 600.0)
    sc = ROOT / "sumo_scenarios" / "hard_brake" / "scenario.yaml"
    (tmp_path / "road.rou.xml").write_text('<routes><route id="road" edges="a c"/></routes>')
    with pytest.raises(ConfigError, match=r"route 'road' has edge 'c' .* does not have"):
        load_scenario(sc, {"sumocfg": str(cfg)})
    (tmp_path / "road.rou.xml").write_text('<routes><route id="road" edges="b a"/></routes>')
    with pytest.raises(ConfigError, match="edge 'b' does not lead to 'a'"):
        load_scenario(sc, {"sumocfg": str(cfg)})
    code = main(["run", str(sc), "--method", "none", "--out", str(tmp_path / "o"), "--set",
                 f"scenario.sumocfg={cfg}"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "sumocfg" in err


MOTORWAY = ROOT / "sumo_scenarios" / "motorway" / "scenario.yaml"


def test_sumo_traffic_comes_and_goes_and_is_seeded() -> None:
    """The motorway's flow: SUMO inserts its vehicles during the episode, the scene holds
    them from the step after, SUMO's lane-change model moves them; the same seed gives the
    same traffic, another seed other traffic."""
    sc = load_scenario(MOTORWAY)
    runs = {}
    for seed in (0, 0, 1):
        with SumoWorld(sc, seed) as world:
            scene = world.reset()
            seen: dict[str, set[int]] = {}
            counts = []
            for _ in range(sc.n_steps):
                scene = world.advance(scene.ego_v, world.scripts.step(world.t, scene))
                counts.append(len(scene.ids))
                for vid, lane in zip(scene.ids, scene.lane, strict=True):
                    seen.setdefault(vid, set()).add(int(lane))
            runs.setdefault(seed, []).append((counts, {k: sorted(v) for k, v in seen.items()},
                                              scene.s.tolist()))
    (a, b), (c,) = runs[0], runs[1]
    assert a == b  # reproducible
    assert a[2] != c[2]  # another seed: other traffic
    counts, lanes, _ = a
    flow = [v for v in lanes if v.startswith("traffic.")]
    assert len(flow) >= 5 and counts[-1] > counts[0]
    assert any(len(v) > 1 for k, v in lanes.items() if k.startswith("traffic."))  # lane changes
    placed = {"dangerous", "right_ahead", "left_ahead"}
    assert all(len(lanes[v]) == 1 for v in placed)  # scenario vehicles keep their lanes


def _speed_factors(sc) -> tuple[dict[str, float], dict[str, float]]:
    """(the scenario's own vehicles', the flow vehicles') speed factors, read back from SUMO
    through libsumo over an episode (the ego at its speed)."""
    own, flow = {}, {}
    with SumoWorld(sc, 3) as world:
        scene = world.reset()
        for vid in ("ego", *world._placed):
            own[vid] = world.api.vehicle.getSpeedFactor(vid)
        for _ in range(sc.n_steps):
            scene = world.advance(scene.ego_v, world.scripts.step(world.t, scene))
            for vid in scene.ids:
                if vid not in own and vid not in flow:
                    flow[vid] = world.api.vehicle.getSpeedFactor(vid)
    return own, flow


def test_a_flows_speed_factor_distribution_is_drawn_per_vehicle() -> None:
    """The motorway's flow, speed_factor norm(1.0,0.1,0.8,1.2): each vehicle draws its own
    factor within the bounds, while the scenario's own vehicles keep exactly 1; a numeric
    speed_factor is every flow vehicle's exactly (no deviation drawn around it)."""
    sc = load_scenario(MOTORWAY)
    assert sc.traffic.flows[0].speed_factor == "norm(1.0,0.1,0.8,1.2)"
    own, flow = _speed_factors(sc)
    assert set(own) == {"ego", "dangerous", "right_ahead", "left_ahead"}
    assert all(f == 1.0 for f in own.values()), own
    assert len(flow) >= 10 and all(v.startswith("traffic.") for v in flow)
    # drawn per vehicle: distinct, but for the odd tie (SUMO keeps 4 decimals of a draw)
    assert len(set(flow.values())) >= 0.8 * len(flow), flow
    assert all(0.8 <= f <= 1.2 for f in flow.values()), flow
    assert max(flow.values()) - min(flow.values()) > 0.1
    flows = [{**to_plain(sc.traffic.flows[0]), "speed_factor": "1.1"}]
    own, flow = _speed_factors(load_scenario(MOTORWAY, {"traffic.flows": flows}))
    assert len(flow) >= 10 and set(flow.values()) == {1.1} and set(own.values()) == {1.0}


def test_traffic_without_lane_changes_and_in_every_method() -> None:
    sc = load_scenario(MOTORWAY, {"traffic.lane_change": False})
    with SumoWorld(sc, 0) as world:
        scene = world.reset()
        lanes: dict[str, set[int]] = {}
        for _ in range(sc.n_steps):
            scene = world.advance(scene.ego_v, world.scripts.step(world.t, scene))
            for vid, lane in zip(scene.ids, scene.lane, strict=True):
                lanes.setdefault(vid, set()).add(int(lane))
    assert all(len(v) == 1 for v in lanes.values())
    for method in METHOD_NAMES:
        r = run_episode(load_scenario(MOTORWAY), load_config(), make_method(method), seed=2)
        assert r.summary.scenario == "motorway"


@pytest.mark.parametrize(("over", "key", "words"), [
    ({"traffic.flows": [{"id": "f", "vtype": "bus"}]}, "traffic.flows.0.vtype",
     "unknown vehicle type 'bus'"),
    ({"traffic.flows": [{"id": "f", "depart_lane": "5"}]}, "traffic.flows.0.depart_lane",
     "lane 5 does not exist"),
    ({"traffic.flows": [{"id": "f", "depart_lane": "leftmost"}]},
     "traffic.flows.0.depart_lane", "a lane index or one of random"),
    ({"traffic.flows": [{"id": "f", "end": 99.0}]}, "traffic.flows.0.end",
     "at most the episode's end"),
    ({"traffic.flows": [{"id": "f"}, {"id": "f"}]}, "traffic.flows.1.id", "used twice"),
    ({"traffic.route_files": ["nope.rou.xml"]}, "traffic.route_files.0", "not found"),
    ({"traffic.flow": []}, "traffic.flow", "unknown key; allowed: flows"),
    ({"traffic.flows": [{"id": "f", "vehs_per_hour": 0}]}, "traffic.flows.0.vehs_per_hour",
     "must be in"),
])
def test_bad_traffic_is_one_error_naming_the_key(over: dict, key: str, words: str) -> None:
    with pytest.raises(ConfigError) as exc:
        load_scenario(MOTORWAY, over)
    assert exc.value.path == key and words in exc.value.reason, str(exc.value)


MERGE = ROOT / "sumo_scenarios" / "merge" / "scenario.yaml"


def test_the_merging_car_is_in_the_path_along_ramp_junction_and_main_road() -> None:
    """The on-ramp car: its position counts back from where the ramp joins, its lane lines
    up with the lane it joins, so it is the ego's leader throughout, and its route
    coordinate runs on without a jump from the ramp through the junction onto the road."""
    sc = load_scenario(MERGE)
    with SumoWorld(sc, 0) as world:
        scene = world.reset()
        track, edges = [], []
        for _ in range(sc.n_steps):
            i = scene.ids.index("merging")
            track.append((scene.s[i], scene.y[i], scene.v[i]))
            edges.append(world.api.vehicle.getRoadID("merging"))
            li, _, _ = scene.leader()
            assert scene.ids[li] == "merging"
            scene = world.advance(scene.ego_v, world.scripts.step(world.t, scene))
    s, y, v = (np.array(c) for c in zip(*track, strict=True))
    assert {"ramp", "main_out"} <= set(edges) and any(e.startswith(":") for e in edges)
    np.testing.assert_allclose(np.diff(s), 0.5 * (v[1:] + v[:-1]) * sc.step_length, atol=1e-6)
    assert np.all(np.abs(y - 1.6) < 1e-9)  # in the ego's lane (its centre 1.6 m)


def test_the_merge_collides_unwarned_and_every_method_runs() -> None:
    sc = load_scenario(MERGE)
    none = run_episode(sc, load_config(None, ALONE), make_method("none"), seed=0).summary
    assert none.collided == 1
    for method in METHOD_NAMES:
        r = run_episode(sc, load_config(None, ALONE), make_method(method), seed=1).summary
        assert r.scenario == "merge"


@pytest.mark.parametrize(("depart", "key", "words"), [
    ({"edge": "nowhere", "route": "nowhere"}, "depart.edge", "does not exist"),
    ({"edge": "ramp", "lane": 1, "pos": 100.0, "route": "ramp main_out"}, "depart.lane",
     "lane 1 does not exist"),
    ({"edge": "ramp", "pos": 900.0, "route": "ramp main_out"}, "depart.pos",
     "must put the vehicle on edge 'ramp'"),
    ({"edge": "ramp", "pos": 100.0, "route": "main_out"}, "depart.route",
     "must start with its departure edge"),
    ({"edge": "ramp", "pos": 100.0, "route": "ramp main_in"}, "depart.route",
     "'ramp' does not lead to 'main_in'"),
    ({"edge": "ramp", "pos": 200.0, "route": "ramp"}, "depart.route",
     "beyond the end of its route"),
])
def test_bad_departures_are_one_error_naming_the_key(depart: dict, key: str,
                                                     words: str) -> None:
    over = {"scripted": [{"id": "merging", "speed": 10.0, "vtype": "car", "depart": depart}]}
    with pytest.raises(ConfigError) as exc:
        load_scenario(MERGE, over)
    assert exc.value.path == f"scripted.0.{key}" and words in exc.value.reason, str(exc.value)


def test_the_scenario_may_name_the_egos_route_and_background_departures(tmp_path: Path
                                                                       ) -> None:
    """``route:`` in the scenario file instead of the route files' ``road`` (here the route
    file defines no route at all), and a SUMO-driven background car departing on the ramp:
    the merge's episodes are unchanged by the first, the second drives its own route."""
    base = load_scenario(MERGE)
    empty = tmp_path / "none.rou.xml"
    empty.write_text("<routes/>")
    cfg = tmp_path / "merge.sumocfg"
    net = ROOT / "sumo_scenarios" / "merge" / "road.net.xml"
    cfg.write_text(f'<configuration><input><net-file value="{net}"/>'
                   f'<route-files value="{empty}"/></input></configuration>')
    with pytest.raises(ConfigError, match="no route 'road'"):
        load_scenario(MERGE, {"sumocfg": str(cfg)})
    own = load_scenario(MERGE, {"sumocfg": str(cfg), "route": "main_in main_out"})
    for method in ("none", "ttc", "pomdp"):
        _compare(base, own, method, 40.0, seed=2, tol=0.0)
    with pytest.raises(ConfigError) as exc:
        load_scenario(MERGE, {"route": "main_in ramp"})
    assert exc.value.path == "route" and "does not lead to 'ramp'" in exc.value.reason
    bg = load_scenario(MERGE, {"background": [
        {"id": "ramp_car", "speed": 10.0, "vtype": "car",
         "depart": {"edge": "ramp", "lane": 0, "pos": 120.0, "route": "ramp main_out"}}]})
    with SumoWorld(bg, 0) as world:
        scene = world.reset()
        on = set()
        for _ in range(bg.n_steps):
            scene = world.advance(scene.ego_v, world.scripts.step(world.t, scene))
            on.add(world.api.vehicle.getRoadID("ramp_car"))
    assert "ramp" in on and "ramp_car" in scene.ids
    with pytest.raises(ConfigError) as exc:
        load_scenario(MERGE, {"background": [
            {"id": "ramp_car", "vtype": "car", "depart": {"edge": "ramp", "lane": 2,
                                                          "pos": 120.0, "route": "ramp"}}]})
    assert exc.value.path == "background.0.depart.lane"
