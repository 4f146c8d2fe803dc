"""Random synthetic scenes (no SUMO) for the searcher's tests and benchmarks, and a scratch
copy of a scenario's SUMO files for tests that write variants of it."""

from __future__ import annotations

import dataclasses
import tempfile
from pathlib import Path

import numpy as np

from warnsim.modes import BLIND, SAFE, Kind, Mode, ModeSpace, brake
from warnsim.scenario import DangerousSpec, Manoeuvre, Scenario, Script
from warnsim.scene import Scene

LANE_YS = (-4.8, -1.6)


def scenario_copy(scenario_dir: Path, prefix: str) -> Path:
    """A fresh temporary directory holding a copy of ``scenario_dir``'s files, where a test
    writes variants of the scenario next to its SUMO files."""
    work = Path(tempfile.mkdtemp(prefix=prefix))
    for f in scenario_dir.iterdir():
        (work / f.name).write_bytes(f.read_bytes())
    return work


def random_scene(rng: np.random.Generator, gap_max: float = 30.0
                 ) -> tuple[Scene, Scenario, float]:
    """A scene with a dangerous vehicle ahead (braking, or cutting in) and a vehicle far ahead
    in the ego lane; returns (scene, scenario carrying the manoeuvre, time of the scene)."""
    v_ego = float(rng.uniform(4.0, 16.0))
    cut_in = bool(rng.random() < 0.4)
    gap = float(rng.uniform(1.0, gap_max))
    v_d = float(rng.uniform(0.0, 14.0))
    t = float(rng.choice([0.0, 0.5, 1.0, 2.0]))
    if cut_in:
        man = Manoeuvre("cut_in", float(rng.choice([0.0, 0.5, 1.5])), None, None,
                        float(rng.uniform(1.0, 3.0)))
        y_d = float(rng.uniform(-3.6, -1.6))
        vy_d = -1.6
    else:
        man = Manoeuvre("brake", float(rng.choice([0.0, 0.5, 3.0])),
                        float(rng.uniform(0.0, 8.0)), None, None)
        man = dataclasses.replace(man, decel=float(rng.uniform(1.0, 9.0)))
        y_d, vy_d = LANE_YS[0], 0.0
    far = float(rng.uniform(40.0, 120.0))
    a_ego = float(rng.uniform(-3.0, 1.0))  # where an AEB branch's jerk limit starts
    ids = ("dangerous", "far", "follower")
    s = np.array([100.0 + gap + 5.0, 100.0 + far, 80.0])
    scene = Scene(t=t, ego_s=100.0, ego_v=v_ego, ego_a=a_ego, ego_y=LANE_YS[0], ego_lane=0,
                  ego_length=5.0, ego_lane_y=LANE_YS[0], lane_width=3.2, ids=ids, s=s,
                  v=np.array([v_d, float(rng.uniform(5, 15)), v_ego]),
                  a=np.array([float(rng.uniform(-3, 1)), 0.0, 0.0]),
                  y=np.array([y_d, LANE_YS[0], LANE_YS[0]]), vy=np.array([vy_d, 0.0, 0.0]),
                  lane=np.array([0 if y_d < -3.2 else 1, 0, 0]),
                  length=np.full(3, 5.0), width=np.full(3, 1.8), lane_ys=LANE_YS)
    sc = Scenario(dangerous=DangerousSpec(speed=v_d, lane=1 if cut_in else 0, d_gap=gap,
                                          vtype="car", manoeuvres=Script((man,))))
    return scene, sc, t


def unobserved_belief(rng: np.random.Generator, space: ModeSpace):
    """A random belief of the delay-aware spine's worlds: BLIND, a pending DELAY(BLIND->SAFE)
    and DELAY(BLIND->BRAKE) (clocks up to ``T_D``), and SAFE and a fresh BRAKE whose delay has
    just expired. Returns (the unobserved worlds, the just-expired ones, each as (mode,
    mass), the belief vector, the just-expired vector)."""
    c1, c2 = (int(c) for c in rng.integers(1, space.T_D_steps + 1, size=2))
    worlds = [(BLIND, float(rng.uniform(0.05, 0.6))),
              (Mode(Kind.DELAY, c1, Kind.BLIND, Kind.SAFE), float(rng.uniform(0, 0.3))),
              (Mode(Kind.DELAY, c2, Kind.BLIND, Kind.BRAKE), float(rng.uniform(0, 0.2)))]
    just = [(SAFE, float(rng.uniform(0, 0.2))),
            (brake(space.T_R_steps), float(rng.uniform(0, 0.1)))]
    belief, expired = np.zeros(len(space)), np.zeros(len(space))
    for m, p in worlds + just:
        belief[space.index[m]] += p
    for m, p in just:
        expired[space.index[m]] += p
    return worlds, just, belief, expired
