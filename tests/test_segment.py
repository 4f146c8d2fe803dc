"""The compiled loop between decisions (warnsim/sumo/segment.py) against the Python loop it
replaces: episodes of every kind -- roads of one and of several edges, lane changes, sublane
moves, triggered and chained scripts, collisions, the estimator's fallback, the AEB's
take-over -- give the same bytes (episodes.csv's row, steps.csv, the decision log) either way;
the episodes it leaves to the Python loop; the errors of a vehicle that leaves the road."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from warnsim.bench import PAPER_SETTINGS
from warnsim.config import ConfigError, load_config
from warnsim.driver import NOISE_BLOCK, UNIFORM_BLOCK, DriverModel, GroundTruthDriver
from warnsim.episode import run_episode
from warnsim.methods import make_method
from warnsim.outputs import write_steps
from warnsim.scenario import load_scenario
from warnsim.sumo import direct, segment, segment_kernel
from warnsim.sumo.launch import SumoError

ROOT = Path(__file__).resolve().parents[1]
SC = ROOT / "sumo_scenarios"
ALKS = SC / "alks" / "concrete_scenarios"
SCENARIOS = {
    "hard_brake": SC / "hard_brake" / "scenario.yaml",
    "cut_in": SC / "cut_in" / "scenario.yaml",  # a continuous lane change
    "curved_cut_in": SC / "curved" / "cut_in.yaml",
    "merge": SC / "merge" / "scenario.yaml",  # three edges and their junctions
    "swerving": ALKS / "alks_scenario_4_1_2_swerving_lead_vehicle_template.xosc",  # sublane
    "cut_out": ALKS / "alks_scenario_4_5_1_cut_out_fully_blocking_template.xosc",
}
BLIND = {**PAPER_SETTINGS, "estimator.initial_belief": {"blind": 0.99, "safe": 0.01}}
CONFIGS = {
    "paper": BLIND,
    "safe_driver": {**PAPER_SETTINGS, "driver.initial_mode": "safe"},
    "aeb_takeover": {**BLIND, "takeover.model": "aeb"},  # the AEB brakes: the Python loop
    "population": {**BLIND, "driver.preset": "literature", "estimator.brake_decel_points": 1},
}


@pytest.fixture(autouse=True)
def _needs_the_direct_read() -> None:
    if direct.status() != "direct":
        pytest.skip(direct.status())


class _Count:
    """How many calls of the compiled loop the episodes made."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.calls = 0
        run = segment.CompiledSteps.run

        def counted(steps: Any, *args: Any) -> Any:
            self.calls += 1
            return run(steps, *args)

        monkeypatch.setattr(segment.CompiledSteps, "run", counted)


def _bytes(tmp: Path, r: Any) -> tuple[str, bytes, str]:
    path = tmp / "steps.csv"
    write_steps(path, r)
    return repr(r.summary), path.read_bytes(), repr(r.decisions)


