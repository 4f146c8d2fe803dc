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
    Observation,
    WarningMethod,
    as_log,
    as_warning,
    call_hook,
    check_method,
)
from warnsim.metrics import episode_measures
from warnsim.modes import ModeSpace
from warnsim.rewards import trajectory_reward_scalar
from warnsim.scenario import Scenario
from warnsim.scene import time_to_collision
from warnsim.sensors import Perception
from warnsim.sumo.launch import sumo_output_args
from warnsim.sumo.world import SumoWorld
from warnsim.warning import WarningLevel

EPISODE_COLUMNS = (
    "scenario", "method", "d_gap", "seed", "collided", "collision_time", "reward_traj",
    "warning_cost", "n_text", "n_voice", "n_alarm", "n_takeover", "min_gap", "min_ttc",
    "max_decel", "first_warning_time", "max_jerk", "min_thw", "max_drac", "belief_fallbacks",
    "first_warning_ttc", "at_decel_limit", "collision_cost", "objective", "responds",
    "aeb_activations", "aeb_first_time",
)
DECEL_LIMIT_TOL = 0.05
"""An episode is "at the deceleration limit" when its largest applied deceleration comes
within this many m/s^2 of ``vehicle.decel_max`` (SUMO's speeds carry rounding)."""
STEP_COLUMNS = ("t", "ego_s", "ego_v", "ego_a", "leader_id", "gap", "rel_speed", "ttc",
                "true_mode", "warning")


