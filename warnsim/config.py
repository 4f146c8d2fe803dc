"""One configuration schema: frozen dataclasses, loaded from YAML strictly.

Every field has a unit and a source in its ``doc``; ranges are checked on load. Any bad input
(unknown key, wrong type, out-of-range value, a transition row that does not sum to one)
raises a single :class:`ConfigError` naming the file, the dotted key path and what is allowed.
Overrides by dotted path (``planner.horizon=6``) go through the same loader and checks.

Sources (each with its reference in the README, "Defaults and their sources"):

- IDM: Treiber's traffic-simulation.de and the MovSim configs (Kesting): T 1.5 s, s0 2 m,
  a 1.0 m/s^2, b 1.5 m/s^2, delta 4.
- Emergency deceleration 9 m/s^2: SUMO's ``emergencyDecel`` default and MovSim.
- Reaction delay T_D 1.0 s: Summala 2000 (unalerted drivers react in 1.0-1.3 s); Green 2000
  (0.70-0.75 s expected, ~1.25 s unexpected).
- Rewards and warning costs: the paper, section VI-A.
- Planner dt 0.5 s, horizon 10: the paper, section VI-B.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import re
import statistics
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum, StrEnum
from pathlib import Path
from typing import Any, ClassVar

import yaml

from warnsim.warning import WARNINGS

SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
"""PyYAML's safe loader, in C where libyaml is there (10x faster; the same documents)."""

PROB_TOL = 1e-9
"""Tolerance on a probability row summing to one."""

MAX_HORIZON = 40
"""Largest ``planner.horizon`` (planner steps)."""
MAX_LOOKAHEAD_S = 20.0
"""Largest ``planner.horizon * planner.dt`` (s): 220 m ahead at the paper's 11 m/s."""
MAX_DRIVER_TIME_S = 10.0
"""Largest value a ``driver.T_D`` or ``driver.T_R`` population may take (s); measured
reaction times are 0.7-2 s (README, "Defaults and their sources")."""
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


_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


class ConfigError(ValueError):
    """Bad configuration input; the message names the source, the dotted key path and the rule."""

    def __init__(self, source: str, path: str, message: str) -> None:
        self.source = source
        self.path = path
        self.reason = message
        where = f"{source}: {path}" if path else source
        # one line whatever a key or value holds: control characters shown escaped
        super().__init__(_CONTROL.sub(lambda m: repr(m.group())[1:-1], f"{where}: {message}"))


@dataclass(frozen=True)
class Where:
    """Where a value came from, for error messages."""

    source: str
    path: str

    def child(self, key: str) -> Where:
        return Where(self.source, f"{self.path}.{key}" if self.path else key)

    def error(self, message: str) -> ConfigError:
        return ConfigError(self.source, self.path, message)


def _f(default: Any, doc: str, lo: float | None = None, hi: float | None = None,
       lo_open: bool = False, hi_open: bool = False, inf: bool = False) -> Any:
    """A dataclass field with documentation and an allowed range (``inf``: a float field
    that may also be ``.inf``; NaN never)."""
    meta = {"doc": doc, "lo": lo, "hi": hi, "lo_open": lo_open, "hi_open": hi_open}
    if inf:
        meta["inf"] = True
    if isinstance(default, (dict, list)) or dataclasses.is_dataclass(default):
        return field(default_factory=lambda: default, metadata=meta)
    return field(default=default, metadata=meta)


# --------------------------------------------------------------------------- custom value types


@dataclass(frozen=True)
class Population:
    """A per-driver parameter (seconds; m/s^2 for ``brake_decel``), drawn once per episode.

    YAML: a number (a population of one), or a mapping with ``dist`` one of
    ``fixed`` (``value``), ``uniform`` (``low``, ``high``), ``normal`` (``mean``, ``std``,
    truncated to [``low``, ``high``]) or ``lognormal`` (``median``, ``sigma`` of the log,
    truncated to [``low``, ``high``]). The planner and estimator use :attr:`nominal`: the
    value, the midpoint, the mean or the median.
    """

    dist: str
    params: tuple[tuple[str, float], ...]

    KEYS: ClassVar[dict[str, tuple[str, ...]]] = {
        "fixed": ("value",),
        "uniform": ("low", "high"),
        "normal": ("mean", "std", "low", "high"),
        "lognormal": ("median", "sigma", "low", "high"),
    }

    @classmethod
    def fixed(cls, value: float) -> Population:
        return cls("fixed", (("value", float(value)),))

    def __getitem__(self, key: str) -> float:
        return dict(self.params)[key]

    @property
    def nominal(self) -> float:
        p = dict(self.params)
        return {
            "fixed": lambda: p["value"],
            "uniform": lambda: 0.5 * (p["low"] + p["high"]),
            "normal": lambda: p["mean"],
            "lognormal": lambda: p["median"],
        }[self.dist]()

    @property
    def upper(self) -> float:
        """The largest value a draw can take (seconds)."""
        p = dict(self.params)
        return p["value"] if self.dist == "fixed" else p["high"]

    def sample(self, rng: Any) -> float:
        """One draw (seconds) with a ``numpy.random.Generator``: one uniform, mapped through
        the inverse CDF of the (truncated) distribution, so a narrow truncation costs nothing
        and never fails."""
        p = dict(self.params)
        if self.dist == "fixed":
            return p["value"]
        if self.dist == "uniform":
            return float(rng.uniform(p["low"], p["high"]))
        return self.quantile(float(rng.uniform()))

    def grid(self, n: int) -> tuple[float, ...]:
        """``n`` support points of equal probability: the quantiles at the midpoints of ``n``
        equal-probability bins (one point for a fixed value; distinct points only)."""
        if self.dist == "fixed":
            return (self["value"],)
        points = [self.quantile((i + 0.5) / n) for i in range(n)]
        return tuple(sorted(set(points)))

    def quantile(self, u: float) -> float:
        """The value of cumulative probability ``u`` in [0, 1] (the inverse CDF)."""
        p = dict(self.params)
        if self.dist == "fixed":
            return p["value"]
        if self.dist == "uniform":
            return p["low"] + u * (p["high"] - p["low"])
        if self.dist == "normal":
            mu, sigma, lo, hi = p["mean"], p["std"], p["low"], p["high"]
        else:  # lognormal: a truncated normal in log space
            mu, sigma = math.log(p["median"]) if p["median"] > 0 else -math.inf, p["sigma"]
            lo = math.log(p["low"]) if p["low"] > 0 else -math.inf
            hi = math.log(p["high"]) if p["high"] > 0 else -math.inf
        if sigma == 0.0 or lo == hi or not math.isfinite(mu):
            x = mu
        else:
            dist = statistics.NormalDist(mu, sigma)
            c_lo = dist.cdf(lo) if math.isfinite(lo) else 0.0
            c_hi = dist.cdf(hi)
            q = c_lo + u * (c_hi - c_lo)
            x = dist.inv_cdf(q) if 0.0 < q < 1.0 else (lo if q <= 0.0 else hi)
            x = min(max(x, lo), hi)
        return float(x) if self.dist == "normal" else (
            float(math.exp(x)) if math.isfinite(x) else 0.0)

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> Population:
        if _is_number(value):
            v = float(value)
            if not math.isfinite(v) or v < 0:
                raise where.error(f"must be a finite number >= 0, got {value!r}")
            return cls.fixed(v)
        if not isinstance(value, Mapping):
            raise where.error(
                f"must be a number or a mapping with 'dist' in {sorted(cls.KEYS)}, "
                f"got {_tname(value)}"
            )
        dist = value.get("dist")
        if not isinstance(dist, str) or dist not in cls.KEYS:
            raise where.child("dist").error(f"must be one of {sorted(cls.KEYS)}, got {dist!r}")
        keys = cls.KEYS[dist]
        extra = sorted(set(value) - {"dist", *keys})
        if extra:
            raise where.child(str(extra[0])).error(
                f"unknown key for dist {dist!r}; allowed: {', '.join(keys)}")
        missing = [k for k in keys if k not in value]
        if missing:
            raise where.child(missing[0]).error(f"required for dist {dist!r}")
        params = []
        for k in keys:
            v = value[k]
            if not _is_number(v) or float(v) < 0 or not math.isfinite(float(v)):
                raise where.child(k).error(f"must be a finite number >= 0, got {v!r}")
            params.append((k, float(v)))
        p = dict(params)
        if "low" in p and p["low"] > p["high"]:
            raise where.child("low").error(f"must be <= high ({p['high']}), got {p['low']}")
        if dist == "normal" and not p["low"] <= p["mean"] <= p["high"]:
            raise where.child("mean").error("must lie within [low, high]")
        if dist == "lognormal" and not p["low"] <= p["median"] <= p["high"]:
            raise where.child("median").error("must lie within [low, high]")
        return cls(dist, tuple(params))

    def to_yaml(self) -> Any:
        if self.dist == "fixed":
            return self["value"]
        return {"dist": self.dist, **dict(self.params)}