def _both(tmp: Path, sc: Any, cfg: Any, method: str, seed: int, **kw: Any
          ) -> tuple[tuple[str, bytes, str], tuple[str, bytes, str]]:
    fast = _bytes(tmp, run_episode(sc, cfg, make_method(method), seed=seed, **kw))
    with segment.switched_off():
        slow = _bytes(tmp, run_episode(sc, cfg, make_method(method), seed=seed, **kw))
    return fast, slow


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_every_road_and_script_gives_the_same_bytes(name: str, tmp_path: Path,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    count = _Count(monkeypatch)
    sc = load_scenario(SCENARIOS[name])
    for method, config, seed in (("none", "safe_driver", 0), ("pomdp", "paper", 1),
                                 ("ttc", "paper", 2)):
        fast, slow = _both(tmp_path, sc, load_config(None, CONFIGS[config]), method, seed)
        assert fast == slow, (name, method)
    assert count.calls > 0


@pytest.mark.parametrize("config", list(CONFIGS))
@pytest.mark.parametrize("method", ["none", "rule", "mdp", "pomdp", "pomdp_delay"])
def test_every_method_and_driver_gives_the_same_bytes(config: str, method: str, tmp_path: Path,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    count = _Count(monkeypatch)
    sc = load_scenario(SCENARIOS["hard_brake"])
    cfg = load_config(None, CONFIGS[config])
    for gap, seed in ((8.5, 3), (8.5, 4), (13.5, 5), (18.5, 6)):  # 8.5 m: collisions
        before = count.calls
        fast, slow = _both(tmp_path, sc, cfg, method, seed, d_gap=gap)
        assert fast == slow, (config, method, gap)
        assert count.calls > before, (config, method, gap)  # the kernel made its steps


def test_collisions_end_the_episode_alike(tmp_path: Path, monkeypatch: pytest.MonkeyPatch
                                          ) -> None:
    count = _Count(monkeypatch)
    sc = load_scenario(SCENARIOS["hard_brake"])
    cfg = load_config(None, PAPER_SETTINGS)  # a BLIND driver, warned by nobody
    ends = []
    for seed in range(3):
        fast, slow = _both(tmp_path, sc, cfg, "none", seed, d_gap=8.5)
        assert fast == slow
        ends.append(run_episode(sc, cfg, make_method("none"), seed=seed, d_gap=8.5,
                                record_steps=False).summary)
    assert all(s.collided == 1 and s.collision_time < sc.duration for s in ends)
    assert count.calls > 0


def test_the_estimators_fallback_is_handed_back(tmp_path: Path,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    """A likelihood so sharp that every mode's underflows: every step's correction falls back
    to the initial belief, which the kernel leaves to the Python loop (after SUMO's step)."""
    count = _Count(monkeypatch)
    cfg = load_config(None, {**BLIND, "driver.likelihood_sigma": 1e-200,
                             "estimator.outlier_weight": 0.0})
    sc = load_scenario(SCENARIOS["hard_brake"])
    for method in ("pomdp", "none"):  # none: the kernel's own decisions between the handbacks
        fast, slow = _both(tmp_path, sc, cfg, method, 0, d_gap=13.5)
        assert fast == slow, method
    r = run_episode(sc, cfg, make_method("pomdp"), seed=0, d_gap=13.5)
    assert r.summary.belief_fallbacks == len(r.steps) > 0
    assert count.calls >= len(r.steps)  # once a step: each one handed back


def test_a_call_that_ends_early_leaves_the_whole_scene(monkeypatch: pytest.MonkeyPatch
                                                        ) -> None:
    """A call that ends at a collision or hands a step back ends on a step it read light (no
    lateral speeds, the ego's a and y): it reads that scene whole again, which the Python loop
    then builds its scene from (a fresh read gives the same scene, field by field)."""
    run = segment.CompiledSteps.run
    ends: list[int] = []

    def checked(steps: Any, *args: Any) -> Any:
        out = run(steps, *args)
        if out[0] in (segment.COLLIDED, segment.HANDED_BACK):
            ends.append(out[0])
            kept = steps.world.buffered_scene()
            _same_scene(kept, steps.world.scene())  # scene(): the direct read, whole
        return out

    monkeypatch.setattr(segment.CompiledSteps, "run", checked)
    sc = load_scenario(SCENARIOS["swerving"])  # lateral speeds that are not 0
    blind = load_config(None, PAPER_SETTINGS)
    for seed in range(3):
        run_episode(load_scenario(SCENARIOS["hard_brake"]), blind, make_method("none"),
                    seed=seed, d_gap=8.5, record_steps=False)
    sharp = load_config(None, {**BLIND, "driver.likelihood_sigma": 1e-200,
                               "estimator.outlier_weight": 0.0})
    run_episode(sc, sharp, make_method("none"), seed=0, record_steps=False)
    assert segment.COLLIDED in ends and segment.HANDED_BACK in ends


def _same_scene(a: Any, b: Any) -> None:
    for key, x in vars(a).items():
        y = vars(b)[key]
        if isinstance(x, np.ndarray):
            assert x.tobytes() == y.tobytes(), key
        else:
            assert repr(x) == repr(y), key


def test_without_recording_steps_the_same_rows(tmp_path: Path) -> None:
    sc = load_scenario(SCENARIOS["cut_in"])
    cfg = load_config(None, BLIND)
    for method in ("none", "pomdp"):
        a = run_episode(sc, cfg, make_method(method), seed=5, record_steps=False)
        with segment.switched_off():
            b = run_episode(sc, cfg, make_method(method), seed=5, record_steps=False)
        assert repr(a.summary) == repr(b.summary) and a.decisions == b.decisions


@pytest.mark.parametrize("overrides", [
    {},  # warnsim's defaults: production sensors, the causal predictor, the AEB layer
    {**PAPER_SETTINGS, "sensors.preset": "production"},
    {**PAPER_SETTINGS, "aeb.independent": True},
    {**PAPER_SETTINGS, "driver_monitoring.enabled": True},
    {**PAPER_SETTINGS, "planner.predictor": "causal"},
    {**PAPER_SETTINGS, "estimator.brake_decel_points": 5, "driver.preset": "literature"},
], ids=["defaults", "sensors", "aeb_layer", "camera", "causal", "learns_driver"])
def test_what_the_kernel_cannot_make_runs_in_python(overrides: dict[str, Any], tmp_path: Path,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    count = _Count(monkeypatch)
    sc = load_scenario(SCENARIOS["hard_brake"])
    cfg = load_config(None, overrides)
    method = "pomdp" if overrides.get("planner.predictor") == "causal" else "none"
    r = run_episode(sc, cfg, make_method(method), seed=0, d_gap=13.5)
    assert count.calls == 0
    with segment.switched_off():
        assert _bytes(tmp_path, r) == _bytes(
            tmp_path, run_episode(sc, cfg, make_method(method), seed=0, d_gap=13.5))


def test_the_switch_and_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    count = _Count(monkeypatch)
    sc = load_scenario(SCENARIOS["hard_brake"])
    cfg = load_config(None, BLIND)
    with segment.switched_off():
        run_episode(sc, cfg, make_method("none"), seed=0, record_steps=False)
    monkeypatch.setenv("WARNSIM_LOOP", "python")
    run_episode(sc, cfg, make_method("none"), seed=0, record_steps=False)
    assert count.calls == 0
    monkeypatch.setenv("WARNSIM_LOOP", "compiled")
    run_episode(sc, cfg, make_method("none"), seed=0, record_steps=False)
    assert count.calls > 0
    monkeypatch.setenv("WARNSIM_LOOP", "fast")
    for overrides in (BLIND, {}):  # an episode the kernel serves, and one it does not
        with pytest.raises(ConfigError, match=r"WARNSIM_LOOP.*allowed: compiled, python"):
            run_episode(sc, load_config(None, overrides), make_method("none"), seed=0,
                        record_steps=False)


def test_a_vehicle_that_leaves_the_road_is_named_alike() -> None:
    sc = load_scenario(SCENARIOS["hard_brake"]).with_gap(13.5)
    long = dataclasses.replace(sc, duration=600.0)  # the ego drives off the end of the road
    cfg = load_config(None, {**PAPER_SETTINGS, "driver.initial_mode": "safe"})
    errors = []
    for off in (False, True):
        with pytest.raises(SumoError, match=r"vehicle\(s\) \w+ left the network at t = ") as exc:
            if off:
                with segment.switched_off():
                    run_episode(long, cfg, make_method("none"), seed=0, record_steps=False)
            else:
                run_episode(long, cfg, make_method("none"), seed=0, record_steps=False)
        errors.append(str(exc.value))
    assert errors[0] == errors[1]


def test_a_silent_method_runs_its_episode_in_one_call(tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    """``none`` never warns: the kernel makes its decisions after the first (the driver's
    transition draws, the estimator's predictions), so a whole episode is one call; a
    subclass that decides for itself is asked at every decision."""
    from warnsim.methods.simple import NoWarning
    from warnsim.warning import WarningLevel

    class Late(NoWarning):
        def decide(self, obs: Any, belief: Any) -> WarningLevel:
            return WarningLevel.voice if obs.t >= 2.0 else WarningLevel.none

    count = _Count(monkeypatch)
    sc = load_scenario(SCENARIOS["hard_brake"])
    cfg = load_config(None, CONFIGS["paper"])  # a BLIND driver, whom the transitions move
    r = run_episode(sc, cfg, make_method("none"), seed=4, d_gap=18.5)
    steps = len(r.steps)  # to the collision
    assert count.calls == 1 and len(r.decision_wall_ms) == (steps + 4) // 5
    fast, slow = _both(tmp_path, sc, cfg, "none", 4, d_gap=18.5)
    assert fast == slow
    # (no warning leaves every mode unchanged, the configuration's rule: the kernel's draws
    # keep the driver's transition stream where the Python loop's leave it)
    count.calls = 0
    late = run_episode(sc, cfg, Late(), seed=4, d_gap=18.5)
    assert late.summary.n_voice > 0 and count.calls == sc.n_steps // 5
    with segment.switched_off():
        again = run_episode(sc, cfg, Late(), seed=4, d_gap=18.5)
    assert _bytes(tmp_path, late) == _bytes(tmp_path, again)


def test_noise_ahead_is_the_drivers_own_stream() -> None:
    """The draws the kernel takes ahead are the driver's streams in order, across block
    boundaries: the noise :meth:`GroundTruthDriver.act` adds (recovered from its actions),
    and the transition stream's uniforms."""
    cfg = load_config(None, {**PAPER_SETTINGS, "driver.initial_mode": "safe"})
    model = DriverModel.from_config(cfg, 20.0, 0.1)

    def driver() -> GroundTruthDriver:
        return GroundTruthDriver.from_config(cfg, model, np.random.default_rng(7))

    acting, ahead = driver(), driver()
    n = 3 * NOISE_BLOCK + 5
    # SAFE on a free road at its desired speed: the mean is 0, the action is the noise
    acts = [acting.act(20.0, math.inf, math.nan) for _ in range(n)]
    got: list[float] = []
    for k in (3, NOISE_BLOCK, 1, 2 * NOISE_BLOCK + 1):
        noise, at = ahead.noise_ahead(k)
        assert len(noise) - at >= k
        got += noise[at:at + k].tolist()
        ahead.used_noise(at + k)
    assert len(got) == n and [acting.noise_sigma * g for g in got] == acts
    plain, ahead = driver(), driver()
    want = plain._rng_transition.random(2 * UNIFORM_BLOCK + 3).tolist()
    got = []
    for k in (1, UNIFORM_BLOCK + 1, UNIFORM_BLOCK + 1):
        uniforms, at = ahead.uniforms_ahead(k)
        got += uniforms[at:at + k].tolist()
        ahead.used_uniforms(at + k)
    assert got == want


def test_a_planner_that_observes_for_itself_is_shown_every_scene(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The oracle's predictor filters nothing, so pomdp's episodes leave ``observe`` out; a
    subclass's own ``observe`` is called at every step, and a ``none`` whose instance decides
    for itself is asked at every decision."""
    from warnsim.methods.planners import ApproximatePOMDP
    from warnsim.methods.simple import NoWarning
    from warnsim.warning import WarningLevel

    class Watching(ApproximatePOMDP):
        seen = 0

        def observe(self, scene: Any) -> None:
            Watching.seen += 1
            super().observe(scene)

    sc = load_scenario(SCENARIOS["hard_brake"])
    cfg = load_config(None, CONFIGS["safe_driver"])
    r = run_episode(sc, cfg, Watching(), seed=0, record_steps=False)
    assert Watching.seen == sc.n_steps and not r.summary.collided
    count = _Count(monkeypatch)
    quiet = NoWarning()
    assert quiet.never_warns()
    asked: list[float] = []
    quiet.decide = lambda obs, belief: asked.append(obs.t) or WarningLevel.none  # type: ignore[method-assign]
    assert not quiet.never_warns()
    run_episode(sc, cfg, quiet, seed=0, record_steps=False)
    assert len(asked) == sc.n_steps // 5 == count.calls


def test_the_rewards_square_is_pythons(tmp_path: Path) -> None:
    """The kernel squares the speed error with C's ``pow``, as Python's ``**`` does: on the
    squares where ``pow(x, 2.0)`` and ``x * x`` differ in the last bit, its reward is
    Python's (the paper's rule episode below met one before the kernel called ``pow``)."""
    from numba import njit

    @njit
    def squares(fn: int, xs: np.ndarray, out: np.ndarray) -> None:
        for i in range(xs.shape[0]):
            out[i] = segment_kernel._c_call(fn, xs[i], 2.0)

    xs = np.random.default_rng(1).uniform(-20.0, 20.0, 20_000)
    want = np.array([x ** 2 for x in xs.tolist()])
    assert (want != xs * xs).any()  # the products that differ are there
    got = np.empty_like(xs)
    squares(segment_kernel.c_pow_address(), xs, got)
    assert got.tobytes() == want.tobytes()
    cfg = load_config(None, {
        **BLIND, "takeover.model": "reflex"})
    fast, slow = _both(tmp_path, load_scenario(SCENARIOS["cut_in"]), cfg, "rule", 354028089,
                       d_gap=13.5)
    assert fast == slow


def test_a_seed_sequence_gives_the_drivers_generator() -> None:
    """The episode hands the driver its seed sequence: the driver ``default_rng`` of it
    gives, draw for draw, whatever the bit generator's kind."""
    cfg = load_config(None, {**PAPER_SETTINGS, "driver.preset": "literature"})
    model = DriverModel.from_config(cfg, 20.0, 0.1)

    def draws(d: GroundTruthDriver) -> tuple[Any, ...]:
        return (d.T_D, d.T_R, d.responds, d.model.a_decelerate,
                d._rng_noise.standard_normal(5).tolist(), d._rng_transition.random(5).tolist())

    def numpys(rng: np.random.Generator) -> tuple[Any, ...]:
        """What numpy's own ``Generator.spawn`` gives (the streams as they were built)."""
        pop, rest = rng.spawn(2)
        noise, transition = rest.spawn(2)
        d = cfg.driver
        return (d.T_D.sample(pop), d.T_R.sample(pop),
                float(pop.random()) >= d.non_responder_share, -d.brake_decel.sample(pop),
                noise.standard_normal(5).tolist(), transition.random(5).tolist())

    for seed in (0, 7, 2**40):
        by_seq = GroundTruthDriver.from_config(cfg, model, np.random.SeedSequence(seed))
        by_rng = GroundTruthDriver.from_config(
            cfg, model, np.random.default_rng(np.random.SeedSequence(seed)))
        want = numpys(np.random.default_rng(np.random.SeedSequence(seed)))
        assert draws(by_seq) == draws(by_rng) == want
    mt = GroundTruthDriver.from_config(cfg, model, np.random.Generator(np.random.MT19937(3)))
    assert draws(mt) == numpys(np.random.Generator(np.random.MT19937(3)))
    assert type(mt._rng_noise.bit_generator) is np.random.MT19937


def test_a_fixed_population_builds_no_stream_it_would_not_use() -> None:
    """With fixed delays, no non-responders and no BRAKE deceleration to draw, nothing the
    population's stream could draw matters (its one uniform is >= 0 whatever it is): the
    driver builds no generator for it and is numpy's streams' driver, draw for draw; with
    non-responders it draws that uniform from the stream as before."""
    for share in (0.0, 0.4):
        cfg = load_config(None, {**PAPER_SETTINGS, "driver.non_responder_share": share})
        model = DriverModel.from_config(cfg, 20.0, 0.1)
        d = cfg.driver
        assert d.T_D.dist == d.T_R.dist == "fixed" and d.brake_decel is None
        responders = 0
        for seed in range(40):
            got = GroundTruthDriver.from_config(cfg, model, np.random.SeedSequence(seed))
            pop, rest = np.random.default_rng(np.random.SeedSequence(seed)).spawn(2)
            noise, transition = rest.spawn(2)
            assert (got.T_D, got.T_R, got.responds) == (
                d.T_D.sample(pop), d.T_R.sample(pop),
                float(pop.random()) >= d.non_responder_share)
            assert got._rng_noise.standard_normal(4).tolist() == \
                noise.standard_normal(4).tolist()
            assert got._rng_transition.random(4).tolist() == transition.random(4).tolist()
            responders += int(got.responds)
        assert (responders == 40) == (share == 0.0)


class _Decided:
    """How many decisions the kernel made, and how many calls it left a decision to Python."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.made = self.left = 0
        made, run = segment.CompiledSteps.decisions_made, segment.CompiledSteps.run

        def counted(steps: Any) -> Any:
            out = made(steps)
            self.made += 0 if out is None else len(out.k)
            return out

        def runs(steps: Any, *args: Any) -> Any:
            out = run(steps, *args)
            self.left += int(out[0] == segment.DECIDE)
            return out

        monkeypatch.setattr(segment.CompiledSteps, "decisions_made", counted)
        monkeypatch.setattr(segment.CompiledSteps, "run", runs)


KERNEL_DECIDES = {
    "paper": BLIND,
    "bound": {**BLIND, "planner.max_collision_risk": 0.01},
    "bound_zero": {**BLIND, "planner.max_collision_risk": 0.0},  # take-overs to the AEB
    "reflex_takeover": {**BLIND, "takeover.model": "reflex", "planner.takeover_cost": 0.0,
                        "planner.max_collision_risk": 0.0},  # take-overs made in the kernel
    "non_responder": {**BLIND, "driver.non_responder_share": 1.0},
    "safe_driver": CONFIGS["safe_driver"],
}


@pytest.mark.parametrize("config", list(KERNEL_DECIDES))
@pytest.mark.parametrize("method", ["pomdp", "mdp"])
def test_the_kernel_makes_a_paper_planners_decisions(config: str, method: str, tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    """pomdp and mdp with the oracle decide in the kernel (decision_kernel.decide): the same
    bytes as in Python -- the decision log (roots, Q, plan, risks), the warnings in
    steps.csv, the episode's row -- and each decision timed by the kernel's clock."""
    decided = _Decided(monkeypatch)
    sc = load_scenario(SCENARIOS["hard_brake"])
    cfg = load_config(None, KERNEL_DECIDES[config])
    warned = 0
    for gap, seed in ((8.5, 1), (13.5, 2), (18.5, 3)):
        before = decided.made
        fast, slow = _both(tmp_path, sc, cfg, method, seed, d_gap=gap)
        assert fast == slow, (config, method, gap)
        assert decided.made > before  # the kernel decided
        r = run_episode(sc, cfg, make_method(method), seed=seed, d_gap=gap, record_steps=False)
        warned += r.summary.n_text + r.summary.n_voice + r.summary.n_alarm + \
            r.summary.n_takeover
        assert all(ms > 0.0 for _, ms in r.decision_wall_ms)
    if config != "safe_driver":
        assert warned > 0  # decisions that warn, not only none
    if config == "reflex_takeover":  # the reflex brake: the kernel decided the take-overs
        r = run_episode(sc, cfg, make_method(method), seed=1, d_gap=8.5, record_steps=False)
        assert r.summary.n_takeover > 0 and decided.left == 0


def test_a_takeover_that_starts_the_aeb_is_decided_in_python(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A take-over with the AEB starts a controller the kernel does not run: the kernel leaves
    that decision (DECIDE, nothing of it consumed) to the Python loop, which decides the
    same; the episode is the Python loop's byte for byte."""
    decided = _Decided(monkeypatch)
    sc = load_scenario(SCENARIOS["hard_brake"])
    cfg = load_config(None, {**BLIND, "takeover.model": "aeb", "planner.takeover_cost": 0.0})
    for seed in range(3):
        fast, slow = _both(tmp_path, sc, cfg, "pomdp", seed, d_gap=8.5)
        assert fast == slow
    assert decided.left > 0
    r = run_episode(sc, cfg, make_method("pomdp"), seed=0, d_gap=8.5, record_steps=False)
    assert r.summary.n_takeover > 0


@pytest.mark.parametrize("config", [
    BLIND,  # every decision the kernel's
    {**BLIND, "takeover.model": "aeb", "planner.takeover_cost": 0.0},  # some Python's between
], ids=["kernel", "mixed"])
def test_the_kernels_decision_log_is_made_when_read(config: dict[str, Any],
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    """The kernel's decisions' rows are formatted when the log is first read (a sweep never
    reads it), once: the Python loop's rows, in decision order among those Python made, even
    when the method has run another episode in between; the method's last_decision after the
    episode is the Python loop's too."""
    from warnsim.methods import planners

    formatted = []
    rows = planners.kernel_rows

    def counted(*args: Any) -> Any:
        formatted.append(1)
        return rows(*args)

    monkeypatch.setattr(planners, "kernel_rows", counted)
    decided = _Decided(monkeypatch)
    sc = load_scenario(SCENARIOS["hard_brake"])
    cfg = load_config(None, config)
    for seed in range(3):
        fast_method, slow_method = make_method("pomdp"), make_method("pomdp")
        fast = run_episode(sc, cfg, fast_method, seed=seed, d_gap=8.5, record_steps=False)
        assert decided.made > 0 and not formatted  # made, not formatted
        with segment.switched_off():
            slow = run_episode(sc, cfg, slow_method, seed=seed, d_gap=8.5, record_steps=False)
        assert fast_method.last_decision() == slow_method.last_decision() is not None
        if seed == 2:  # the same method in another episode (another bound) before the read
            other = load_config(None, {**config, "planner.max_collision_risk": 0.2})
            run_episode(sc, other, fast_method, seed=9, d_gap=13.5, record_steps=False)
        assert fast.decisions == slow.decisions and len(fast.decisions) >= 2
        n = len(formatted)
        assert n > 0 and fast.decisions is fast.decisions and len(formatted) == n
        formatted.clear()
        decided.made = 0
    assert (decided.left > 0) == ("takeover.model" in config)


def test_the_kernel_leaves_other_planners_to_python() -> None:
    """Only the paper's pomdp and mdp with the oracle, on the paper's filter, decide in the
    kernel: a subclass, an instance with its own decide, another predictor, a belief that
    learns this driver and the other planners are asked in Python."""
    from warnsim.estimator import BeliefFilter
    from warnsim.methods.base import EpisodeContext
    from warnsim.methods.planners import ApproximatePOMDP
    from warnsim.modes import ModeSpace
    from warnsim.warning import WarningLevel

    class Mine(ApproximatePOMDP):
        pass

    sc = load_scenario(SCENARIOS["hard_brake"])

    def planning(method: Any, overrides: dict[str, Any]) -> Any:
        cfg = load_config(None, {**BLIND, **overrides})
        model = DriverModel.from_config(cfg, 11.0, sc.step_length)
        method.reset(EpisodeContext(cfg, sc, model, sc.step_length, 5))
        space = getattr(method, "space", ModeSpace.cached(10, 10))
        belief = BeliefFilter.from_config(cfg, model, space)
        return method.compiled_planning(belief, ("lead",), ("lead",))

    assert planning(make_method("pomdp"), {}) is not None
    assert planning(make_method("mdp"), {}) is not None
    own = make_method("pomdp")
    own.decide = lambda obs, belief: WarningLevel.none  # type: ignore[method-assign]
    for method, overrides in ((make_method("pomdp_delay"), {}), (make_method("mdp_true"), {}),
                              (Mine(), {}), (own, {}),
                              (make_method("pomdp"), {"planner.predictor": "constant_velocity"}),
                              (make_method("pomdp"), {"estimator.brake_decel_points": 3,
                                                      "driver.preset": "literature"})):
        assert planning(method, overrides) is None, (method, overrides)
