"""Scenes in the ego's route coordinates: the paper's scenarios on a curved road and on a road
of two edges reproduce the straight road's episodes, for every method; bad routes are one
error naming the SUMO configuration."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pandas as pd
import pytest

from warnsim.cli import main
from warnsim.config import ConfigError, load_config
from warnsim.episode import run_episode
from warnsim.methods import METHODS, make_method
from warnsim.scenario import load_scenario
from warnsim.sumo_world import SumoWorld, sumo_binary

ROOT = Path(__file__).resolve().parents[1]
NAMES = ("hard_brake", "cut_in")
METHOD_NAMES = [m for m in METHODS if m != "schedule"]


def _straight(name: str):
    return load_scenario(ROOT / "sumo_scenarios" / name / "scenario.yaml")


def _compare(a, b, method: str, gap: float, seed: int, tol: float) -> None:
    ra = run_episode(a, load_config(), make_method(method), seed=seed, d_gap=gap)
    rb = run_episode(b, load_config(), make_method(method), seed=seed, d_gap=gap)
    for key, va in ra.summary.items():
        vb = rb.summary[key]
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
        first = world.reset()
        for _ in range(split.n_steps):
            last = world.advance(first.ego_v)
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
            scene = world.advance(scene.ego_v)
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