MODE_TARGETS = (
    "UNCHANGED", "SAFE", "BLIND", "BRAKE",
    "DELAY(BLIND->SAFE)", "DELAY(BLIND->BRAKE)", "DELAY(SAFE->BRAKE)",
)
"""What a transition entry may send a mode to. BRAKE and DELAY start with fresh clocks;
UNCHANGED keeps the mode and its clock."""

ROW_KINDS = ("BLIND", "SAFE", "BRAKE", "DELAY")

_ALLOWED_TARGETS = {
    "BLIND": ("UNCHANGED", "BLIND", "SAFE", "BRAKE", "DELAY(BLIND->SAFE)",
              "DELAY(BLIND->BRAKE)", "DELAY(SAFE->BRAKE)"),
    "SAFE": ("UNCHANGED", "SAFE", "BRAKE", "DELAY(SAFE->BRAKE)"),
    "BRAKE": ("UNCHANGED", "BRAKE"),
    "DELAY": ("UNCHANGED", "BRAKE"),
}
_RULE_TEXT = {
    "BLIND": "a warning may leave a blind driver blind or make them notice",
    "SAFE": "a warning never makes an attentive (SAFE) driver blind",
    "BRAKE": "a warning never turns BRAKE into SAFE (paper III-B): only UNCHANGED or BRAKE",
    "DELAY": "a pending reaction is kept (UNCHANGED) or replaced by an immediate BRAKE",
}


def _canon_target(text: str) -> str:
    return "".join(str(text).split()).upper()


