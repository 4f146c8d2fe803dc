"""One closed-loop episode: SUMO world, ground-truth driver, estimator, warning method.

Per simulation step k (t = k * step_length), on the scene at t:

1. at a decision instant (every ``planner.dt``): the method decides a warning on the belief
   so far; the ground-truth driver samples its new mode from T(mode, w) and the estimator
   makes its prediction step with w;
2. the ground-truth driver acts: its mode's action mean plus noise, clipped to the vehicle
   limits and to what the speed floor allows (``ego_a`` in ``steps.csv``);
3. the ego's next speed ``max(0, v + a dt)`` is set in SUMO, which steps every vehicle;
4. the estimator corrects with the acceleration SUMO really applied (with
   ``driver_monitoring.enabled``, also with the camera's reading, :mod:`warnsim.dms`, captured
   every step from the driver's true mode of step 2) and runs its clocks; the driver's clocks
   run too; the step's reward is ``R_traj(v_k, a_k)``.

What the car knows: the methods (``observe`` and ``decide``'s :class:`Observation`), hence the
predictors and the baselines, and the estimator's ``observe_step`` (the lead's gap, speed and
acceleration) see the scene as the sensors perceive it (:class:`~warnsim.sensors.Perception`,
built per episode from ``cfg.sensors``, the episode's seed and the step; with ``ideal``
sensors it is the true scene itself). The ground-truth driver (a human looks at the road),
SUMO, the take-over's physics and every measure (``steps.csv``, ``episodes.csv``:
``min_gap``, ``min_ttc``, collisions, ``first_warning_ttc``) use the true scene. The ego's
own speed and acceleration are exact in both (the vehicle bus).

The episode ends at its duration or after the first step in which SUMO reports a collision
of the ego; that step's reward is included (it started before the contact). The score covers
the whole duration: from the collision to the end the ego counts as standing still, each step
charged ``R_traj(0, 0) = -w_v v_desire^2``, so that an early crash never scores better than
driving on. The collision's own cost is kept apart (``collision_cost``: the searchers'
``planner.collision_penalty``), and ``objective`` is the searchers' whole objective,
undiscounted: ``reward_traj + warning_cost + collision_cost`` (warning costs with the take-over
at ``reward.warning_cost.takeover``).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from warnsim.aeb import aeb_triggers
from warnsim.config import Config, ConfigError
from warnsim.dms import DriverMonitor
from warnsim.driver import DriverModel, GroundTruthDriver, seconds_to_steps
from warnsim.estimator import BeliefFilter
from warnsim.methods import (
    EpisodeContext,
    WarningMethod,
    as_log,
    as_warning,
    call_hook,
    check_method,
)
from warnsim.methods.base import make_observation
from warnsim.methods.planners import PlannerMethod
from warnsim.metrics import episode_measures
from warnsim.modes import ModeSpace
from warnsim.rewards import trajectory_reward_scalar
from warnsim.rows import DecisionLog, EpisodeSummary, StepRow
from warnsim.scenario import Scenario
from warnsim.scene import leader_ttc, time_to_collision
from warnsim.sensors import Perception, perception_is_ideal
from warnsim.sumo.launch import sumo_output_args
from warnsim.sumo.segment import CompiledSteps
from warnsim.sumo.segment_kernel import (
    DECIDE,
    DECIDE_FIRST,
    DONE,
    HANDED_BACK,
    R_A_APPLIED,
    R_A_LEAD,
    R_ACTION,
    R_EGO_S,
    R_EGO_V,
    R_GAP,
    R_LEADER,
    R_TTC,
    R_V_LEAD,
)
from warnsim.sumo.world import SumoWorld
from warnsim.warning import WARNINGS, WarningLevel

DECEL_LIMIT_TOL = 0.05
"""An episode is "at the deceleration limit" when its largest applied deceleration comes
within this many m/s^2 of ``vehicle.decel_max`` (SUMO's speeds carry rounding)."""


def resolve_config(cfg: Config, scenario: Scenario) -> Config:
    """Fill the values a configuration defers to the scenario (``v_desire``, ``idm.v0``)."""
    key = (id(cfg), scenario.ego.speed)
    hit = _RESOLVED.get(key)
    if hit is not None and hit[0] is cfg:  # the same configuration again: the same object
        return hit[1]
    resolved = _resolve_config(cfg, scenario)
    if len(_RESOLVED) >= 64:
        _RESOLVED.clear()
    _RESOLVED[key] = (cfg, resolved)
    return resolved


_RESOLVED: dict[tuple[int, float], tuple[Config, Config]] = {}
""":func:`resolve_config`'s results by the configuration's identity (kept alive here, so
that it is not reused) and the scenario's ego speed, the one value of the scenario it reads:
a sweep's episodes of one cell share one resolved configuration, and so what it caches
(``model_transition``, the models below)."""


def _resolve_config(cfg: Config, scenario: Scenario) -> Config:
    v_desire = cfg.reward.v_desire if cfg.reward.v_desire is not None else scenario.ego.speed
    v0 = cfg.idm.v0 if cfg.idm.v0 is not None else v_desire
    return dataclasses.replace(
        cfg, reward=dataclasses.replace(cfg.reward, v_desire=v_desire),
        idm=dataclasses.replace(cfg.idm, v0=v0))


def _driver_model(cfg: Config, v_desire: float, dt: float) -> DriverModel:
    """``DriverModel.from_config(cfg, v_desire, dt)``, shared by the episodes of one resolved
    configuration (a model is immutable)."""
    key = (id(cfg), v_desire, dt)
    hit = _MODELS.get(key)
    if hit is not None and hit[0] is cfg:
        return hit[1]
    model = DriverModel.from_config(cfg, v_desire, dt)
    if len(_MODELS) >= 64:
        _MODELS.clear()
    _MODELS[key] = (cfg, model)
    return model


_MODELS: dict[tuple[int, float, float], tuple[Config, DriverModel]] = {}


def _with_gap(scenario: Scenario, d_gap: float) -> Scenario:
    """``scenario.with_gap(d_gap)``, checked once per scenario object and gap in a process (a
    scenario is immutable; a sweep runs each gap of its scenarios many times)."""
    key = (id(scenario), type(d_gap), d_gap)  # the type: True is 1, and refused
    hit = _GAPS.get(key)
    if hit is not None and hit[0] is scenario:
        return hit[1]
    out = scenario.with_gap(d_gap)
    if len(_GAPS) >= 256:
        _GAPS.clear()
    _GAPS[key] = (scenario, out)
    return out


_GAPS: dict[tuple[int, type, float], tuple[Scenario, Scenario]] = {}


_SENSORS_OK: dict[tuple[int, float], Config] = {}
"""The (resolved) configurations whose sensor latencies :func:`check_sensors` accepted, by
identity and step length (a configuration is immutable)."""


@functools.cache
def _step_times(n_steps: int, dt: float) -> tuple[float, ...]:
    """Each step's time ``round(k * dt, 9)`` (s), computed once per (steps, step length)."""
    return tuple(round(k * dt, 9) for k in range(n_steps))


def decision_steps(cfg: Config, scenario: Scenario) -> int:
    n = cfg.planner.dt / scenario.step_length
    if abs(n - round(n)) > 1e-9 or round(n) < 1:
        raise ConfigError("config", "planner.dt", f"must be a whole multiple of the scenario's "
                          f"step_length ({scenario.step_length} s), got {cfg.planner.dt}")
    return round(n)


def check_sensors(cfg: Config, scenario: Scenario) -> None:
    """Refuse a sensor latency that is not a whole multiple of the scenario's step (the
    object list is produced once a step), and so a driver-monitoring latency when the camera
    is enabled."""
    from warnsim.config import sensor_preset_doc

    step = scenario.step_length
    preset = cfg.sensors.preset.value
    latencies: list[tuple[str, float, str | None]] = [
        (f"sensors.{name}.latency", getattr(cfg.sensors, name).latency, name)
        for name in ("radar", "camera")]
    if cfg.driver_monitoring.enabled:
        latencies.append(("driver_monitoring.latency", cfg.driver_monitoring.latency, None))
    for key, latency, sensor in latencies:
        n = latency / step
        if abs(n - round(n)) > 1e-9:
            whose = ""
            if sensor and latency and latency == sensor_preset_doc(preset)[sensor]["latency"]:
                whose = (f" (sensors.preset {preset}'s value: set {key} to a multiple of the "
                         "step)")
            raise ConfigError("config", key, "must be a whole multiple of the scenario's "
                              f"step_length ({step} s), got {latency}{whose}")


@dataclass(slots=True)
class EpisodeTally:
    """What an episode accumulates step by step for its summary row: the true gap, speed
    and lead speed of every step (and of the final state), the applied accelerations, the
    rewards, the warnings and the AEB layer's activations."""

    reward: float = 0.0
    warning_cost: float = 0.0
    counts: dict[WarningLevel, int] = field(
        default_factory=lambda: dict.fromkeys(WarningLevel, 0))
    gaps: list[float] = field(default_factory=list)
    speeds: list[float] = field(default_factory=list)
    lead_speeds: list[float] = field(default_factory=list)
    accels: list[float] = field(default_factory=list)
    first_warning: float = math.nan
    first_warning_ttc: float = math.nan
    collision_time: float = math.nan
    aeb_activations: int = 0
    aeb_first: float = math.nan

    def sample(self, gap: float, v: float, v_lead: float) -> None:
        """The true gap (m), the ego's speed and its leader's (m/s) at a step's start."""
        self.gaps.append(gap)
        self.speeds.append(v)
        self.lead_speeds.append(v_lead)

    def warned(self, warning: WarningLevel, cost: float, t: float, ttc: float) -> None:
        """A warning other than none, at ``t`` (s) with the true ``ttc`` (s) then."""
        self.counts[warning] += 1
        self.warning_cost += cost
        if math.isnan(self.first_warning):
            self.first_warning, self.first_warning_ttc = t, ttc

    def aeb_fired(self, t: float) -> None:
        """The independent AEB layer fired at ``t`` (s)."""
        self.aeb_activations += 1
        if math.isnan(self.aeb_first):
            self.aeb_first = t

    def stepped(self, reward: float, a_applied: float) -> None:
        """A step's reward and the acceleration SUMO applied (m/s^2)."""
        self.reward += reward
        self.accels.append(a_applied)

    def summary(self, scenario: Scenario, method: str, seed: int, cfg: Config, dt: float,
                belief_fallbacks: int, responds: bool) -> EpisodeSummary:
        """The episode's row (the rewards after a collision already added)."""
        collided = not math.isnan(self.collision_time)
        collision_cost = -cfg.planner.collision_penalty if collided else 0.0
        measures = episode_measures(np.array(self.gaps), np.array(self.speeds),
                                    np.array(self.lead_speeds), np.array(self.accels), dt)
        counts = self.counts
        return EpisodeSummary(
            scenario=scenario.name, method=method, d_gap=scenario.dangerous.d_gap, seed=seed,
            collided=int(collided), collision_time=self.collision_time,
            reward_traj=self.reward, warning_cost=self.warning_cost,
            n_text=counts[WarningLevel.text], n_voice=counts[WarningLevel.voice],
            n_alarm=counts[WarningLevel.alarm], n_takeover=counts[WarningLevel.takeover],
            min_gap=measures["min_gap"], min_ttc=measures["min_ttc"],
            max_decel=measures["max_decel"], first_warning_time=self.first_warning,
            max_jerk=measures["max_jerk"], min_thw=measures["min_thw"],
            max_drac=measures["max_drac"], belief_fallbacks=belief_fallbacks,
            first_warning_ttc=self.first_warning_ttc,
            at_decel_limit=int(measures["max_decel"]
                               >= cfg.vehicle.decel_max - DECEL_LIMIT_TOL),
            collision_cost=collision_cost,
            objective=self.reward + self.warning_cost + collision_cost,
            responds=int(responds), aeb_activations=self.aeb_activations,
            aeb_first_time=self.aeb_first)


@dataclass
class EpisodeResult:
    """The episode's summary row, its per-step rows, its decision log (:attr:`decisions`) and
    the wall time of each decision (ms; kept apart from the log, which is deterministic given
    the seed)."""

    summary: EpisodeSummary
    steps: list[StepRow] = field(default_factory=list)
    belief_labels: tuple[str, ...] = ()
    log: DecisionLog = field(default_factory=DecisionLog)
    decision_wall_ms: list[tuple[float, float]] = field(default_factory=list)

    @property
    def decisions(self) -> list[dict[str, Any]]:
        """The decision log's rows (``decisions.csv``'s), in decision order."""
        return self.log.rows()


def run_episode(scenario: Scenario, cfg: Config, method: WarningMethod, *, seed: int,
                d_gap: float | None = None, record_steps: bool = True,
                sumo_args: Sequence[str] = (), sumo_outputs: dict[str, str] | None = None,
                backend: str = "libsumo", gui: bool = False, gui_delay_ms: float = 100.0,
                reuse_sumo: bool = True) -> EpisodeResult:
    """Run one closed-loop episode in SUMO; deterministic given ``seed``, whatever the
    backend.

    ``sumo_args`` are appended to SUMO's command line (e.g. to attach an SSM device);
    ``sumo_outputs`` asks SUMO for its own outputs, ``{kind: file}`` with kinds ``fcd``,
    ``ssm``, ``collision`` (written when the episode ends); ``backend`` is ``libsumo`` or
    ``traci`` (with ``gui``: watched in sumo-gui, ``gui_delay_ms`` a step); ``reuse_sumo``
    False starts a SUMO for this episode alone even where the process's shared simulation
    would serve (:class:`~warnsim.sumo.world.SumoWorld`; the bytes are the same)."""
    if d_gap is not None:
        scenario = _with_gap(scenario, d_gap)
    cfg = resolve_config(cfg, scenario)
    dt = scenario.step_length
    every = decision_steps(cfg, scenario)
    key = (id(cfg), scenario.step_length)
    if _SENSORS_OK.get(key) is not cfg:  # checked once per configuration and step
        check_sensors(cfg, scenario)
        if len(_SENSORS_OK) >= 64:
            _SENSORS_OK.clear()
        _SENSORS_OK[key] = cfg
    check_method(method, cfg, scenario)
    v_desire = cfg.reward.v_desire
    assert v_desire is not None  # resolve_config set it
    model = _driver_model(cfg, v_desire, dt)
    seeds = np.random.SeedSequence(seed)  # default_rng(seeds)'s streams, without it
    truth = cfg.truth_config
    truth_model = model if truth is cfg else _driver_model(truth, v_desire, dt)
    driver = GroundTruthDriver.from_config(truth, truth_model, seeds)
    nominal = ModeSpace.cached(seconds_to_steps(cfg.driver.T_D.nominal, dt),
                               seconds_to_steps(cfg.driver.T_R.nominal, dt))
    belief = BeliefFilter.from_config(cfg, model, nominal)
    perceive = (None if perception_is_ideal(cfg.sensors)  # ideal: the scene itself
                else Perception(cfg.sensors, seed, dt).observe)
    monitor = (DriverMonitor(cfg.driver_monitoring, seed, dt)
               if cfg.driver_monitoring.enabled else None)
    call_hook(method, "reset", EpisodeContext(cfg, scenario, model, dt, every))
    costs = cfg.reward.warning_cost
    rp = cfg.reward
    # the base class's observe does nothing: not called (a method that has its own is,
    # unless it says that it does nothing in this episode: observes_scenes)
    observes = ("observe" in getattr(method, "__dict__", {})
                or bool(call_hook(method, "observes_scenes")))

    steps: list[StepRow] = []
    decisions = DecisionLog()
    wall_ms: list[tuple[float, float]] = []
    tally = EpisodeTally()

    layer = (np.array(cfg.takeover.vector(truth_model.decel_max, dt))
             if cfg.aeb.independent else None)  # the independent AEB layer's braking
    layer_margin, layer_speed = cfg.aeb.trigger_margin, cfg.aeb.min_speed
    a_before = 0.0  # the ego's applied acceleration of the step before (the jerk limit's)
    extra = [*sumo_args, *sumo_output_args(sumo_outputs or {})]
    with SumoWorld(scenario, seed, extra_args=extra, backend=backend, gui=gui,
                   gui_delay_ms=gui_delay_ms, reuse=reuse_sumo) as world:
        scene = world.reset()
        times = _step_times(scenario.n_steps, dt)
        gaps, speeds, lead_speeds = tally.gaps.append, tally.speeds.append, \
            tally.lead_speeds.append  # tally.sample's, bound once
        accels = tally.accels.append
        # the steps between decisions in one compiled call where they can be (the same floats)
        compiled = CompiledSteps.of(
            world, driver, belief, scenario.n_steps, record_steps,
            (v_desire, rp.w_v, rp.w_acc),
            perceive is None and monitor is None and layer is None and not observes, every,
            bool(call_hook(method, "never_warns")), method, times)
        def finish_step(v: float, pgap: float, pv_lead: float, pa_lead: float,
                        a_applied: float, a_before: float, eyes: bool | None) -> float:
            """A step's rest after SUMO's step: the estimator's correction and clocks, the
            driver's clocks, the reward (tally.stepped's); the next step's ``a_before``."""
            if driver.aeb_active:  # the system brakes: no evidence about the driver
                belief.system_control()
            else:
                belief.observe_step(v, pgap, pv_lead, a_applied, pa_lead, a_before, eyes)
            driver.advance()
            tally.reward += trajectory_reward_scalar(v, a_applied, rp)
            accels(a_applied)
            return a_applied

        n_steps = scenario.n_steps
        k = 0
        python_decides = -1  # the step whose decision the compiled loop left to this one
        while k < n_steps:
            t = times[k]
            # scene.leader(), time_to_collision and the leader's acceleration in one call
            li, gap, v_lead, ttc, a_lead = leader_ttc(
                scene.s, scene.y, scene.length, scene.width, scene.v, scene.a,
                (scene.ego_s, scene.ego_lane_y, scene.lane_width, scene.ego_v))
            gaps(gap)
            speeds(scene.ego_v)
            lead_speeds(v_lead)
            if perceive is None:
                seen, pli, pgap, pv_lead, pttc = scene, li, gap, v_lead, ttc
            else:  # what the car knows: the perceived scene
                seen = perceive(scene)
                pli, pgap, pv_lead = seen.leader()
                pttc = time_to_collision(pgap, seen.ego_v, pv_lead)
            if observes:
                call_hook(method, "observe", seen)
            warning = WarningLevel.none
            decided = k % every == 0
            # the compiled loop makes a paper planner's decisions, this one too, unless it
            # left this one to Python (a take-over that starts the AEB)
            in_kernel = (decided and compiled is not None and compiled.decides
                         and not driver.aeb_active and k != python_decides)
            if decided and not in_kernel:
                obs = make_observation(t, seen, pli, pgap, pv_lead, pttc,
                                       driver.mode if method.oracle else None)
                w0 = time.perf_counter()
                warning = call_hook(method, "decide", obs, belief)
                wall_ms.append((t, (time.perf_counter() - w0) * 1e3))
                warning = as_warning(method, warning, t)
                log = as_log(method, call_hook(method, "last_decision"), t)
                if log is not None:
                    decisions.append({"t": t, **log, "chosen": warning.name})
                driver.warn(warning)
                if compiled is None or driver.aeb_active:  # else the kernel's first product
                    belief.predict(warning)
                world.show_warning(warning.name)
                if warning is not WarningLevel.none:
                    tally.warned(warning, costs.of(warning.name), t, ttc)
            if compiled is not None and not driver.aeb_active:
                # this step from the action on, and the steps to the next decision, in one call
                k0 = k  # a silent method's decisions after this one are the kernel's too
                how, k, tally.reward, a_before = compiled.run(
                    k0, n_steps if compiled.silent or compiled.decides
                    else min(n_steps, (k0 // every + 1) * every),
                    (li, gap, v_lead, ttc, a_lead), a_before, tally.reward,
                    DECIDE_FIRST if in_kernel else int(warning) if decided else -1)
                made = compiled.rows[k0:k]
                if compiled.silent:  # its decisions in the kernel took no time of its own
                    wall_ms += [(times[j], 0.0) for j in range(k0 + 1, k) if j % every == 0]
                kernel_made = compiled.decisions_made()  # the method's, made in the kernel
                if kernel_made is not None:
                    assert isinstance(method, PlannerMethod)  # (compiled_planning's)
                    # (a paper planner's own log: as_log's checks hold by construction)
                    decisions.defer(method.kernel_log(kernel_made, times, belief))
                    for j, w, ms in zip(kernel_made.k, kernel_made.chosen,
                                        kernel_made.wall_ms, strict=True):
                        wall_ms.append((times[j], ms))
                        if w:
                            level = WarningLevel(w)
                            tally.warned(level, costs.of(level.name), times[j],
                                         float(compiled.rows[j, R_TTC]))
                if record_steps:
                    labels = driver.space.labels
                    for j, row in enumerate(made.tolist(), k0):
                        lj = int(row[R_LEADER])
                        steps.append(StepRow(
                            t=times[j], ego_s=row[R_EGO_S], ego_v=row[R_EGO_V],
                            ego_a=row[R_ACTION], leader_id=scene.ids[lj] if lj >= 0 else "",
                            gap=row[R_GAP],
                            rel_speed=row[R_EGO_V] - row[R_V_LEAD] if lj >= 0 else math.nan,
                            ttc=row[R_TTC], true_mode=labels[int(compiled.modes[j])],
                            warning=(warning.name if j == k0 and not in_kernel else
                                     WARNINGS[compiled.warned[j]] if compiled.decides
                                     else "none") if j % every == 0 else "",
                            belief=compiled.beliefs[j].copy()))
                if k - k0 > 1:  # tally.sample's of the steps after the first
                    tally.gaps.extend(made[1:, R_GAP].tolist())
                    tally.speeds.extend(made[1:, R_EGO_V].tolist())
                    tally.lead_speeds.extend(made[1:, R_V_LEAD].tolist())
                compiled.raise_for(how)  # a vehicle SUMO lost, a call it refused
                tally.accels.extend(made[:len(made) - (how == HANDED_BACK), R_A_APPLIED].tolist())
                scene = world.buffered_scene()
                if how == DECIDE:  # step k's decision is this loop's
                    python_decides = k
                    if k == k0:  # no step made: the loop's top samples step k again
                        del tally.gaps[-1], tally.speeds[-1], tally.lead_speeds[-1]
                if how in (DONE, DECIDE):
                    continue
                world.collisions_of_step()
                if how == HANDED_BACK:  # the step's rest, the Python loop's
                    last = made[-1].tolist()
                    v = last[R_EGO_V]
                    a_before = finish_step(v, last[R_GAP], last[R_V_LEAD], last[R_A_LEAD],
                                           (scene.ego_v - v) / dt, a_before, None)
                if world.ego_collided:
                    k -= 1  # the step of the collision, as the loop below leaves it
                    tally.collision_time = round((k + 1) * dt, 9)
                    break
                continue
            v = scene.ego_v
            pa_lead = a_lead if seen is scene else (float(seen.a[pli]) if pli >= 0 else 0.0)
            if layer is not None and not driver.aeb_active and aeb_triggers(
                    v, pgap, pv_lead, pa_lead, layer, layer_margin, layer_speed):
                driver.engage(layer, layer=True)  # whatever the method decided
                tally.aeb_fired(t)
            a = driver.act(v, gap, v_lead, a_lead, (pgap, pv_lead, pa_lead))
            eyes = None if monitor is None else monitor.read(driver.mode.behaviour)
            v_next = max(0.0, v + a * dt)
            if record_steps:
                steps.append(StepRow(
                    t=t, ego_s=scene.ego_s, ego_v=v, ego_a=a,
                    leader_id=scene.ids[li] if li >= 0 else "", gap=gap,
                    rel_speed=v - v_lead if li >= 0 else math.nan, ttc=ttc,
                    true_mode=driver.label, warning=warning.name if decided else "",
                    belief=belief.belief.copy()))
            scene = world.advance(v_next, world.scripts.step(world.t, scene))
            # the acceleration as SUMO measured it: what the sensors see
            a_before = finish_step(v, pgap, pv_lead, pa_lead, (scene.ego_v - v) / dt, a_before,
                                   eyes)
            if world.ego_collided:
                tally.collision_time = round((k + 1) * dt, 9)
                break
            k += 1
        if not math.isnan(tally.collision_time):  # standing still to the end of the episode
            tally.reward += (scenario.n_steps - k - 1) * trajectory_reward_scalar(0.0, 0.0, rp)
        _, gap, v_lead = scene.leader()  # the final state counts for the gap measures
        tally.sample(gap, scene.ego_v, v_lead)
    summary = tally.summary(scenario, method.name, seed, cfg, dt, belief.n_fallbacks,
                            driver.responds)
    return EpisodeResult(summary, steps, nominal.labels, decisions, wall_ms)
