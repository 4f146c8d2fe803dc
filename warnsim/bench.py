"""Benchmarks that print figures (``warnsim bench ...``). Ratios within one run are what to
compare: the machines are shared and noisy, so absolute times move between runs."""

from __future__ import annotations

import importlib.util
import json
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

if TYPE_CHECKING:
    from warnsim.methods.planners import PlannerMethod

ROOT = Path(__file__).resolve().parents[1]


def _scenario_path(name: str) -> Path:
    return ROOT / "sumo_scenarios" / name / "scenario.yaml"


def _stats(times_s: list[float]) -> dict[str, float]:
    a = np.asarray(times_s) * 1e3
    return {"p50_ms": float(np.median(a)), "p90_ms": float(np.percentile(a, 90)),
            "min_ms": float(a.min()), "n": len(a)}


def bench_episode(n: int = 200, warmup: int = 5) -> dict[str, Any]:
    """Wall time of one 8 s hard_brake episode (13.5 m) with ``--method none``, every episode
    with :data:`PAPER_SETTINGS` (the oracle, exact perception: comparable across commits).

    ``full``: a SAFE driver, so the episode runs its whole 8 s (80 SUMO steps, 16 decisions);
    ``blind``: the paper's BLIND driver, whose episode ends at its collision; ``pomdp``: a
    pomdp episode (the paper's prior; the colliding ones left out, so that all run 8 s);
    ``fresh_full``: the full episode with a SUMO started for it alone (``reuse_sumo=False``:
    what the process's shared simulation saves); ``sumo_start``: starting and closing SUMO
    alone; ``bare_sumo``: the same episode in SUMO with no Python logic (start, the insertion
    step and 80 steps, close; in a process of its own), the floor ``none_vs_bare_sumo`` and
    ``pomdp_vs_bare_sumo`` are measured against; ``sumo_steps``: the honest floor, SUMO's
    own stepping of the same episode in the same kind of shared simulation (started once;
    each run adds the vehicles, steps, removes them: no start), which ``none_vs_sumo_steps``
    and ``pomdp_vs_sumo_steps`` divide by (a full episode, both floors and every other time a
    pomdp one are run in turn, so that a slow spell of the shared machine moves all of
    them); ``traci_full``: the ``full`` episode with
    ``--backend traci`` (the ``sumo`` binary over a socket), and ``traci_vs_libsumo`` its
    time over libsumo's;
    ``curved_full``, ``merge_full``: a SAFE driver's episode on the curved road and on the
    merge (``sumo_scenarios/curved/``, ``merge/``; the merge's 10 s, three edges);
    ``estimator_one_call``, ``estimator_two_calls``: the full episode in the Python loop with
    the estimator's step in one compiled call (:mod:`warnsim.numpy_loops`) and in two around
    numpy's calls, alternating; ``loop_compiled``, ``loop_python``: the full episode with the
    steps between decisions in one compiled call (:mod:`warnsim.sumo.segment`; ``none`` never
    warns, so its whole episode is one call) and in the Python loop, alternating; ``ttc``:
    the full episode with ``--method ttc``, which decides in Python at each of its 16
    decisions (run with the pomdp ones, ``ttc_vs_sumo_steps``: the compiled loop's cost for a
    method that decides).
    """
    import libsumo

    from warnsim import numpy_loops
    from warnsim.config import load_config
    from warnsim.episode import run_episode
    from warnsim.methods import make_method
    from warnsim.scenario import load_scenario
    from warnsim.sumo import direct, segment
    from warnsim.sumo.floor import BareSumo
    from warnsim.sumo.shared import release_shared
    from warnsim.sumo.world import SumoWorld

    sc = load_scenario(_scenario_path("hard_brake")).with_gap(13.5)
    safe = load_config(None, {**PAPER_SETTINGS, "driver.initial_mode": "safe"})
    prior = load_config(None, {**PAPER_SETTINGS,
                               "estimator.initial_belief": {"blind": 0.99, "safe": 0.01}})
    out: dict[str, Any] = {"episodes": n}

    def episodes(cfg: Any, method: str, count: int, scenario: Any = sc, skip: int = 0,
                 keep_collided: bool = True, seed0: int = 0, **kw: Any
                 ) -> tuple[list[float], Any]:
        times, r = [], None
        for i in range(skip + count):
            t0 = time.perf_counter()
            r = run_episode(scenario, cfg, make_method(method), seed=seed0 + i,
                            record_steps=False, **kw)
            if i >= skip and (keep_collided or not r.summary.collided):
                times.append(time.perf_counter() - t0)
        return times, r

    world = SumoWorld(sc, 0)
    args = world.args(world._write_vehicles())
    from warnsim.scenario.geometry import placements

    init = placements(sc)
    types = world.workdir / "types.rou.xml"  # what the shared simulation starts with
    types.write_text(world._routes_xml(init, vehicles=False))
    shared_args = [*world.args(types), "--insertion-checks", "none"]
    vehicles = tuple((p.vid, world._route_of(p), f"__{p.vid}", str(p.lane), repr(p.front),
                      repr(p.speed)) for p in init)
    episodes(safe, "none", warmup)
    episodes(prior, "pomdp", warmup)
    full: list[float] = []
    pomdp: list[float] = []
    ttc: list[float] = []
    floor: list[float] = []
    stepping: list[float] = []
    full_collided = 0
    with BareSumo(args, sc.n_steps + 1) as bare, \
            BareSumo(shared_args, sc.n_steps + 1, vehicles) as steps:
        bare.run()  # the insertion step, then the episode's
        steps.run()
        for i in range(n):  # one of each in turn: a slow spell of the machine slows them all
            times, r = episodes(safe, "none", 1, seed0=i)
            full += times
            full_collided += int(r.summary.collided)
            floor.append(bare.run())
            stepping.append(steps.run())
            if i % 2 == 0:
                pomdp += episodes(prior, "pomdp", 1, keep_collided=False, seed0=i // 2)[0]
            else:
                ttc += episodes(safe, "ttc", 1, seed0=i // 2)[0]
    out["full"] = {**_stats(full), "steps": sc.n_steps, "collided": full_collided}
    out["pomdp"] = _stats(pomdp)
    out["ttc"] = _stats(ttc)
    out["bare_sumo"] = {**_stats(floor), "sim_time_s": bare.sim_time}
    out["sumo_steps"] = {**_stats(stepping), "sim_time_s": steps.sim_time}
    blind, r = episodes(load_config(None, PAPER_SETTINGS), "none", n, skip=warmup)
    out["blind"] = {**_stats(blind), "collided_last": r.summary.collided}
    out["fresh_full"] = _stats(episodes(safe, "none", max(20, n // 4), skip=2,
                                        reuse_sumo=False)[0])
    for label, path in (("curved_full", ROOT / "sumo_scenarios" / "curved" / "hard_brake.yaml"),
                        ("merge_full", ROOT / "sumo_scenarios" / "merge" / "scenario.yaml")):
        other = load_scenario(path)  # the full episode on another network
        times, _ = episodes(safe, "none", max(20, n // 4), other, skip=warmup)
        out[label] = {**_stats(times), "steps": other.n_steps}
    one_call: list[float] = []
    two_calls: list[float] = []
    compiled: list[float] = []
    python: list[float] = []
    for i in range(max(20, n // 2)):  # the estimator's step: one compiled call, or two
        with segment.switched_off():  # (in the Python loop: the kernel's needs the one)
            one_call += episodes(safe, "none", 1, seed0=i)[0]
            with numpy_loops.switched_off():
                two_calls += episodes(safe, "none", 1, seed0=i)[0]
        compiled += episodes(safe, "none", 1, seed0=i)[0]  # the steps: the kernel's or Python's
        with segment.switched_off():
            python += episodes(safe, "none", 1, seed0=i)[0]
    out["estimator_one_call"] = {**_stats(one_call), "available": numpy_loops.loops() is not None}
    out["estimator_two_calls"] = _stats(two_calls)
    out["loop_compiled"] = {**_stats(compiled), "available": segment.available()}
    out["loop_python"] = _stats(python)
    out["traci_full"] = _stats(episodes(safe, "none", max(10, n // 10), skip=2,
                                        backend="traci")[0])
    out["traci_vs_libsumo"] = out["traci_full"]["p50_ms"] / out["full"]["p50_ms"]
    release_shared()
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
    out["none_vs_bare_sumo"] = out["full"]["p50_ms"] / out["bare_sumo"]["p50_ms"]
    out["pomdp_vs_bare_sumo"] = out["pomdp"]["p50_ms"] / out["bare_sumo"]["p50_ms"]
    out["none_vs_sumo_steps"] = out["full"]["p50_ms"] / out["sumo_steps"]["p50_ms"]
    out["pomdp_vs_sumo_steps"] = out["pomdp"]["p50_ms"] / out["sumo_steps"]["p50_ms"]
    out["ttc_vs_sumo_steps"] = out["ttc"]["p50_ms"] / out["sumo_steps"]["p50_ms"]
    out["fresh_vs_shared"] = out["fresh_full"]["p50_ms"] / out["full"]["p50_ms"]
    out["scene_read"] = direct.status()
    return out


PAPER_SETTINGS = {"planner.predictor": "oracle", "sensors.preset": "ideal",
                  "aeb.independent": False, "planner.max_collision_risk": None}
"""The settings the planner benchmark's figures were first measured with (the script-reading
oracle, exact perception, no independent AEB layer, the cost-only rule): kept so that they
compare across commits."""
LEARNED_SETTINGS = {"driver.preset": "literature"}
"""warnsim's defaults (the causal predictor, the production sensors, the risk bound) with the
literature population, whose spread BRAKE deceleration the estimator learns."""


def planner_scene(t_probe: float = 1.0, d_gap: float = 13.5,
                  overrides: dict[str, Any] | None = None):
    """The hard_brake scene and belief at ``t_probe`` from a real SUMO episode in which a voice
    warning at 0 s and an alarm at 0.5 s spread the belief over several modes, as the methods
    see them (the perceived scene), with the configuration ``overrides`` (``None``:
    :data:`PAPER_SETTINGS`; ``{}``: warnsim's defaults, the causal predictor and the
    production sensors)."""
    from warnsim.config import load_config
    from warnsim.episode import run_episode
    from warnsim.methods.simple import Schedule
    from warnsim.scenario import load_scenario
    from warnsim.warning import WarningLevel

    captured: dict[str, Any] = {"scenes": []}

    class Probe(Schedule):
        def observe(self, scene):
            if "obs" not in captured:
                captured["scenes"].append(scene)

        def decide(self, obs, belief):
            if abs(obs.t - t_probe) < 1e-9 and "obs" not in captured:
                import copy

                captured.update(obs=obs, belief=copy.deepcopy(belief), ctx=self._ctx)
            return super().decide(obs, belief)

        def reset(self, ctx):
            self._ctx = ctx
            super().reset(ctx)

    sc = load_scenario(_scenario_path("hard_brake")).with_gap(d_gap)
    cfg = load_config(None, PAPER_SETTINGS if overrides is None else overrides)
    run_episode(sc, cfg, Probe([(0.0, WarningLevel.voice), (0.5, WarningLevel.alarm)]),
                seed=1, record_steps=False)
    return captured["obs"], captured["belief"], captured["ctx"], captured["scenes"]


def _reference(name: str) -> Any:
    """The plain-Python reference ``tests/NAME.py`` a benchmark compares with (the
    repository's own file: the benchmarks run from a clone)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "tests" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def bench_planner(n: int = 1000, warmup: int = 50) -> dict[str, Any]:
    """Wall time of one decision of each searcher on the hard_brake scene at t = 1.0 s
    (prediction included), and the plain reference's time for the same MDP tree.

    ``mdp``, ``pomdp``, ``pomdp_delay`` (the oracle predictor) and ``*_causal`` (the causal
    one) decide on the exact scene (:data:`PAPER_SETTINGS`: figures comparable across
    commits); ``*_causal_production`` decide with warnsim's defaults, the causal predictor on
    the scene the production sensors perceived in the same episode (its own episode: the
    belief differs a little, as the estimator sees the perceived lead); ``*_learned_risk``
    with :data:`LEARNED_SETTINGS`: the belief joint with this driver's BRAKE deceleration and
    the risk bound."""
    import dataclasses

    from warnsim.config import PredictorKind
    from warnsim.methods import make_method

    obs, belief, ctx, scenes = planner_scene()
    out: dict[str, Any] = {"calls": n, "horizon": ctx.cfg.planner.horizon,
                           "belief_modes_above_floor": int(
                               (belief.belief >= ctx.cfg.planner.belief_floor).sum())}
    causal_cfg = dataclasses.replace(ctx.cfg, planner=dataclasses.replace(
        ctx.cfg.planner, predictor=PredictorKind.causal))
    causal_ctx = dataclasses.replace(ctx, cfg=causal_cfg)
    exact = (obs, belief, scenes)
    p_obs, p_belief, p_ctx, p_scenes = planner_scene(overrides={})
    perceived = (p_obs, p_belief, p_scenes)
    out["production_lead_seen"] = p_obs.leader_index >= 0
    out["production_gap_error_m"] = p_obs.gap - obs.gap  # perceived minus exact, same driver
    l_obs, l_belief, l_ctx, l_scenes = planner_scene(overrides=LEARNED_SETTINGS)
    learned = (l_obs, l_belief, l_scenes)
    out["learned_decel_points"] = int(
        (l_belief.decel_weights >= l_ctx.cfg.planner.belief_floor).sum())
    for name, label, c, (o, b, seen) in (
            ("mdp", "mdp", ctx, exact), ("pomdp", "pomdp", ctx, exact),
            ("pomdp_delay", "pomdp_delay", ctx, exact),
            ("pomdp", "pomdp_causal", causal_ctx, exact),
            ("pomdp_delay", "pomdp_delay_causal", causal_ctx, exact),
            ("pomdp", "pomdp_causal_production", p_ctx, perceived),
            ("pomdp_delay", "pomdp_delay_causal_production", p_ctx, perceived),
            ("pomdp", "pomdp_learned_risk", l_ctx, learned),
            ("pomdp_delay", "pomdp_delay_learned_risk", l_ctx, learned)):
        method = cast("PlannerMethod", make_method(name))
        method.reset(c)
        for scene in seen:  # the causal predictor's sensor stream up to the decision
            method.observe(scene)
        if "causal" in label or "learned" in label:
            out[f"{label}_worlds"] = len(method.predictor.worlds(
                o.scene, o.t, method.search.n_steps, method.search.dt))
        for _ in range(warmup):
            method.decide(o, b)
        times = []
        for _ in range(n):
            t0 = time.perf_counter()
            method.decide(o, b)
            times.append(time.perf_counter() - t0)
        a = np.asarray(times) * 1e3
        out[f"{label}_p50_ms"] = float(np.median(a))
        out[f"{label}_p99_ms"] = float(np.percentile(a, 99))
        out[f"{label}_choice"] = method.decide(o, b).name
    mod = _reference("reference_search")
    mdp = cast("PlannerMethod", make_method("mdp"))
    mdp.reset(ctx)
    ref = mod.ReferenceSearch(ctx.cfg, ctx.model, mdp.search.transition, ctx.decision_steps)
    root, _ = mdp.roots(obs, belief)
    times = []
    for _ in range(max(20, n // 50)):
        t0 = time.perf_counter()
        pred = mdp.predictor.predict(obs.scene, obs.t, mdp.search.n_steps, mdp.search.dt)
        ref.q_values(mdp.space.modes[root[0]], obs.scene.ego_s, obs.scene.ego_v, pred)
        times.append(time.perf_counter() - t0)
    out["reference_p50_ms"] = float(np.median(times) * 1e3)
    out["speedup_vs_reference"] = out["reference_p50_ms"] / out["mdp_p50_ms"]
    # the oracle's prediction alone: compiled, and the plain-Python reference it reproduces
    ReferenceOracle = _reference("reference_oracle").ReferenceOracle
    steps, dt = mdp.search.n_steps, mdp.search.dt
    for label, predictor, calls in (("oracle_predict", mdp.predictor, n),
                                    ("reference_oracle", ReferenceOracle(ctx.scenario),
                                     max(20, n // 20))):
        times = []
        for _ in range(calls):
            t0 = time.perf_counter()
            predictor.predict(obs.scene, obs.t, steps, dt)
            times.append(time.perf_counter() - t0)
        out[f"{label}_p50_ms"] = float(np.median(times) * 1e3)
    return out


def bench_sweep(seeds: int | None = None, repeats: int = 3) -> dict[str, Any]:
    """Episodes per second of ``runners/bench.yaml`` with 1 and with 2 workers (pool start
    included), each into a fresh temporary directory; the files must be identical.

    The two settings alternate ``repeats`` times and each keeps its best rate: on a shared
    machine, the best of several runs is the least disturbed by other load."""
    import io
    import tempfile

    from warnsim.experiment import load_experiment
    from warnsim.methods import METHODS
    from warnsim.sweep import sweep

    exp = load_experiment(ROOT / "runners" / "bench.yaml", seeds, METHODS)
    out: dict[str, Any] = {"episodes": len(exp.episodes())}
    files = []
    with tempfile.TemporaryDirectory() as tmp:
        sweep(exp, Path(tmp) / "warm", workers=1, progress=io.StringIO())  # compile, cache
        for rep in range(repeats):
            for workers in (1, 2):
                target = Path(tmp) / f"w{workers}_{rep}"
                t0 = time.perf_counter()
                sweep(exp, target, workers=workers, progress=io.StringIO())
                rate = out["episodes"] / (time.perf_counter() - t0)
                key = f"eps_per_s_{workers}"
                out[key] = max(out.get(key, 0.0), rate)
                files.append((target / "episodes.csv").read_bytes())
    out["scaling"] = out["eps_per_s_2"] / out["eps_per_s_1"]
    out["identical"] = all(f == files[0] for f in files)
    return out


def sc_steps(res: dict[str, Any]) -> int:
    return int(res["full"]["steps"]) + 1


def run(what: str, as_json: bool, n: int | None = None) -> int:
    if what == "episode":
        res = bench_episode(n or 200)
        if as_json:
            print(json.dumps({"full_p50_ms": res["full"]["p50_ms"],
                              "full_p90_ms": res["full"]["p90_ms"],
                              "blind_p50_ms": res["blind"]["p50_ms"],
                              "pomdp_p50_ms": res["pomdp"]["p50_ms"],
                              "sumo_start_p50_ms": res["sumo_start"]["p50_ms"],
                              "bare_sumo_p50_ms": res["bare_sumo"]["p50_ms"],
                              "none_vs_bare_sumo": res["none_vs_bare_sumo"],
                              "fresh_full_p50_ms": res["fresh_full"]["p50_ms"],
                              "fresh_vs_shared": res["fresh_vs_shared"],
                              "pomdp_vs_bare_sumo": res["pomdp_vs_bare_sumo"],
                              "sumo_steps_p50_ms": res["sumo_steps"]["p50_ms"],
                              "none_vs_sumo_steps": res["none_vs_sumo_steps"],
                              "pomdp_vs_sumo_steps": res["pomdp_vs_sumo_steps"],
                              "ttc_p50_ms": res["ttc"]["p50_ms"],
                              "ttc_vs_sumo_steps": res["ttc_vs_sumo_steps"],
                              "curved_full_p50_ms": res["curved_full"]["p50_ms"],
                              "merge_full_p50_ms": res["merge_full"]["p50_ms"],
                              "traci_full_p50_ms": res["traci_full"]["p50_ms"],
                              "traci_vs_libsumo": res["traci_vs_libsumo"],
                              "episodes_per_s_full": res["episodes_per_s_full"],
                              "estimator_one_call_p50_ms": res["estimator_one_call"]["p50_ms"],
                              "estimator_two_calls_p50_ms":
                                  res["estimator_two_calls"]["p50_ms"],
                              "loop_compiled_p50_ms": res["loop_compiled"]["p50_ms"],
                              "loop_python_p50_ms": res["loop_python"]["p50_ms"],
                              "scene_read": res["scene_read"]}))
        else:
            f, b, s = res["full"], res["blind"], res["sumo_start"]
            print(f"warnsim bench episode: hard_brake 13.5 m, --method none, {res['episodes']} "
                  "episodes each")
            print(f"  full 8 s episode (SAFE driver): p50 {f['p50_ms']:.2f} ms, "
                  f"p90 {f['p90_ms']:.2f} ms, min {f['min_ms']:.2f} ms "
                  f"({res['episodes_per_s_full']:.0f} episodes/s on one core)")
            print(f"  the scene read: {res['scene_read']}")
            comp, py = res["loop_compiled"], res["loop_python"]
            print(f"  the steps between decisions in one compiled call (available: "
                  f"{comp['available']}): full p50 {comp['p50_ms']:.2f} ms, in the Python loop: "
                  f"{py['p50_ms']:.2f} ms")
            one, two = res["estimator_one_call"], res["estimator_two_calls"]
            print(f"  in the Python loop, the estimator's step in one compiled call (numpy's "
                  f"loops in it; available: {one['available']}): full p50 {one['p50_ms']:.2f} "
                  f"ms, in two calls around numpy's: {two['p50_ms']:.2f} ms")
            print(f"  BLIND driver (ends at collision): p50 {b['p50_ms']:.2f} ms")
            print(f"  SUMO start+close alone: p50 {s['p50_ms']:.2f} ms; the full episode with a "
                  f"SUMO of its own (no shared simulation): p50 {res['fresh_full']['p50_ms']:.2f}"
                  f" ms, {res['fresh_vs_shared']:.2f}x")
            print(f"  pomdp episode (the paper's prior, not colliding): p50 "
                  f"{res['pomdp']['p50_ms']:.2f} ms; ttc (deciding in Python every 0.5 s): "
                  f"{res['ttc']['p50_ms']:.2f} ms")
            print(f"  bare SUMO (start, the same {sc_steps(res)} steps, close; no Python "
                  f"logic): p50 {res['bare_sumo']['p50_ms']:.2f} ms")
            print(f"  none_vs_bare_sumo {res['none_vs_bare_sumo']:.2f}, pomdp_vs_bare_sumo "
                  f"{res['pomdp_vs_bare_sumo']:.2f}")
            print(f"  SUMO's own stepping in a shared simulation (add the vehicles, the same "
                  f"steps, remove them; no start): p50 {res['sumo_steps']['p50_ms']:.2f} ms; "
                  f"none_vs_sumo_steps {res['none_vs_sumo_steps']:.2f}, pomdp_vs_sumo_steps "
                  f"{res['pomdp_vs_sumo_steps']:.2f}, ttc_vs_sumo_steps "
                  f"{res['ttc_vs_sumo_steps']:.2f}")
            print(f"  the full episode on the curved road: p50 "
                  f"{res['curved_full']['p50_ms']:.2f} ms; the merge ("
                  f"{res['merge_full']['steps']} steps): {res['merge_full']['p50_ms']:.2f} ms")
            print(f"  the full episode over TraCI (--backend traci): p50 "
                  f"{res['traci_full']['p50_ms']:.1f} ms, {res['traci_vs_libsumo']:.1f}x "
                  "libsumo")
        return 0
    if what == "planner":
        res = bench_planner(n or 1000)
        keys = ("mdp_p50_ms", "mdp_p99_ms", "pomdp_p50_ms", "pomdp_p99_ms",
                "pomdp_delay_p50_ms", "pomdp_delay_p99_ms", "pomdp_causal_p50_ms",
                "pomdp_causal_p99_ms", "pomdp_delay_causal_p50_ms",
                "pomdp_delay_causal_p99_ms", "pomdp_causal_production_p50_ms",
                "pomdp_causal_production_p99_ms", "pomdp_delay_causal_production_p50_ms",
                "pomdp_delay_causal_production_p99_ms", "pomdp_learned_risk_p50_ms",
                "pomdp_learned_risk_p99_ms", "pomdp_delay_learned_risk_p50_ms",
                "pomdp_delay_learned_risk_p99_ms", "speedup_vs_reference",
                "oracle_predict_p50_ms", "reference_oracle_p50_ms")
        if as_json:
            print(json.dumps({k: res[k] for k in keys}))
        else:
            print(f"warnsim bench planner: hard_brake 13.5 m at t = 1.0 s, horizon "
                  f"{res['horizon']}, {res['calls']} decisions each after warm-up, "
                  f"{res['belief_modes_above_floor']} modes above the belief floor")
            print("  the exact scene (the oracle; *_causal: the causal predictor); "
                  "*_production: warnsim's defaults, the causal predictor on the production "
                  "sensors' scene; *_learned_risk: the defaults with the literature "
                  f"population, the belief over this driver's braking "
                  f"({res['learned_decel_points']} deceleration points kept) and the risk bound")
            for name in ("mdp", "pomdp", "pomdp_delay", "pomdp_causal", "pomdp_delay_causal",
                         "pomdp_causal_production", "pomdp_delay_causal_production",
                         "pomdp_learned_risk", "pomdp_delay_learned_risk"):
                worlds = (f", {res[name + '_worlds']} predicted worlds"
                          if name + "_worlds" in res else "")
                print(f"  {name:29s} p50 {res[name + '_p50_ms']:.3f} ms  p99 "
                      f"{res[name + '_p99_ms']:.3f} ms  (chooses {res[name + '_choice']}"
                      f"{worlds})")
            print(f"  reference (plain loops, mdp tree) p50 {res['reference_p50_ms']:.2f} ms: "
                  f"fast mdp is {res['speedup_vs_reference']:.0f}x faster")
            print(f"  the oracle's prediction alone: p50 {res['oracle_predict_p50_ms']:.3f} ms "
                  f"compiled, {res['reference_oracle_p50_ms']:.3f} ms in plain Python")
        return 0
    if what == "sweep":
        res = bench_sweep(n)
        if as_json:
            print(json.dumps({k: res[k] for k in ("eps_per_s_1", "eps_per_s_2", "scaling")}))
        else:
            print(f"warnsim bench sweep: runners/bench.yaml, {res['episodes']} episodes")
            print(f"  1 worker : {res['eps_per_s_1']:.1f} episodes/s")
            print(f"  2 workers: {res['eps_per_s_2']:.1f} episodes/s")
            print(f"  scaling {res['scaling']:.2f}; identical episodes.csv: {res['identical']}")
        return 0
    raise ValueError(f"unknown benchmark {what!r}; available: episode, planner, sweep")
