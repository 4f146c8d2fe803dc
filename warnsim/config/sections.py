"""The configuration's sections other than the sensors: vehicle, IDM, driver, rewards,
estimator, planner, causal predictor, take-over, AEB layer and baselines, each field with its
unit, range and source."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import ClassVar

from warnsim.config.loader import ConfigError
from warnsim.config.loader import setting as _f
from warnsim.config.values import PROB_TOL, InitialBelief, Population

MAX_HORIZON = 40
"""Largest ``planner.horizon`` (planner steps)."""
MAX_LOOKAHEAD_S = 20.0
"""Largest ``planner.horizon * planner.dt`` (s): 220 m ahead at the paper's 11 m/s."""
MAX_DRIVER_TIME_S = 10.0
"""Largest value a ``driver.T_D`` or ``driver.T_R`` population may take (s); measured
reaction times are 0.7-2 s (``docs/defaults.md``)."""
MAX_DELAY_LAG = 6
"""``pomdp_delay`` needs ``floor(T_D / planner.dt) <= 6`` for the nominal ``T_D``: its
dynamic program has ``5 ** floor(T_D / dt)`` states (6: about 45 ms a decision, 7: 4x that)."""
MAX_BRAKE_DECEL_POINTS = 25
"""Largest ``estimator.brake_decel_points``: a decision's cost grows with the points the
posterior keeps above ``planner.belief_floor``."""
DEFAULT_MAX_COLLISION_RISK = 1e-4
"""``planner.max_collision_risk``'s default: the paper's take-over cost over its collision
penalty (``1e8 / 1e12``). The cost-only rule prefers a warning ``w`` to a take-over while
``penalty * (P_w - P_takeover) < |cost_takeover|`` (the comfort terms are some 1e4 at most),
i.e. it accepts up to 1e-4 more collision probability to spare one take-over; the bound
keeps that figure but makes it absolute: no warning whose own collision probability exceeds
it, however the take-over fares."""


class InitialMode(StrEnum):
    """Ground-truth mode at t = 0 (the paper's experiments start BLIND)."""

    blind = "blind"
    safe = "safe"


class DriverPreset(StrEnum):
    """A set of the driver's values (``driver``, ``idm``, ``transition``) under a file's own:
    ``paper`` the paper's (the defaults), ``literature`` the published figures of
    ``warnsim/data/presets/literature.yaml`` (sources in ``literature.sources.yaml``)."""

    paper = "paper"
    literature = "literature"


class CarFollowing(StrEnum):
    """The attentive driver's car following (SAFE's action mean)."""

    idm = "idm"
    idm_cah = "idm_cah"


class PredictorKind(StrEnum):
    """Planner's prediction model ``g`` of the other vehicles."""

    oracle = "oracle"
    causal = "causal"
    constant_velocity = "constant_velocity"
    constant_acceleration = "constant_acceleration"


# --------------------------------------------------------------------------- schema sections


@dataclass(frozen=True)
class VehicleLimits:
    """Limits that clip every ego action (m/s^2, magnitudes)."""

    accel_max: float = _f(2.0, "largest acceleration, m/s^2 (design default)", lo=0.0)
    decel_max: float = _f(9.0, "emergency deceleration magnitude, m/s^2 (SUMO emergencyDecel, "
                               "MovSim)", lo=0.0, lo_open=True)


@dataclass(frozen=True)
class IdmParams:
    """Intelligent Driver Model of SAFE and BLIND (Treiber; MovSim configs by Kesting)."""

    v0: float | None = _f(None, "desired speed, m/s; null means reward.v_desire", lo=0.0,
                          lo_open=True)
    T: float = _f(1.5, "time headway, s (Treiber: 1.5, realistic 0.8-2)", lo=0.0)
    s0: float = _f(2.0, "jam distance, m (Treiber, MovSim)", lo=0.0)
    a: float = _f(1.0, "maximum acceleration, m/s^2 (MovSim)", lo=0.0, lo_open=True)
    b: float = _f(1.5, "comfortable deceleration, m/s^2 (MovSim)", lo=0.0, lo_open=True)
    delta: float = _f(4.0, "acceleration exponent (Treiber)", lo=0.0, lo_open=True)