def resolve_config(cfg: Config, scenario: Scenario) -> Config:
    """Fill the values a configuration defers to the scenario (``v_desire``, ``idm.v0``)."""
    v_desire = cfg.reward.v_desire if cfg.reward.v_desire is not None else scenario.ego.speed
    v0 = cfg.idm.v0 if cfg.idm.v0 is not None else v_desire
    return dataclasses.replace(
        cfg, reward=dataclasses.replace(cfg.reward, v_desire=v_desire),
        idm=dataclasses.replace(cfg.idm, v0=v0))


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
    latencies = [(f"sensors.{name}.latency", getattr(cfg.sensors, name).latency, name)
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


@dataclass
class EpisodeResult:
    """The episode's summary row, its per-step rows, its decision log and the wall time of
    each decision (ms; kept apart from the log, which is deterministic given the seed)."""

    summary: dict[str, Any]
    steps: list[dict[str, Any]] = field(default_factory=list)
    belief_labels: tuple[str, ...] = ()
    decisions: list[dict[str, Any]] = field(default_factory=list)
    decision_wall_ms: list[tuple[float, float]] = field(default_factory=list)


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
        scenario = scenario.with_gap(d_gap)
    cfg = resolve_config(cfg, scenario)
    dt = scenario.step_length
    every = decision_steps(cfg, scenario)
    check_sensors(cfg, scenario)
    check_method(method, cfg, scenario)
    model = DriverModel.from_config(cfg, cfg.reward.v_desire, dt)  # type: ignore[arg-type]
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    truth = cfg.truth_config
    truth_model = model if truth is cfg else DriverModel.from_config(
        truth, cfg.reward.v_desire, dt)  # type: ignore[arg-type]
    driver = GroundTruthDriver.from_config(truth, truth_model, rng)
    nominal = ModeSpace.cached(seconds_to_steps(cfg.driver.T_D.nominal, dt),
                               seconds_to_steps(cfg.driver.T_R.nominal, dt))
    belief = BeliefFilter.from_config(cfg, model, nominal)
    perception = Perception(cfg.sensors, seed, dt)
    perceive = None if perception.ideal else perception.observe  # ideal: the scene itself
    monitor = (DriverMonitor(cfg.driver_monitoring, seed, dt)
               if cfg.driver_monitoring.enabled else None)
    call_hook(method, "reset", EpisodeContext(cfg, scenario, model, dt, every))
    costs = cfg.reward.warning_cost
    rp = cfg.reward

    steps: list[dict[str, Any]] = []
    decisions: list[dict[str, Any]] = []
    wall_ms: list[tuple[float, float]] = []
    counts = dict.fromkeys(WarningLevel, 0)
    reward = warning_cost = 0.0
    gaps: list[float] = []
    speeds: list[float] = []
    lead_speeds: list[float] = []
    accels: list[float] = []
    first_warning = first_warning_ttc = math.nan
    collision_time = math.nan

    layer = (np.array(cfg.takeover.vector(truth_model.decel_max, dt))
             if cfg.aeb.independent else None)  # the independent AEB layer's braking
    layer_margin, layer_speed = cfg.aeb.trigger_margin, cfg.aeb.min_speed
    aeb_activations, aeb_first = 0, math.nan
    a_before = 0.0  # the ego's applied acceleration of the step before (the jerk limit's)
    extra = [*sumo_args, *sumo_output_args(sumo_outputs or {})]
    with SumoWorld(scenario, seed, extra_args=extra, backend=backend, gui=gui,
                   gui_delay_ms=gui_delay_ms, reuse=reuse_sumo) as world:
        scene = world.reset()
        for k in range(scenario.n_steps):
            t = round(k * dt, 9)
            li, gap, v_lead = scene.leader()
            ttc = time_to_collision(gap, scene.ego_v, v_lead)
            gaps.append(gap)
            speeds.append(scene.ego_v)
            lead_speeds.append(v_lead)
            if perceive is None:
                seen, pli, pgap, pv_lead, pttc = scene, li, gap, v_lead, ttc
            else:  # what the car knows: the perceived scene
                seen = perceive(scene)
                pli, pgap, pv_lead = seen.leader()
                pttc = time_to_collision(pgap, seen.ego_v, pv_lead)
            call_hook(method, "observe", seen)
            warning = WarningLevel.none
            decided = k % every == 0
            if decided:
                obs = Observation(t, seen, pli, pgap, pv_lead, pttc,
                                  driver.mode if method.oracle else None)
                w0 = time.perf_counter()
                warning = call_hook(method, "decide", obs, belief)
                wall_ms.append((t, (time.perf_counter() - w0) * 1e3))
                warning = as_warning(method, warning, t)
                log = as_log(method, call_hook(method, "last_decision"), t)
                if log is not None:
                    decisions.append({"t": t, **log, "chosen": warning.name})
                driver.warn(warning)
                belief.predict(warning)
                world.show_warning(warning.name)
                if warning is not WarningLevel.none:
                    counts[warning] += 1
                    warning_cost += costs.of(warning.name)
                    if math.isnan(first_warning):
                        first_warning, first_warning_ttc = t, ttc
            v = scene.ego_v
            a_lead = float(scene.a[li]) if li >= 0 else 0.0
            pa_lead = a_lead if seen is scene else (float(seen.a[pli]) if pli >= 0 else 0.0)
            if layer is not None and not driver.aeb_active and aeb_triggers(
                    v, pgap, pv_lead, pa_lead, layer, layer_margin, layer_speed):
                driver.engage(layer, layer=True)  # whatever the method decided
                aeb_activations += 1
                if math.isnan(aeb_first):
                    aeb_first = t
            a = driver.act(v, gap, v_lead, a_lead, (pgap, pv_lead, pa_lead))
            eyes = None if monitor is None else monitor.read(driver.mode.behaviour)
            v_next = max(0.0, v + a * dt)
            if record_steps:
                steps.append({
                    "t": t, "ego_s": scene.ego_s, "ego_v": v, "ego_a": a, "leader_id": scene.ids[li]
                    if li >= 0 else "", "gap": gap, "rel_speed": v - v_lead if li >= 0 else
                    math.nan, "ttc": ttc, "true_mode": driver.label,
                    "warning": warning.name if decided else "", "belief": belief.belief.copy(),
                })
            scene = world.advance(v_next)
            a_applied = (scene.ego_v - v) / dt  # as SUMO measured it: what the sensors see
            if driver.aeb_active:  # the system brakes: no evidence about the driver
                belief.system_control()
            else:
                belief.observe_step(v, pgap, pv_lead, a_applied, pa_lead, a_before, eyes)
            a_before = a_applied
            driver.advance()
            reward += trajectory_reward_scalar(v, a_applied, rp)
            accels.append(a_applied)
            if world.ego_collided:
                collision_time = round((k + 1) * dt, 9)
                break
        collided = not math.isnan(collision_time)
        if collided:  # standing still to the end of the episode
            reward += (scenario.n_steps - k - 1) * trajectory_reward_scalar(0.0, 0.0, rp)
        _, gap, v_lead = scene.leader()  # the final state counts for the gap measures
        gaps.append(gap)
        speeds.append(scene.ego_v)
        lead_speeds.append(v_lead)
    collision_cost = -cfg.planner.collision_penalty if collided else 0.0
    measures = episode_measures(np.array(gaps), np.array(speeds), np.array(lead_speeds),
                                np.array(accels), dt)

    summary = {
        "scenario": scenario.name, "method": method.name, "d_gap": scenario.dangerous.d_gap,
        "seed": seed, "collided": int(collided),
        "collision_time": collision_time, "reward_traj": reward, "warning_cost": warning_cost,
        "n_text": counts[WarningLevel.text], "n_voice": counts[WarningLevel.voice],
        "n_alarm": counts[WarningLevel.alarm], "n_takeover": counts[WarningLevel.takeover],
        "min_gap": measures["min_gap"], "min_ttc": measures["min_ttc"],
        "max_decel": measures["max_decel"], "first_warning_time": first_warning,
        "max_jerk": measures["max_jerk"], "min_thw": measures["min_thw"],
        "max_drac": measures["max_drac"], "belief_fallbacks": belief.n_fallbacks,
        "first_warning_ttc": first_warning_ttc,
        "at_decel_limit": int(measures["max_decel"] >= cfg.vehicle.decel_max - DECEL_LIMIT_TOL),
        "collision_cost": collision_cost, "objective": reward + warning_cost + collision_cost,
        "responds": int(driver.responds),
        "aeb_activations": aeb_activations, "aeb_first_time": aeb_first,
    }
    return EpisodeResult(summary, steps, nominal.labels, decisions, wall_ms)
