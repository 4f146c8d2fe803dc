"""Benchmarks that print figures (``warnsim bench ...``). Ratios within one run are what to
compare: the machines are shared and noisy, so absolute times move between runs."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _scenario_path(name: str) -> Path:
    return ROOT / "sumo_scenarios" / name / "scenario.yaml"


def _stats(times_s: list[float]) -> dict[str, float]:
    a = np.asarray(times_s) * 1e3
    return {"p50_ms": float(np.median(a)), "p90_ms": float(np.percentile(a, 90)),
            "min_ms": float(a.min())}


def bench_episode(n: int = 200, warmup: int = 5) -> dict[str, Any]:
    """Wall time of one 8 s hard_brake episode (13.5 m) with ``--method none``.

    ``full``: a SAFE driver, so the episode runs its whole 8 s (80 SUMO steps, 16 decisions);
    ``blind``: the paper's BLIND driver, whose episode ends at its collision; ``sumo_start``:
    starting and closing SUMO alone, part of every episode.
    """
    import libsumo

    from warnsim.config import load_config
    from warnsim.episode import run_episode
    from warnsim.methods import make_method
    from warnsim.scenario import load_scenario
    from warnsim.sumo_world import SumoWorld

    sc = load_scenario(_scenario_path("hard_brake")).with_gap(13.5)
    out: dict[str, Any] = {"episodes": n}
    for label, over in (("full", {"driver.initial_mode": "safe"}), ("blind", {})):
        cfg = load_config(None, over)
        times = []
        for i in range(warmup + n):
            t0 = time.perf_counter()
            r = run_episode(sc, cfg, make_method("none"), seed=i, record_steps=False)
            if i >= warmup:
                times.append(time.perf_counter() - t0)
        out[label] = {**_stats(times), "steps": sc.n_steps if label == "full" else None,
                      "collided_last": r.summary["collided"]}
    world = SumoWorld(sc, 0)
    args = world.args(world._write_vehicles())
    times = []
    for _ in range(50):
        t0 = time.perf_counter()
        libsumo.start(args)
        libsumo.simulationStep()
        libsumo.close()
        times.append(time.perf_counter() - t0)
    world.close()
    out["sumo_start"] = _stats(times)
    out["episodes_per_s_full"] = 1e3 / out["full"]["p50_ms"]
    return out


def run(what: str, as_json: bool, n: int | None = None) -> int:
    if what == "episode":
        res = bench_episode(n or 200)
        if as_json:
            print(json.dumps({"full_p50_ms": res["full"]["p50_ms"],
                              "full_p90_ms": res["full"]["p90_ms"],
                              "blind_p50_ms": res["blind"]["p50_ms"],
                              "sumo_start_p50_ms": res["sumo_start"]["p50_ms"],
                              "episodes_per_s_full": res["episodes_per_s_full"]}))
        else:
            f, b, s = res["full"], res["blind"], res["sumo_start"]
            print(f"warnsim bench episode: hard_brake 13.5 m, --method none, {res['episodes']} "
                  "episodes each")
            print(f"  full 8 s episode (SAFE driver): p50 {f['p50_ms']:.2f} ms, "
                  f"p90 {f['p90_ms']:.2f} ms, min {f['min_ms']:.2f} ms "
                  f"({res['episodes_per_s_full']:.0f} episodes/s on one core)")
            print(f"  BLIND driver (ends at collision): p50 {b['p50_ms']:.2f} ms")
            print(f"  of which SUMO start+close: p50 {s['p50_ms']:.2f} ms "
                  f"({100 * s['p50_ms'] / f['p50_ms']:.0f} % of a full episode)")
        return 0
    raise ValueError(f"unknown benchmark {what!r}; available: episode")