@dataclass(frozen=True)
class TransitionTable:
    """Behaviour transition T(mode, w) of paper section III-B, as a table.

    YAML: ``{ROW: {warning: {target: probability}}}`` with ROW in BLIND, SAFE, BRAKE, DELAY
    (the last two apply to every clock), warning in none/text/voice/alarm/takeover and target
    in :data:`MODE_TARGETS`. Rules: every row sums to 1; ``takeover`` sends every
    mode to BRAKE at once; ``none`` leaves every mode UNCHANGED; a warning never turns BRAKE
    into SAFE; a warning never makes a SAFE driver blind. ``none`` and ``takeover`` may be left
    out (the rules fix them); the BRAKE and DELAY rows may be left out (UNCHANGED for every
    warning but takeover); BLIND and SAFE must give text, voice and alarm.
    """

    rows: tuple[tuple[str, tuple[tuple[str, tuple[tuple[str, float], ...]], ...]], ...]

    def distribution(self, row: str, warning: str) -> dict[str, float]:
        return dict(dict(dict(self.rows)[row])[warning])

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> TransitionTable:
        if not isinstance(value, Mapping):
            raise where.error(f"must be a mapping of rows {ROW_KINDS}, got {_tname(value)}")
        for key in value:
            if str(key).upper() not in ROW_KINDS:
                raise where.child(str(key)).error(f"unknown row; allowed: {', '.join(ROW_KINDS)}")
        given = {str(k).upper(): v for k, v in value.items()}
        rows = []
        for row in ROW_KINDS:
            rw = where.child(row)
            spec = given.get(row)
            if spec is None:
                if row in ("BLIND", "SAFE"):
                    raise rw.error("row is required (text, voice and alarm entries)")
                spec = {}
            if not isinstance(spec, Mapping):
                raise rw.error(
                    f"must be a mapping of warnings to distributions, got {_tname(spec)}")
            for w in spec:
                if w not in WARNINGS:
                    raise rw.child(str(w)).error(f"unknown warning; allowed: {', '.join(WARNINGS)}")
            entries = []
            for w in WARNINGS:
                ww = rw.child(w)
                dist = spec.get(w)
                if dist is None:
                    if w == "none" or row in ("BRAKE", "DELAY"):
                        dist = {"UNCHANGED": 1.0}
                    if w == "takeover":
                        dist = {"BRAKE": 1.0}
                    if dist is None:
                        raise ww.error("required: a mapping {target: probability}")
                entries.append((w, cls._parse_dist(row, w, dist, ww)))
            rows.append((row, tuple(entries)))
        return cls(tuple(rows))

    @staticmethod
    def _parse_dist(row: str, w: str, dist: Any, where: Where) -> tuple[tuple[str, float], ...]:
        if not isinstance(dist, Mapping) or not dist:
            raise where.error(f"must be a non-empty mapping {{target: probability}}, got {dist!r}")
        out: dict[str, float] = {}
        for raw_target, p in dist.items():
            target = _canon_target(raw_target)
            tw = where.child(str(raw_target))
            if target not in MODE_TARGETS:
                raise tw.error(f"unknown target; allowed: {', '.join(MODE_TARGETS)}")
            if target not in _ALLOWED_TARGETS[row]:
                raise tw.error(f"rule broken: {_RULE_TEXT[row]}; allowed in row {row}: "
                               f"{', '.join(_ALLOWED_TARGETS[row])}")
            if not _is_number(p) or not 0.0 <= float(p) <= 1.0:
                raise tw.error(f"probability must be a number in [0, 1], got {p!r}")
            if row in ("BLIND", "SAFE") and target == row:
                target = "UNCHANGED"
            out[target] = out.get(target, 0.0) + float(p)
        total = sum(out.values())
        if abs(total - 1.0) > PROB_TOL:
            raise where.error(f"rule broken: row must sum to 1 (tolerance {PROB_TOL:g}), sums to "
                              f"{total!r}")
        if w == "none" and out.get("UNCHANGED", 0.0) != 1.0:
            raise where.error("rule broken: 'none' leaves every mode unchanged "
                              "(must be {UNCHANGED: 1})")
        if w == "takeover" and out.get("BRAKE", 0.0) != 1.0:
            raise where.error("rule broken: 'takeover' sends every mode to BRAKE at once "
                              "(must be {BRAKE: 1})")
        return tuple(sorted((t, p) for t, p in out.items() if p > 0.0))

    def to_yaml(self) -> Any:
        return {row: {w: dict(d) for w, d in ws} for row, ws in self.rows}

    def with_non_responders(self, share: float) -> TransitionTable:
        """This table with ``share`` of every text, voice and alarm outcome replaced by the
        warning being missed (UNCHANGED); ``share == 0`` is the table itself."""
        if share == 0.0:
            return self
        rows = []
        for row, ws in self.rows:
            entries = []
            for w, dist in ws:
                if w in ("text", "voice", "alarm"):
                    out = {t: (1.0 - share) * p for t, p in dist}
                    out["UNCHANGED"] = out.get("UNCHANGED", 0.0) + share
                    dist = tuple(sorted((t, p) for t, p in out.items() if p > 0.0))
                entries.append((w, dist))
            rows.append((row, tuple(entries)))
        return TransitionTable(tuple(rows))


@functools.cache
def _load_default_transition() -> TransitionTable:
    path = Path(__file__).with_name("data") / "transition_default.yaml"
    with path.open() as fh:
        data = yaml.load(fh, Loader=SAFE_LOADER)
    return TransitionTable.from_yaml(data, Where(str(path), "transition"))


@dataclass(frozen=True)
class InitialBelief:
    """Initial belief over the unclocked modes ``SAFE`` and ``BLIND``; sums to 1."""

    blind: float = 0.5
    safe: float = 0.5

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> InitialBelief:
        if not isinstance(value, Mapping):
            raise where.error(f"must be a mapping {{blind: p, safe: p}}, got {_tname(value)}")
        probs = {}
        for k, p in value.items():
            key = str(k).lower()
            if key not in ("blind", "safe"):
                raise where.child(str(k)).error("unknown mode; allowed: blind, safe")
            if not _is_number(p) or not 0.0 <= float(p) <= 1.0:
                raise where.child(str(k)).error(f"probability must be in [0, 1], got {p!r}")
            probs[key] = float(p)
        total = sum(probs.values())
        if abs(total - 1.0) > PROB_TOL:
            raise where.error(f"probabilities must sum to 1 (tolerance {PROB_TOL:g}), sum to "
                              f"{total!r}")
        return cls(probs.get("blind", 0.0), probs.get("safe", 0.0))

    def to_yaml(self) -> Any:
        return {"blind": self.blind, "safe": self.safe}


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