@dataclass(frozen=True)
class DriverParams:
    """The human driver: initial mode, per-driver timings and action noise."""

    initial_mode: InitialMode = _f(InitialMode.blind, "ground-truth mode at t = 0 (paper VI-A)")
    T_D: Population = _f(Population.fixed(1.0), "reaction delay, s (Summala 2000: 1.0-1.3 s "
                                                "unalerted; Green 2000); at most "
                                                f"{MAX_DRIVER_TIME_S:g} s; pomdp_delay needs "
                                                "floor(nominal / planner.dt) <= "
                                                f"{MAX_DELAY_LAG}")
    T_R: Population = _f(Population.fixed(1.0), "duration of the reflex brake, s (design); at "
                                                f"most {MAX_DRIVER_TIME_S:g} s")
    action_noise_sigma: float = _f(0.1, "std of the ground-truth action noise, m/s^2", lo=0.0)
    likelihood_sigma: float = _f(0.3, "std of the estimator's Gaussian likelihood, m/s^2", lo=0.0,
                                 lo_open=True)
    a_decelerate: float = _f(-4.0, "BRAKE's acceleration, m/s^2 (negative); the planner's and "
                                   "the estimator's", hi=0.0, hi_open=True)
    preset: DriverPreset = _f(DriverPreset.paper, "values of driver, idm and transition that this "
                              "file's own override: paper (the defaults) or literature "
                              "(warnsim/data/presets/literature.yaml, every number sourced)")
    car_following: CarFollowing = _f(CarFollowing.idm, "SAFE's car following: idm (the paper's "
                                     "eq. 1) or idm_cah (IDM + constant-acceleration heuristic, "
                                     "Kesting, Treiber & Helbing 2010: no over-braking when a gap "
                                     "shrinks suddenly, e.g. a cut-in)")
    cah_coolness: float = _f(0.99, "coolness c of idm_cah (Kesting et al. 2010: 0.99; 0 is the "
                             "IDM)", lo=0.0, hi=1.0)
    jerk_max: float | None = _f(None, "how fast the driver's braking builds up, m/s^3: an action "
                                "mean is at most jerk_max * step below the last applied "
                                "acceleration (releasing is free); null: no limit (the paper)",
                                lo=0.0, lo_open=True)
    brake_decel: Population | None = _f(None, "per-driver magnitude of BRAKE's deceleration, "
                                        "m/s^2, drawn once per driver; where it spreads, the "
                                        "estimator's prior over this driver's "
                                        "(estimator.brake_decel_points); the models' BRAKE is "
                                        "a_decelerate otherwise; null: -a_decelerate for every "
                                        "driver")
    non_responder_share: float = _f(0.0, "share of drivers who never respond to text, voice or "
                                    "alarm (drawn once per driver); the models mix it into "
                                    "every warning's transition", lo=0.0, hi=1.0)

    def __post_init__(self) -> None:
        for name in ("T_D", "T_R"):
            pop: Population = getattr(self, name)
            if pop.upper > MAX_DRIVER_TIME_S:
                raise ConfigError("config", name, f"draws up to {pop.upper:g} s; at most "
                                  f"{MAX_DRIVER_TIME_S:g} s are allowed")
        if self.brake_decel is not None and self.brake_decel.nominal <= 0.0:
            raise ConfigError("config", "brake_decel", "must have a positive nominal value "
                              "(a deceleration magnitude, m/s^2)")


@dataclass(frozen=True)
class WarningCosts:
    """R_warning of the paper (section VI-A): the cost of issuing each warning."""

    none: float = _f(0.0, "cost of no warning", hi=0.0)
    text: float = _f(-1.0, "cost of a text warning", hi=0.0)
    voice: float = _f(-20.0, "cost of a voice warning", hi=0.0)
    alarm: float = _f(-50.0, "cost of an alarm", hi=0.0)
    takeover: float = _f(-1e8, "cost of taking over control", hi=0.0)

    def of(self, warning: str) -> float:
        return float(getattr(self, warning))


