"""Cross-check of warnsim's TTC and DRAC with SUMO's own SSM device on the same episode.

SUMO's SSM device (``device.ssm``) computes TTC and DRAC for every conflict of the ego, with
constant speeds, on the bumper gap: the same definitions warnsim uses. Where SSM reports a
value for the dangerous vehicle, warnsim's per-step value agrees to the output precision.
One systematic difference, by design: SSM sees a cutting-in vehicle only once SUMO has
switched its lane index (half-way through the lane change), warnsim from the moment its
body overlaps the ego's lane, so warnsim has TTC and DRAC values earlier in cut_in.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from warnsim import metrics
from warnsim.config import load_config
from warnsim.episode import run_episode
from warnsim.methods import make_method
from warnsim.scenario import load_scenario

ALONE = {"aeb.independent": False}
"""The warning system alone: no independent AEB layer (``aeb.independent``) to save the
unwarned driver."""


ROOT = Path(__file__).resolve().parents[1]
TOL = 1e-4  # relative; SSM writes 6 decimals with --precision 6


def ssm_args(path: Path) -> list[str]:
    return ["--device.ssm.explicit", "ego", "--device.ssm.measures", "TTC DRAC",
            "--device.ssm.file", str(path), "--device.ssm.trajectories", "true",
            "--device.ssm.thresholds", "1000 0", "--device.ssm.range", "100",
            "--device.ssm.geo", "false", "--precision", "6"]


@pytest.mark.parametrize("name", ["hard_brake", "cut_in"])
def test_ttc_and_drac_agree_with_sumo_ssm(tmp_path: Path, name: str) -> None:
    sc = load_scenario(ROOT / "sumo_scenarios" / name / "scenario.yaml")
    out = tmp_path / "ssm.xml"
    r = run_episode(sc, load_config(), make_method("schedule", schedule="1.5:voice"), seed=3,
                    d_gap=13.5, sumo_args=ssm_args(out))
    steps = r.steps
    gap = np.array([s.gap for s in steps])
    v = np.array([s.ego_v for s in steps])
    v_lead = v - np.array([s.rel_speed for s in steps])
    ours_ttc, ours_drac = metrics.ttc(gap, v, v_lead), metrics.drac(gap, v, v_lead)
    compared = 0
    first_ssm = None
    for conflict in ET.parse(out).getroot().iter("conflict"):
        if conflict.get("foe") != "dangerous":
            continue
        times = [float(x) for x in conflict.find("timeSpan").get("values").split()]
        ttcs = conflict.find("TTCSpan").get("values").split()
        dracs = conflict.find("DRACSpan").get("values").split()
        for t, ttc, drac in zip(times, ttcs, dracs, strict=True):
            k = round(t / sc.step_length)
            if k >= len(steps) or ttc == "NA":
                continue
            first_ssm = t if first_ssm is None else min(first_ssm, t)
            assert float(ttc) == pytest.approx(ours_ttc[k], rel=TOL, abs=1e-5), (t, "TTC")
            assert float(drac) == pytest.approx(ours_drac[k], rel=TOL, abs=1e-5), (t, "DRAC")
            compared += 1
    assert compared >= 15
    first_ours = next(s.t for s, x in zip(steps, ours_ttc, strict=True) if np.isfinite(x)
                      and s.leader_id == "dangerous")
    if name == "cut_in":  # warnsim sees the cut-in from the lane overlap, SSM from the switch
        assert first_ours < first_ssm
    else:
        assert first_ours == pytest.approx(first_ssm)


def test_a_relative_ssm_file_is_written_in_the_working_directory(tmp_path: Path,
                                                                 monkeypatch) -> None:
    """SUMO reads a relative ``--device.ssm.file`` from the SUMO configuration's folder
    (its other outputs from the working directory): ``sumo_outputs`` makes it absolute."""
    monkeypatch.chdir(tmp_path)
    sc = load_scenario(ROOT / "sumo_scenarios" / "hard_brake" / "scenario.yaml")
    run_episode(sc, load_config(None, ALONE), make_method("none"), seed=0, d_gap=8.5,
                sumo_outputs={"ssm": "ssm.xml", "fcd": "fcd.xml"})
    assert (tmp_path / "ssm.xml").is_file() and (tmp_path / "fcd.xml").is_file()
    assert ET.parse(tmp_path / "ssm.xml").getroot().find("conflict") is not None
    assert not (sc.sumocfg_path.parent / "ssm.xml").exists()