class Predictor(StrEnum):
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
    belief_floor: float = _f(0.03, "POMDP plans only for modes with at least this belief (the "
                                   "design's 1e-3 makes it chase twice-ignored alarms: README)",
                             lo=0.0, hi=1.0)
    max_collision_risk: float | None = _f(
        DEFAULT_MAX_COLLISION_RISK, "the searchers choose only among warnings whose "
        "collision probability in their model (over the driver's mode and BRAKE deceleration "
        "and the predicted worlds) is at most this, and take over when none is; null: the "
        "paper's cost-only rule. Default: |reward.warning_cost.takeover| / "
        "planner.collision_penalty at the defaults (1e8 / 1e12), the risk at which the "
        "paper's costs trade a collision against a take-over (README, \"Risk bound\")",
        lo=0.0, hi=1.0)
    predictor: Predictor = _f(Predictor.causal, "prediction model g of the other vehicles: "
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

    def vector(self, vehicle_decel_max: float, dt: float) -> tuple[float, ...]:
        """The parameter vector of :data:`warnsim.aeb.AEB_PARAMS`."""
        decel = self.decel_max if self.decel_max is not None else vehicle_decel_max
        return (decel, self.jerk_max, self.margin, self.decel_margin, self.release_thw, dt)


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


MAX_SENSOR_LATENCY_S = 2.0
"""Largest ``sensors.<sensor>.latency`` (s): automotive radars and cameras report within
50-300 ms; beyond 2 s an object list is no longer a view of the present."""
MAX_FALSE_RATE = 10.0
"""Largest ``sensors.<sensor>.false_rate`` (false targets per second)."""
MAX_TRACKER_CYCLES = 50
"""Largest ``sensors.tracker.confirm`` and ``sensors.tracker.coast`` (cycles of 0.1 s)."""
MAX_TRACKER_SIGMA = 1000.0
"""Largest ``sensors.tracker.jerk_sigma`` (m/s^3) and ``lateral_sigma`` (m/s^2)."""


class SensorPreset(StrEnum):
    """A set of the sensors' values under a file's own: ``ideal`` the exact scene (the
    dataclasses' own values), ``production`` a production forward radar and camera
    (``warnsim/data/sensors/production.yaml``, sources in ``production.sources.yaml``; the
    default of a configuration, :data:`DEFAULT_SENSOR_PRESET`)."""

    ideal = "ideal"
    production = "production"


@dataclass(frozen=True)
class SensorParams:
    """One forward sensor (the radar): what it detects of the vehicles ahead, and how well.
    The defaults are ideal: every vehicle ahead, exactly, at once."""

    enabled: bool = _f(True, "whether the sensor is fitted (at least one of radar and camera "
                       "must be)")
    range_max: float = _f(math.inf, "detection range to the target's rear bumper, m; .inf: "
                          "unlimited", lo=0.0, lo_open=True, inf=True)
    fov: float = _f(360.0, "full horizontal field of view centred on the ego's heading, deg",
                    lo=0.0, hi=360.0, lo_open=True)
    occlusion: bool = _f(False, "a target whose line of sight from the ego's front centre is "
                         "blocked by a nearer vehicle's rear face is detected with "
                         "p_detect_occluded instead of p_detect")
    p_detect_occluded: float = _f(1.0, "detection probability per cycle of an occluded "
                                  "target (with occlusion)", lo=0.0, hi=1.0)
    sigma_range: float = _f(0.0, "SD of the range noise, m (the SD is sqrt(sigma_range^2 + "
                            "(sigma_range_frac * range)^2))", lo=0.0)
    sigma_range_frac: float = _f(0.0, "SD of the range noise as a fraction of the range",
                                 lo=0.0, hi=1.0)
    sigma_range_rate: float = _f(0.0, "SD of the range-rate noise, m/s", lo=0.0)
    sigma_lateral: float = _f(0.0, "SD of the lateral-position noise, m", lo=0.0)
    latency: float = _f(0.0, "s; a whole multiple of the scenario's step_length: the object "
                        "list at t shows the targets' relative state at t - latency, in the "
                        f"ego's current frame; at most {MAX_SENSOR_LATENCY_S:g} s", lo=0.0,
                        hi=MAX_SENSOR_LATENCY_S)
    p_detect: float = _f(1.0, "detection probability per cycle of a target in range and "
                         "field of view, not occluded", lo=0.0, hi=1.0)
    false_rate: float = _f(0.0, "stationary false targets per second (clutter: an overhead "
                           f"sign, a drain cover) in the ego's lane ahead; at most "
                           f"{MAX_FALSE_RATE:g}", lo=0.0, hi=MAX_FALSE_RATE)
    false_duration: float = _f(0.5, "how long a false target persists, s", lo=0.0, hi=10.0,
                               lo_open=True)


@dataclass(frozen=True)
class CameraParams(SensorParams):
    """The forward camera: the radar's fields; its occlusion is total (``p_detect_occluded``
    must be 0 when ``occlusion`` is true: a camera does not see through a vehicle)."""

    def __post_init__(self) -> None:
        if self.occlusion and self.p_detect_occluded != 0.0:
            raise ConfigError("config", "", "occlusion is true, so p_detect_occluded must be 0 "
                              "(a camera does not see through a vehicle), got "
                              f"{self.p_detect_occluded!r}")


@dataclass(frozen=True)
class TrackerParams:
    """How detections become the tracks the methods see (association by the true vehicle
    id: a perfect associator)."""

    confirm: int = _f(1, "detections in a row before a track is reported", lo=1,
                      hi=MAX_TRACKER_CYCLES)
    coast: int = _f(0, "cycles a confirmed track is held (predicted by its filter) "
                    "without a detection, then dropped", lo=0, hi=MAX_TRACKER_CYCLES)
    jerk_sigma: float = _f(1.0, "SD of the white jerk of the quiet model of a track's "
                           "longitudinal IMM filter (position, speed, acceleration), m/s^3",
                           lo=0.0, lo_open=True, hi=MAX_TRACKER_SIGMA)
    manoeuvre_jerk_sigma: float = _f(20.0, "SD of the white jerk of the IMM filter's "
                                     "manoeuvre model (a brake's onset or end), m/s^3",
                                     lo=0.0, lo_open=True, hi=MAX_TRACKER_SIGMA)
    manoeuvre_switch: float = _f(0.01, "probability per simulation step that a track switches "
                                 "between the IMM filter's quiet and manoeuvre models",
                                 lo=0.0, hi=0.5)
    lateral_sigma: float = _f(0.5, "SD of the white lateral acceleration of a track's lateral "
                              "Kalman filter (position, lateral speed), m/s^2", lo=0.0,
                              lo_open=True, hi=MAX_TRACKER_SIGMA)


@dataclass(frozen=True)
class SensorsParams:
    """What the car can know: a forward radar and a forward camera fused into the object
    list that the methods, the predictors, the baselines and the estimator see. The
    ground-truth driver, SUMO, the take-over and the measures see the true scene.

    ``SensorsParams()`` is the ``ideal`` preset (its fields' own values); a configuration's
    default is the ``production`` preset (:data:`DEFAULT_SENSOR_PRESET`, laid under a file's
    own values by :func:`build_config`)."""

    preset: SensorPreset = _f(SensorPreset.ideal, "values of sensors that this file's own "
                              "override: production (the default: warnsim/data/sensors/"
                              "production.yaml, every number sourced) or ideal (the exact "
                              "scene)")
    radar: SensorParams = _f(SensorParams(), "the forward radar")
    camera: CameraParams = _f(CameraParams(), "the forward camera")
    tracker: TrackerParams = _f(TrackerParams(), "track confirmation and coasting")

    def __post_init__(self) -> None:
        if not (self.radar.enabled or self.camera.enabled):
            raise ConfigError("config", "", "at least one of radar.enabled and camera.enabled "
                              "must be true (with neither the methods would see an empty "
                              "road)")


# --------------------------------------------------------------------------- driver monitoring

DRIVER_MONITORING_SOURCES = Path(__file__).parent / "data" / "driver_monitoring.sources.yaml"
"""Source, confidence and note of every default of the ``driver_monitoring`` section."""


@dataclass(frozen=True)
class EyesOnRoad:
    """P(eyes on the road) per behaviour; a DELAY(b -> a) mode looks like its ``b`` (the
    driver has not yet turned to the hazard). Sources: driver_monitoring.sources.yaml."""

    safe: float = _f(0.8, "an attentive driver: about 80 % of routine driving's glance time "
                          "is on the forward path (Morando, Victor & Dozza 2019)", lo=0.0,
                     hi=1.0)
    blind: float = _f(0.5, "an inattentive driver: about 50 % on path during visual "
                           "time-sharing (Morando, Victor & Dozza 2019)", lo=0.0, hi=1.0)
    brake: float = _f(0.8, "a braking driver, as SAFE (assumed: the driver has noticed)",
                      lo=0.0, hi=1.0)


@dataclass(frozen=True)
class DriverMonitoringParams:
    """A driver-monitoring camera: each simulation step a reading "eyes on road" / "eyes
    off road" / none (a dropout), made from the simulated driver's true mode and used by the
    estimator as a second likelihood beside the ego's acceleration. Off by default (then
    nothing changes)."""

    enabled: bool = _f(False, "whether the car has the camera and the estimator uses it")
    p_eyes_on: EyesOnRoad = _f(EyesOnRoad(), "P(eyes on the road) per behaviour")
    accuracy: float = _f(0.93, "P(the camera classifies the gaze right), on and off alike "
                               "(gaze-zone CNNs: 92-93 %, Vora et al. 2017, Dari et al. 2020)",
                         lo=0.5, hi=1.0)
    latency: float = _f(0.1, "s; a whole multiple of the scenario's step_length: the reading "
                             "at t is of the gaze at t - latency (assumed); at most "
                             f"{MAX_SENSOR_LATENCY_S:g} s", lo=0.0, hi=MAX_SENSOR_LATENCY_S)
    dropout: float = _f(0.05, "probability per step that no reading arrives (face or eyes "
                              "not tracked; assumed)", lo=0.0, hi=1.0)


TRUTH_SECTIONS = ("driver", "idm", "transition")
"""The sections of a configuration that describe the human driver: a preset sets them, and
``truth`` may give the simulated drivers other values than the models believe."""


@dataclass(frozen=True)
class Truth:
    """The simulated (ground-truth) drivers where they differ from the planners' and the
    estimator's model of them: a partial ``driver`` / ``idm`` / ``transition`` document laid
    over the model's sections (``driver.preset`` here first replaces all three with that
    preset's). Empty: the drivers are what the models believe."""

    doc: tuple[tuple[str, Any], ...] = ()

    @classmethod
    def from_yaml(cls, value: Any, where: Where) -> Truth:
        if value is None:
            value = {}
        if not isinstance(value, Mapping):
            raise where.error(f"must be a mapping of {', '.join(TRUTH_SECTIONS)}, got "
                              f"{_tname(value)}")
        for key, sub in value.items():
            if key not in TRUTH_SECTIONS:
                raise where.child(str(key)).error(
                    f"unknown key; allowed: {', '.join(TRUTH_SECTIONS)}")
            if sub is not None and not isinstance(sub, Mapping):
                raise where.child(key).error(f"must be a mapping, got {_tname(sub)}")
        return cls(tuple((k, _freeze(value[k] or {})) for k in TRUTH_SECTIONS if k in value))

    def to_yaml(self) -> Any:
        return {k: _thaw(v) for k, v in self.doc}


def _freeze(v: Any) -> Any:
    if isinstance(v, Mapping):
        return tuple((k, _freeze(x)) for k, x in v.items())
    if isinstance(v, list):
        return ("__list__", tuple(_freeze(x) for x in v))
    return v


def _thaw(v: Any) -> Any:
    if isinstance(v, tuple) and len(v) == 2 and v[0] == "__list__":
        return [_thaw(x) for x in v[1]]
    if isinstance(v, tuple):
        return {k: _thaw(x) for k, x in v}
    return v


PRESET_DIR = Path(__file__).parent / "data" / "presets"


@functools.cache
def _preset_file(name: str) -> dict[str, Any]:
    path = PRESET_DIR / f"{name}.yaml"
    data = read_yaml(path) if path.is_file() else {}
    return data or {}


def preset_doc(name: str) -> dict[str, Any]:
    """The full ``driver`` / ``idm`` / ``transition`` sections of preset ``name``: the
    defaults with the preset file's values laid over them."""
    base = {sec: to_plain(_default_of(Config, sec)) for sec in TRUTH_SECTIONS}
    doc = deep_merge(base, _preset_file(name))
    doc["driver"]["preset"] = name
    return doc


def deep_merge(base: Mapping[str, Any], top: Mapping[str, Any], path: str = "") -> dict[str, Any]:
    """``top`` laid over ``base``: mappings merge key by key, except a population (a mapping
    with ``dist``) and one warning's distribution of a transition row (``transition.ROW.W``),
    which ``top`` replaces whole."""
    out = _deepcopy(base)
    for key, value in top.items():
        if path == "transition" and isinstance(key, str):
            key = key.upper()  # rows are named in any case (the loader's rule)
        here = f"{path}.{key}" if path else str(key)
        old = out.get(key)
        leaf = here.count(".") >= 2 and here.startswith("transition.")
        if (isinstance(value, Mapping) and isinstance(old, Mapping) and "dist" not in value
                and not leaf):
            out[key] = deep_merge(old, value, here)
        else:
            out[key] = _deepcopy(value)
    return out


def _preset_name(data: Mapping[str, Any], overrides: Mapping[str, Any],
                 section: str = "driver") -> Any:
    """The ``SECTION.preset`` (``driver.preset``, ``sensors.preset``) that ``overrides`` or
    ``data`` asks for (``None``: none)."""
    for key, value in reversed(list(overrides.items())):
        if key == f"{section}.preset":
            return value
        if key == section and isinstance(value, Mapping) and "preset" in value:
            return value["preset"]
    sec = data.get(section)
    if isinstance(sec, Mapping):
        return sec.get("preset")
    return None


SENSOR_PRESET_DIR = Path(__file__).parent / "data" / "sensors"


@functools.cache
def _sensor_preset_file(name: str) -> dict[str, Any]:
    """The ``sensors`` section of ``warnsim/data/sensors/NAME.yaml`` (``ideal`` has none: it
    is the defaults); the file holds a partial configuration with ``sensors`` alone."""
    path = SENSOR_PRESET_DIR / f"{name}.yaml"
    data = read_yaml(path) if path.is_file() else {}
    data = data or {}
    if not isinstance(data, Mapping) or set(data) - {"sensors"}:
        raise ConfigError(str(path), "", "a sensor preset holds one section, sensors")
    section = data.get("sensors") or {}
    if not isinstance(section, Mapping):
        raise ConfigError(str(path), "sensors", "must be a mapping")
    if "preset" in section:
        raise ConfigError(str(path), "sensors.preset", "a preset file does not name a preset")
    return dict(section)


def sensor_preset_doc(name: str) -> dict[str, Any]:
    """The full ``sensors`` section of sensor preset ``name``: the defaults (``ideal``) with
    the preset file's values laid over them."""
    doc = deep_merge(to_plain(SensorsParams()), _sensor_preset_file(name))
    doc["preset"] = name
    return doc


DEFAULT_SENSOR_PRESET = SensorPreset.production
"""The sensor preset of a configuration that names none (``Config().sensors``): the
sensors a car could have."""


@functools.cache
def default_sensors() -> SensorsParams:
    """The ``sensors`` of a configuration that names no preset: :data:`DEFAULT_SENSOR_PRESET`."""
    name = DEFAULT_SENSOR_PRESET.value
    return build_checked(SensorsParams, sensor_preset_doc(name),
                         str(SENSOR_PRESET_DIR / f"{name}.yaml"), {})


def _check_sensor_preset(name: Any, where: Where) -> str:
    allowed = [p.value for p in SensorPreset]
    if not isinstance(name, str) or name not in allowed:
        raise where.error(f"must be one of {', '.join(allowed)}, got {name!r}")
    return name


def _check_preset(name: Any, where: Where) -> str:
    allowed = [p.value for p in DriverPreset]
    if not isinstance(name, str) or name not in allowed:
        raise where.error(f"must be one of {', '.join(allowed)}, got {name!r}")
    return name


@dataclass(frozen=True)
class Config:
    """The whole configuration of a run."""

    vehicle: VehicleLimits = _f(VehicleLimits(), "ego vehicle limits")
    idm: IdmParams = _f(IdmParams(), "IDM of SAFE and BLIND")
    driver: DriverParams = _f(DriverParams(), "the human driver")
    transition: TransitionTable = field(default_factory=_load_default_transition,
                                        metadata={"doc": "behaviour transition T(mode, w)"})
    reward: RewardParams = _f(RewardParams(), "rewards")
    estimator: EstimatorParams = _f(EstimatorParams(), "Bayesian filter")
    planner: PlannerParams = _f(PlannerParams(), "warning searcher")
    causal: CausalParams = _f(CausalParams(), "the causal predictor")
    takeover: TakeoverParams = _f(TakeoverParams(), "what a take-over does")
    aeb: AebParams = _f(AebParams(), "the independent AEB layer: brakes whatever the method "
                                     "decided")
    baselines: BaselineParams = _f(BaselineParams(), "TTC and rule-based baselines")
    sensors: SensorsParams = field(default_factory=lambda: default_sensors(), metadata={
        "doc": "what the car can know: the perceived scene of the methods"})
    driver_monitoring: DriverMonitoringParams = _f(
        DriverMonitoringParams(), "the driver-monitoring camera (eyes on road), a second "
        "likelihood of the estimator")
    truth: Truth = _f(Truth(), "the simulated drivers where they differ from the models' "
                      "belief: a partial driver / idm / transition document (truth.driver."
                      "preset first sets all three); empty: the drivers are as believed")

    def __post_init__(self) -> None:
        if self.truth.doc:
            object.__setattr__(self, "_truth_config", self._build_truth())
        ttc = self.baselines.ttc
        if not ttc.text >= ttc.voice >= ttc.alarm >= ttc.takeover:
            raise ConfigError("config", "baselines.ttc",
                              "thresholds must not rise with severity: text >= voice >= alarm "
                              ">= takeover")
        al = self.baselines.rule_alpha
        if not al.text <= al.voice <= al.alarm <= al.takeover:
            raise ConfigError("config", "baselines.rule_alpha",
                              "alphas must not fall with severity: text <= voice <= alarm <= "
                              "takeover")

    def _build_truth(self) -> Config:
        driver, idm, transition = _truth_sections(self.driver, self.idm, self.transition,
                                                  self.truth)
        return dataclasses.replace(self, driver=driver, idm=idm, transition=transition,
                                   truth=Truth())

    @property
    def truth_config(self) -> Config:
        """The configuration of the simulated drivers: this one with ``truth`` laid over its
        driver sections (itself when ``truth`` is empty)."""
        return getattr(self, "_truth_config", self)

    @functools.cached_property
    def model_transition(self) -> TransitionTable:
        """The transition table the estimator and the planners use: ``transition`` with
        ``driver.non_responder_share`` of every text, voice and alarm outcome sent back to
        the row's ``none`` outcome (a per-warning mixture of the population)."""
        return self.transition.with_non_responders(self.driver.non_responder_share)


@functools.lru_cache(maxsize=64)
def _truth_sections(driver: DriverParams, idm: IdmParams, transition: TransitionTable,
                    truth: Truth) -> tuple[DriverParams, IdmParams, TransitionTable]:
    """The simulated drivers' ``driver``, ``idm`` and ``transition``: the models' sections,
    replaced by ``truth.driver.preset``'s if it names one, with ``truth``'s values laid over
    them (cached: a run resolves its configuration once per episode)."""
    doc = {"driver": to_plain(driver), "idm": to_plain(idm), "transition": to_plain(transition)}
    over = truth.to_yaml()
    name = (over.get("driver") or {}).get("preset")
    if name is not None:
        doc.update(preset_doc(_check_preset(name, Where("config", "truth.driver.preset"))))
    doc = deep_merge(doc, over)
    return (_build_dataclass(DriverParams, doc["driver"], Where("config", "truth.driver")),
            _build_dataclass(IdmParams, doc["idm"], Where("config", "truth.idm")),
            TransitionTable.from_yaml(doc["transition"], Where("config", "truth.transition")))


# --------------------------------------------------------------------------- strict loader


_SCIENTIFIC = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+$")


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _tname(v: Any) -> str:
    return "null" if v is None else type(v).__name__


def _build(tp: Any, value: Any, where: Where, meta: Mapping[str, Any]) -> Any:
    origin = typing.get_origin(tp)
    if origin in (types.UnionType, typing.Union):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if value is None:
            return None
        return _build(args[0], value, where, meta)
    if dataclasses.is_dataclass(tp) and not hasattr(tp, "from_yaml"):
        return _build_dataclass(tp, value, where)
    if hasattr(tp, "from_yaml"):
        return tp.from_yaml(value, where)
    if isinstance(tp, type) and issubclass(tp, Enum):
        allowed = [e.value for e in tp]
        if value not in allowed:
            raise where.error(f"must be one of {', '.join(map(str, allowed))}, got {value!r}")
        return tp(value)
    if tp is bool:
        if not isinstance(value, bool):
            raise where.error(f"must be true or false, got {value!r}")
        return value
    if tp is int:
        if not isinstance(value, int) or isinstance(value, bool):
            raise where.error(f"must be an integer, got {_tname(value)} {value!r}")
        _check_range(float(value), where, meta)
        return value
    if tp is float:
        if isinstance(value, str) and _SCIENTIFIC.match(value):
            value = float(value)  # YAML 1.2 reads 1e8 as a number; PyYAML (YAML 1.1) does not
        if not _is_number(value):
            raise where.error(f"must be a number, got {_tname(value)} {value!r}")
        v = float(value)
        if math.isnan(v) or (math.isinf(v) and not meta.get("inf")):
            raise where.error(("must be a number or .inf" if meta.get("inf") else
                               "must be finite") + f", got {value!r}")
        _check_range(v, where, meta)
        return v
    if tp is str:
        if not isinstance(value, str):
            raise where.error(f"must be a string, got {_tname(value)}")
        return value
    raise TypeError(f"config schema has an unsupported type {tp!r} at {where.path}")


def _check_range(v: float, where: Where, meta: Mapping[str, Any]) -> None:
    lo, hi = meta.get("lo"), meta.get("hi")
    bad = (lo is not None and (v < lo or (meta.get("lo_open") and v == lo))) or (
        hi is not None and (v > hi or (meta.get("hi_open") and v == hi)))
    if bad:
        lb = "" if lo is None else ("(" if meta.get("lo_open") else "[") + f"{lo:g}"
        hb = "" if hi is None else f"{hi:g}" + (")" if meta.get("hi_open") else "]")
        if meta.get("inf") and hi is None:
            hb = ".inf]"
        rng = f"{lb or '(-inf'}, {hb or 'inf)'}"
        raise where.error(f"must be in {rng}, got {v!r}")


def _build_dataclass(cls: Any, value: Any, where: Where) -> Any:
    if value is None:
        value = {}
    if not isinstance(value, Mapping):
        raise where.error(f"must be a mapping, got {_tname(value)}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if not f.metadata.get("internal")}
    for key in value:
        if key not in fields:
            raise where.child(str(key)).error(
                f"unknown key; allowed: {', '.join(fields)}")
    kwargs = {}
    for name, f in fields.items():
        if name in value:
            kwargs[name] = _build(hints[name], value[name], where.child(name), f.metadata)
    try:
        return cls(**kwargs)
    except ConfigError as exc:  # cross-field checks in __post_init__, paths relative to cls
        raise ConfigError(where.source, where.child(exc.path).path if exc.path else where.path,
                          exc.reason) from None


def to_plain(obj: Any) -> Any:
    """The YAML-ready form of a config object (dicts, lists, numbers, strings)."""
    if hasattr(obj, "to_yaml"):
        return obj.to_yaml()
    if dataclasses.is_dataclass(obj):
        return {f.name: to_plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, Enum):
        return obj.value
    return obj


def dump_yaml(obj: Any) -> str:
    """The resolved configuration as YAML text; loading it gives an equal object."""
    return yaml.safe_dump(to_plain(obj), sort_keys=False, default_flow_style=False)


def parse_override(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` (VALUE read as a YAML scalar or flow collection) -> (key, value)."""
    if "=" not in text:
        raise ConfigError("--set", text, "must be KEY=VALUE with KEY a dotted path")
    key, raw = text.split("=", 1)
    key = key.strip()
    if not key or any(not part for part in key.split(".")):
        raise ConfigError("--set", text, "KEY must be a dotted path like planner.horizon")
    try:
        value = yaml.safe_load(raw) if raw.strip() else None
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or type(exc).__name__
        raise ConfigError(f"--set {text}", key, f"value is not valid YAML ({problem}); quote "
                          "a string, e.g. KEY='a: b'") from None
    return key, value


def apply_overrides(data: Mapping[str, Any], overrides: Mapping[str, Any], source: str = "--set"
                    ) -> dict[str, Any]:
    """A deep copy of ``data`` with each dotted-path override set (paths are checked on build)."""
    out = _deepcopy(data)
    for key, value in overrides.items():
        node = out
        parts = key.split(".")
        for i, part in enumerate(parts[:-1]):
            nxt = node.get(part)
            if nxt is None:
                nxt = node[part] = {}
            if not isinstance(nxt, dict):
                raise ConfigError(source, ".".join(parts[: i + 1]),
                                  f"is a value, not a section; cannot set {key}")
            node = nxt
        node[parts[-1]] = value
    return out


def _deepcopy(v: Any) -> Any:
    if isinstance(v, Mapping):
        return {k: _deepcopy(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_deepcopy(x) for x in v]
    return v


def split_overrides(overrides: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """Dotted-path overrides split in two: ``scenario.*`` paths (prefix removed) go to the
    scenario, every other path to the run configuration."""
    cfg_over: dict[str, Any] = {}
    sc_over: dict[str, Any] = {}
    for key, value in overrides.items():
        if key.startswith("scenario."):
            sc_over[key[len("scenario."):]] = value
        else:
            cfg_over[key] = value
    return cfg_over, sc_over


def read_yaml(path: str | Path) -> Any:
    """YAML from a file; a missing file, a directory, a file that is not UTF-8 text or a
    syntax error is a :class:`ConfigError` naming the file."""
    p = Path(path)
    if p.is_dir():
        raise ConfigError(str(p), "", "is a directory, not a YAML file")
    if not p.is_file():
        raise ConfigError(str(p), "", "file not found")
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise ConfigError(str(p), "", f"cannot be read: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ConfigError(str(p), "", f"not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset "
                          f"{exc.start}): a YAML file here is UTF-8") from None
    try:
        return yaml.load(text, Loader=SAFE_LOADER)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(str(p), "", f"malformed YAML{at}: "
                          f"{getattr(exc, 'problem', None) or exc}") from None


Origins = Mapping[str, tuple[str, str]]
"""Where each override came from, for error messages: ``key -> (source, path prefix)``, e.g.
``{"planner.horizon": ("runners/x.yaml", "set.")}``; the default is ``("--set KEY=VALUE",
"")``."""


def build_config(data: Any, source: str = "config",
                 overrides: Mapping[str, Any] | None = None,
                 origins: Origins | None = None) -> Config:
    """A :class:`Config` from plain data (as read from YAML), with optional overrides."""
    overrides = dict(overrides or {})
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise ConfigError(source, "", f"top level must be a mapping, got {_tname(data)}")
    try:
        name = _preset_name(data, overrides)
        if name is not None:
            data = deep_merge(preset_doc(_check_preset(name, Where(source, "driver.preset"))),
                              data)
        name = _preset_name(data, overrides, "sensors")
        if name is None:
            name = DEFAULT_SENSOR_PRESET.value
        if "sensors" in data and data["sensors"] is None:  # an empty section: the defaults
            data = {**data, "sensors": {}}
        where = Where(source, "sensors.preset")
        sensors = sensor_preset_doc(_check_sensor_preset(name, where))
        data = deep_merge({"sensors": sensors}, data)
        merged = apply_overrides(_with_custom_defaults(data, overrides),
                                 _over_sensor_preset(overrides, sensors))
    except ConfigError as exc:
        raise override_error(exc, overrides, origins) from None
    return build_checked(Config, merged, source, overrides, origins)


def _over_sensor_preset(overrides: dict[str, Any], sensors: Mapping[str, Any]
                        ) -> dict[str, Any]:
    """``overrides`` where one that sets a whole ``sensors`` section (``sensors``,
    ``sensors.radar``, ...) to a mapping is laid over the preset's values of that section:
    the keys it leaves out keep the preset's (the defaults of sensors), not the ideal
    values of the dataclasses."""
    out = dict(overrides)
    for key, value in overrides.items():
        parts = key.split(".")
        if parts[0] != "sensors" or not isinstance(value, Mapping):
            continue
        base: Any = sensors
        for part in parts[1:]:
            base = base.get(part) if isinstance(base, Mapping) else None
        if isinstance(base, Mapping):
            out[key] = deep_merge(base, value)
    return out


def override_error(exc: ConfigError, overrides: Mapping[str, Any], origins: Origins | None,
                   default_prefix: str = "") -> ConfigError:
    """``exc`` renamed after the override that touched its key (``origins`` or ``--set``);
    unchanged when no override did."""
    for key, value in overrides.items():
        if exc.path == key or exc.path.startswith(key + ".") or key.startswith(exc.path + "."):
            source, prefix = (origins or {}).get(
                key, (f"--set {default_prefix}{key}={value!r}", ""))
            return ConfigError(source, prefix + exc.path, exc.reason)
    return exc


def _with_custom_defaults(data: Mapping[str, Any], overrides: Mapping[str, Any]
                          ) -> dict[str, Any]:
    """Where an override reaches inside a value type (the transition table, a population)
    that ``data`` does not give, start from that value's default, so that
    ``transition.SAFE.alarm=...`` changes one entry of the default table."""
    out = _deepcopy(data)
    for key in overrides:
        cls: Any = Config
        node: dict[str, Any] = out
        parts = key.split(".")
        for i, part in enumerate(parts[:-1]):
            if not (dataclasses.is_dataclass(cls) and not hasattr(cls, "from_yaml")):
                break
            fields = {f.name: f for f in dataclasses.fields(cls)}
            if part not in fields:
                break
            tp = typing.get_type_hints(cls)[part]
            if hasattr(tp, "from_yaml"):
                if part not in node and i < len(parts) - 1:
                    node[part] = to_plain(_default_of(cls, part))
                break
            nxt = node.setdefault(part, {})
            if not isinstance(nxt, dict):
                break
            node, cls = nxt, tp
    return out


def _default_of(cls: Any, name: str) -> Any:
    f = {f.name: f for f in dataclasses.fields(cls)}[name]
    if f.default is not dataclasses.MISSING:
        return f.default
    return f.default_factory()  # type: ignore[misc]


def build_checked(cls: Any, merged: Mapping[str, Any], source: str,
                  overrides: Mapping[str, Any], origins: Origins | None = None) -> Any:
    """Build ``cls`` from data; an error in an overridden path names the override it came
    from (its ``origins`` entry, else ``--set KEY=VALUE``)."""
    try:
        return _build_dataclass(cls, merged, Where(source, ""))
    except ConfigError as exc:
        raise override_error(exc, overrides, origins) from None


def load_config(path: str | Path | None = None,
                overrides: Mapping[str, Any] | None = None,
                origins: Origins | None = None) -> Config:
    """Load a configuration file (``None``: the defaults) and apply dotted-path overrides."""
    if path is None:
        return build_config({}, "defaults", overrides, origins)
    return build_config(read_yaml(path), str(path), overrides, origins)


def field_docs(cls: Any = Config, prefix: str = "", default: Any = None
               ) -> list[tuple[str, Any, str]]:
    """(dotted path, default, doc) of every field, for documentation and ``warnsim config``;
    a section's defaults are those of ``Config()`` (``sensors``: the production preset's)."""
    out: list[tuple[str, Any, str]] = []
    default = cls() if default is None else default
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        path = f"{prefix}{f.name}"
        tp = hints[f.name]
        if dataclasses.is_dataclass(tp) and not hasattr(tp, "from_yaml"):
            out += field_docs(tp, path + ".", getattr(default, f.name))
        else:
            out.append((path, to_plain(getattr(default, f.name)), f.metadata.get("doc", "")))
    return out