@dataclass(frozen=True)
class RewardParams:
    """R_traj = -w_v (v - v_desire)^2 - w_acc a^2 per 0.1 s step (paper section VI-A)."""

    w_v: float = _f(0.5, "weight of the squared speed error (paper)", lo=0.0)
    w_acc: float = _f(0.1, "weight of the squared acceleration (paper)", lo=0.0)
    v_desire: float | None = _f(None, "desired speed, m/s; null means the scenario's ego speed "
                                      "(11 m/s in the paper)", lo=0.0)
    warning_cost: WarningCosts = _f(WarningCosts(), "R_warning per warning (paper)")


@dataclass(frozen=True)
class EstimatorParams:
    """Bayesian mode filter of paper section IV."""

    initial_belief: InitialBelief = _f(InitialBelief(), "belief at t = 0 (design: 0.5/0.5)")
    outlier_weight: float = _f(1e-9, "weight of a uniform outlier density mixed into every "
                                     "mode's likelihood, so an action no mode explains leaves "
                                     "the belief unchanged instead of collapsing it", lo=0.0,
                               hi=1.0, hi_open=True)
    brake_decel_points: int = _f(7, "support points of the estimator's belief over this "
                                 "driver's BRAKE deceleration when driver.brake_decel spreads "
                                 "it (equal-probability bins of that population, the prior); "
                                 "the belief is joint with the mode and the planners plan "
                                 "with it; 1: BRAKE is driver.a_decelerate (the paper's)",
                                 lo=1, hi=MAX_BRAKE_DECEL_POINTS)


@dataclass(frozen=True)
class PlannerParams:
    """Optimal warning searcher of paper section V."""

    dt: float = _f(0.5, "planner step and decision period, s (paper)", lo=0.0, lo_open=True)
    horizon: int = _f(10, "search horizon in planner steps (paper: 10, i.e. 5 s); at most "
                          f"{MAX_HORIZON}, and horizon x dt at most {MAX_LOOKAHEAD_S:g} s (a "
                          "decision's cost grows linearly with both)", lo=1, hi=MAX_HORIZON)
    discount: float = _f(0.95, "discount gamma per planner step", lo=0.0, hi=1.0)
    Th_safety: float = _f(0.2, "eq. 9 threshold on b(BLIND)", lo=0.0, hi=1.0)
    collision_penalty: float = _f(1e12, "finite collision cost, charged once per branch", lo=0.0)
    takeover_cost: float | None = _f(None, "the planner's cost of a take-over (negative); null "
                                           "means reward.warning_cost.takeover", hi=0.0)
    belief_floor: float = _f(0.03, "POMDP plans only for modes with at least this belief "
                                   "(1e-3 makes it chase twice-ignored alarms: "
                                   "results/paper/README.md)", lo=0.0, hi=1.0)
    max_collision_risk: float | None = _f(
        DEFAULT_MAX_COLLISION_RISK, "the searchers choose only among warnings whose "
        "collision probability in their model (over the driver's mode and BRAKE deceleration "
        "and the predicted worlds) is at most this, and take over when none is; null: the "
        "paper's cost-only rule. Default: |reward.warning_cost.takeover| / "
        "planner.collision_penalty at the defaults (1e8 / 1e12), the risk at which the "
        "paper's costs trade a collision against a take-over (docs/model.md, \"Risk bound\")",
        lo=0.0, hi=1.0)
    predictor: PredictorKind = _f(PredictorKind.causal, "prediction model g of the other vehicles: "
                              "causal (from the perceived scene alone), constant_velocity, or "
                              "oracle (reads the scenario's script, which no car has: an upper "
                              "bound)")

    def __post_init__(self) -> None:
        if self.horizon * self.dt > MAX_LOOKAHEAD_S + 1e-9:
            raise ConfigError("config", "horizon", f"horizon x dt = {self.horizon} x {self.dt} s "
                              f"= {self.horizon * self.dt:g} s; at most {MAX_LOOKAHEAD_S:g} s")


