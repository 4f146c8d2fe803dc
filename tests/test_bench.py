"""The benchmarks run (small versions: their figures are printed by ``warnsim bench``, never
asserted on this shared machine) and leave no SUMO behind."""

from __future__ import annotations

import json
import math

from warnsim import sumo_world
from warnsim.bench import bench_episode, bench_planner
from warnsim.cli import main


def test_bench_episode_measures_every_figure() -> None:
    res = bench_episode(n=4, warmup=1)
    for key in ("full", "blind", "pomdp", "fresh_full", "bare_sumo", "sumo_start",
                "curved_full", "merge_full", "traci_full"):
        assert res[key]["p50_ms"] > 0.0, key
    for key in ("none_vs_bare_sumo", "pomdp_vs_bare_sumo", "fresh_vs_shared",
                "traci_vs_libsumo"):
        assert math.isfinite(res[key]) and res[key] > 0.0, key
    assert sumo_world._SharedSimulation.current is None  # released for the bare SUMO runs


def test_bench_planner_reports_the_oracle_alone(capsys) -> None:  # type: ignore[no-untyped-def]
    res = bench_planner(n=5, warmup=2)
    assert res["oracle_predict_p50_ms"] > 0.0 and res["reference_oracle_p50_ms"] > 0.0
    assert main(["bench", "planner", "--json", "-n", "3"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert {"pomdp_p50_ms", "oracle_predict_p50_ms"} <= set(out)
