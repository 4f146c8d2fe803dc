"""Driver monitoring in closed loop (real SUMO): the camera off changes nothing, a camera
that never delivers is no evidence, and with it on an attentive driver gets no more
warnings, an inattentive one is warned no later, and nobody collides more -- in the paper's
hard brake and cut-in, a brief brake of the lead and a passing car, with pomdp, for three
drivers each. Not for every driver: a noisy camera can make an inattentive driver look
attentive for a while (README, "Driver monitoring": UN R157's cut-in with pomdp_delay)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from warnsim.config import load_config
from warnsim.episode import run_episode
from warnsim.methods import make_method
from warnsim.rows import EpisodeSummary
from warnsim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
NUISANCE = ROOT / "sumo_scenarios" / "protocols" / "nuisance.yaml"
BRIEF_BRAKE = {  # steady following; the lead brakes at 4 m/s^2 for 1 s, then resumes
    "vehicle_types.car.decel": 4.5, "dangerous.manoeuvres": [
        {"type": "brake", "start": 1.0, "target_speed": 9.889, "decel": 4.0},
        {"type": "accelerate", "target_speed": 13.889, "accel": 2.0}]}
SEEDS = range(3)
# exact perception: the camera's effect alone (with the production sensors an attentive
# driver gets an alarm in passing_adjacent at seed 2, camera off or on: a sensor nuisance
# the camera cannot remove; README, "Driver monitoring")
BASE = {"planner.predictor": "causal", "sensors.preset": "ideal"}


def _scenarios() -> dict[str, object]:
    return {
        "hard_brake": load_scenario(ROOT / "sumo_scenarios" / "hard_brake" / "scenario.yaml"),
        "cut_in": load_scenario(ROOT / "sumo_scenarios" / "cut_in" / "scenario.yaml"
                                ).with_gap(8.5),
        "brief_brake": load_scenario(f"{NUISANCE}#steady_following", BRIEF_BRAKE),
        "passing_adjacent": load_scenario(f"{NUISANCE}#passing_adjacent"),
    }


def _run(sc, mode: str, seed: int, **dms):
    over = {**BASE, "driver.initial_mode": mode,
            **{f"driver_monitoring.{k}": v for k, v in dms.items()}}
    return run_episode(sc, load_config(None, over), make_method("pomdp"), seed=seed)


def _warnings(s: EpisodeSummary) -> int:
    return s.n_text + s.n_voice + s.n_alarm + s.n_takeover


def test_off_or_never_delivering_the_camera_changes_nothing() -> None:
    """Disabled (whatever its other values) and enabled with every reading dropped: the same
    beliefs and steps, byte for byte, as without the section."""
    sc = _scenarios()["passing_adjacent"]
    ref = _run(sc, "blind", 0)
    for dms in ({"enabled": False, "accuracy": 0.99, "dropout": 0.0},
                {"enabled": True, "dropout": 1.0}):
        r = _run(sc, "blind", 0, **dms)
        assert r.summary == ref.summary, dms
        for a, b in zip(r.steps, ref.steps, strict=True):
            assert np.array_equal(a.belief, b.belief), (dms, a.t)
            assert a == b, (dms, a.t)  # every column but the belief (compared above)


def test_the_camera_moves_the_belief_where_the_acceleration_cannot() -> None:
    """The lead 60 m ahead: SAFE and BLIND drive almost alike, the camera tells them apart."""
    sc = _scenarios()["passing_adjacent"]
    for mode, sign in (("safe", -1), ("blind", 1)):
        off = [_run(sc, mode, s).steps[10].belief[1] for s in SEEDS]
        on = [_run(sc, mode, s, enabled=True).steps[10].belief[1] for s in SEEDS]
        assert sign * (np.mean(on) - np.mean(off)) > 0.05, (mode, off, on)


def test_with_the_camera_fewer_warnings_to_the_attentive_none_later_to_the_inattentive(
        ) -> None:
    collisions = {False: 0, True: 0}
    for name, sc in _scenarios().items():
        for seed in SEEDS:
            safe = {dms: _run(sc, "safe", seed, enabled=dms).summary for dms in (False, True)}
            blind = {dms: _run(sc, "blind", seed, enabled=dms).summary for dms in (False, True)}
            assert _warnings(safe[True]) <= _warnings(safe[False]), (name, seed)
            if name in ("brief_brake", "passing_adjacent"):  # nuisance for the attentive
                assert _warnings(safe[True]) == 0, (name, seed)
            off, on = blind[False].first_warning_time, blind[True].first_warning_time
            assert math.isnan(off) or on <= off, (name, seed, off, on)
            for dms in (False, True):
                collisions[dms] += safe[dms].collided + blind[dms].collided
    assert collisions[True] <= collisions[False]