@dataclass(frozen=True)
class HypothesisPriors:
    """Prior weight of each hypothesis of the causal predictor (sums to 1)."""

    decay: float = _f(0.5, "the acceleration decays with causal.accel_tau", lo=0.0, hi=1.0)
    constant_speed: float = _f(0.3, "the vehicle keeps its speed", lo=0.0, hi=1.0)
    constant_accel: float = _f(0.18, "it keeps its acceleration (a steady brake runs to a "
                                     "stop)", lo=0.0, hi=1.0)
    emergency_brake: float = _f(0.02, "it brakes at causal.emergency_decel to a stop; the knob "
                                      "that trades nuisance warnings for safety (below "
                                      "planner.belief_floor it is planned for only once the "
                                      "vehicle's deceleration makes it likely)", lo=0.0,
                                hi=1.0)

    def __post_init__(self) -> None:
        total = self.decay + self.constant_speed + self.constant_accel + self.emergency_brake
        if abs(total - 1.0) > PROB_TOL:
            raise ConfigError("config", "", f"priors must sum to 1 (tolerance {PROB_TOL:g}), "
                              f"sum to {total!r}")


@dataclass(frozen=True)
class CausalParams:
    """The causal multi-hypothesis predictor (``planner.predictor: causal``)."""

    priors: HypothesisPriors = _f(HypothesisPriors(), "prior weight of each hypothesis")
    accel_tau: float = _f(1.5, "decay time constant of a vehicle's acceleration, s (openpilot "
                               "radard _LEAD_ACCEL_TAU)", lo=0.0, lo_open=True)
    emergency_decel: float = _f(6.0, "deceleration of the emergency-brake hypothesis, m/s^2 "
                                     "(Euro NCAP CCRb's hard brake)", lo=0.0, lo_open=True)
    accel_sigma: float = _f(0.5, "std of a hypothesis's one-step acceleration prediction in "
                                 "its weight update, m/s^2", lo=0.0, lo_open=True)
    switch: float = _f(0.02, "share of the prior mixed into the weights every step, so a "
                             "hypothesis can come back", lo=0.0, hi=1.0)
    jerk_sigma: float = _f(10.0, "process noise of the speed/acceleration filter (white "
                                 "jerk), m/s^3; on an exact scene only (ideal sensors): a "
                                 "perceived scene's speeds and accelerations are the sensors' "
                                 "tracker's (sensors.tracker.*)", lo=0.0, lo_open=True)
    speed_sigma: float = _f(0.05, "speed measurement noise the filter assumes, m/s (radar "
                                  "range rate is of the order of 0.1 m/s); on an exact scene "
                                  "only, as jerk_sigma", lo=0.0, lo_open=True)


class TakeoverModel(StrEnum):
    """What a take-over does: the system's emergency braking, or the paper's reflex brake."""

    aeb = "aeb"
    reflex = "reflex"


