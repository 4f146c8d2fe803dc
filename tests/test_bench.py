"""The benchmarks run (small versions: their figures are printed by ``warnsim bench``, never
asserted on this shared machine) and measure what they say they measure: the episodes they
time are the ones named (counts, steps, collisions), the bare-SUMO floor steps the same
episode, and every ratio is the quotient of the figures it is printed beside."""

from __future__ import annotations

import json

import pytest

from warnsim import numpy_loops
from warnsim.bench import bench_episode, bench_planner
from warnsim.cli import main
from warnsim.sumo import direct, segment
from warnsim.sumo import shared as sumo_shared
from warnsim.warning import WarningLevel

pytestmark = pytest.mark.slow  # left out of `make test-fast`


def _ordered(stats: dict) -> None:
    assert 0.0 < stats["min_ms"] <= stats["p50_ms"] <= stats["p90_ms"], stats


def test_bench_episode_measures_what_it_names() -> None:
    res = bench_episode(n=4, warmup=1)
    for key in ("full", "blind", "pomdp", "fresh_full", "bare_sumo", "sumo_start",
                "curved_full", "merge_full", "traci_full"):
        _ordered(res[key])
    # one full (SAFE, the whole 8 s, no collision) and one bare episode in each of 4 rounds
    assert res["full"]["n"] == 4 and res["bare_sumo"]["n"] == 4
    assert res["full"]["steps"] == 80 and res["full"]["collided"] == 0
    # the floor ran the insertion step and the episode's 80 steps of 0.1 s
    assert res["bare_sumo"]["sim_time_s"] == pytest.approx(8.1, abs=1e-9)
    # the honest floor: the same 81 steps in a shared simulation, every vehicle inserted
    assert res["sumo_steps"]["n"] == 4
    assert res["sumo_steps"]["sim_time_s"] == pytest.approx(8.1, abs=1e-9)
    _ordered(res["sumo_steps"])
    assert 1 <= res["pomdp"]["n"] <= 2  # every other round, the colliding ones left out
    assert res["blind"]["n"] == 4 and res["blind"]["collided_last"] == 1
    assert res["merge_full"]["steps"] == 100
    p50 = {k: res[k]["p50_ms"] for k in ("full", "pomdp", "bare_sumo", "fresh_full",
                                         "traci_full")}
    assert res["none_vs_bare_sumo"] == p50["full"] / p50["bare_sumo"]
    assert res["pomdp_vs_bare_sumo"] == p50["pomdp"] / p50["bare_sumo"]
    steps = res["sumo_steps"]["p50_ms"]
    assert res["none_vs_sumo_steps"] == p50["full"] / steps
    assert res["pomdp_vs_sumo_steps"] == p50["pomdp"] / steps
    assert res["fresh_vs_shared"] == p50["fresh_full"] / p50["full"]
    assert res["traci_vs_libsumo"] == p50["traci_full"] / p50["full"]
    assert res["episodes_per_s_full"] == 1e3 / p50["full"]
    assert sumo_shared.SharedSimulation.current is None  # released for the bare SUMO runs
    assert res["scene_read"] == direct.status()  # which read the episodes used
    # the estimator's step both ways, 20 episodes each (at least 20, alternating)
    for key in ("estimator_one_call", "estimator_two_calls", "loop_compiled", "loop_python"):
        assert res[key]["n"] == 20
        _ordered(res[key])
    assert res["estimator_one_call"]["available"] == (numpy_loops.loops() is not None)
    assert res["loop_compiled"]["available"] == segment.available()
    assert res["ttc"]["n"] == 2  # the rounds without a pomdp episode
    assert res["ttc_vs_sumo_steps"] == res["ttc"]["p50_ms"] / steps


def test_bench_planner_reports_the_oracle_alone(capsys) -> None:  # type: ignore[no-untyped-def]
    res = bench_planner(n=5, warmup=2)
    assert res["calls"] == 5
    assert res["belief_modes_above_floor"] >= 2  # the probe's belief is spread, as it says
    for name in ("mdp", "pomdp", "pomdp_delay", "pomdp_causal", "pomdp_delay_causal",
                 "pomdp_causal_production", "pomdp_delay_causal_production"):
        assert 0.0 < res[f"{name}_p50_ms"] <= res[f"{name}_p99_ms"], name
        assert res[f"{name}_choice"] in WarningLevel.__members__, name
    assert res["pomdp_causal_worlds"] >= 1 and res["pomdp_delay_causal_worlds"] >= 1
    # warnsim's defaults decide on the scene the production sensors perceived: the lead is
    # tracked there (the causal predictor has worlds of it), at a gap that is not the true one
    assert res["production_lead_seen"] and res["pomdp_causal_production_worlds"] >= 1
    assert res["production_gap_error_m"] != 0.0 and abs(res["production_gap_error_m"]) < 5.0
    assert res["speedup_vs_reference"] == res["reference_p50_ms"] / res["mdp_p50_ms"]
    assert res["oracle_predict_p50_ms"] > 0.0 and res["reference_oracle_p50_ms"] > 0.0
    assert main(["bench", "planner", "--json", "-n", "3"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert {"pomdp_p50_ms", "oracle_predict_p50_ms", "speedup_vs_reference",
            "pomdp_causal_production_p50_ms"} <= set(out)