@dataclass(frozen=True)
class TakeoverParams:
    """The take-over (:mod:`warnsim.aeb`); ``reflex`` is the paper's: the driver's BRAKE mode
    (``driver.a_decelerate`` for ``T_R``, then SAFE)."""

    model: TakeoverModel = _f(TakeoverModel.aeb, "aeb (automatic emergency braking) or "
                                                 "reflex (the paper's; its experiment pins it)")
    decel_max: float | None = _f(None, "the AEB's deceleration limit, m/s^2; null means "
                                       "vehicle.decel_max (9, SUMO emergencyDecel)", lo=0.0,
                                 lo_open=True)
    jerk_max: float = _f(12.65, "the AEB's jerk limit, m/s^3 (UN R157 braking build-up, "
                                "JRC-FSM)", lo=0.0, lo_open=True)
    margin: float = _f(2.0, "stop margin the AEB keeps to the vehicle ahead, m (IDM s0)",
                       lo=0.0)
    decel_margin: float = _f(1.0, "deceleration the AEB adds to what the closing needs, "
                                  "m/s^2 (assumed)", lo=0.0)
    release_thw: float = _f(1.0, "time headway at which the AEB hands back once not "
                                 "closing, s (assumed)", lo=0.0)

    VECTOR_FIELDS: ClassVar[tuple[str, ...]] = ("decel_max", "jerk_max", "margin",
                                                 "decel_margin", "release_thw", "dt")
    """The order of the AEB's parameter vector (:data:`warnsim.aeb.AEB_PARAMS`): these
    fields, the deceleration limit resolved, and the simulation step (s)."""

    def vector(self, vehicle_decel_max: float, dt: float) -> tuple[float, ...]:
        """The AEB's parameter vector, in :attr:`VECTOR_FIELDS` order."""
        decel = self.decel_max if self.decel_max is not None else vehicle_decel_max
        named = {"decel_max": decel, "dt": dt}
        return tuple(named[f] if f in named else getattr(self, f) for f in self.VECTOR_FIELDS)


MAX_AEB_TRIGGER_MARGIN_S = 2.0
"""Largest ``aeb.trigger_margin`` (s): beyond it the layer would brake at ordinary
following."""


@dataclass(frozen=True)
class AebParams:
    """The independent AEB layer (:mod:`warnsim.aeb`): brakes the ego on its own physics
    trigger, whatever the warning method decided, with the take-over's braking law and
    numbers (``takeover.decel_max``, ``jerk_max``, ``margin``, ``decel_margin``,
    ``release_thw``). The warning method's own take-over stays as it is; the methods plan
    without the layer (the warning system alone)."""

    independent: bool = _f(True, "the always-on AEB layer; false: the warning system alone "
                                 "(the paper's experiment and the committed runs pin it)")
    trigger_margin: float = _f(0.2, "s of closing at the current speed added to the distance "
                                    "the braking needs before the layer fires (the system's "
                                    "reaction and a reserve)", lo=0.0,
                               hi=MAX_AEB_TRIGGER_MARGIN_S)
    min_speed: float = _f(2.78, "m/s: the layer does not fire below this speed of the ego "
                                "(10 km/h, the lowest test speed of Euro NCAP's CCRs; a creep "
                                "at a standstill is the driver's)", lo=0.0, hi=70.0)


@dataclass(frozen=True)
class TtcLevels:
    """TTC threshold (s) under which each warning level fires."""

    text: float = _f(4.0, "s", lo=0.0)
    voice: float = _f(3.0, "s (SUMO SSM's default TTC conflict threshold)", lo=0.0)
    alarm: float = _f(2.5, "s (openpilot fcw.py)", lo=0.0)
    takeover: float = _f(1.5, "s", lo=0.0)


@dataclass(frozen=True)
class RuleAlphas:
    """alpha_w of eq. 12 per warning level; alpha = 1 is eq. 13's take-over condition."""

    text: float = _f(-1.0, "alpha for text")
    voice: float = _f(-0.5, "alpha for voice")
    alarm: float = _f(0.0, "alpha for alarm")
    takeover: float = _f(1.0, "alpha for take-over (eq. 13)")


@dataclass(frozen=True)
class BaselineParams:
    """TTC-threshold and rule-based (eqs. 11-13) warning systems."""

    ttc: TtcLevels = _f(TtcLevels(), "TTC thresholds per level")
    rule_acc_min: float = _f(-6.67, "acc_min of eq. 11, m/s^2 (GB/T 33577: 0.68 g)", hi=0.0,
                             hi_open=True)
    rule_T_D: float = _f(1.0, "T_D of eq. 11, s", lo=0.0)
    rule_alpha: RuleAlphas = _f(RuleAlphas(), "alpha_w per level")
