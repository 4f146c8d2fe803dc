"""The configuration's value types: per-driver populations, the behaviour transition table,
the initial belief and the ground-truth ``truth`` document."""

from __future__ import annotations

import functools
import math
import statistics
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import yaml

from warnsim.config.loader import DATA_DIR, SAFE_LOADER, Where, is_number, type_name
from warnsim.warning import WARNINGS

PROB_TOL = 1e-9
"""Tolerance on a probability row summing to one."""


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
        if is_number(value):
            v = float(value)
            if not math.isfinite(v) or v < 0:
                raise where.error(f"must be a finite number >= 0, got {value!r}")
            return cls.fixed(v)
        if not isinstance(value, Mapping):
            raise where.error(
                f"must be a number or a mapping with 'dist' in {sorted(cls.KEYS)}, "
                f"got {type_name(value)}"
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
            if not is_number(v) or float(v) < 0 or not math.isfinite(float(v)):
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
            raise where.error(f"must be a mapping of rows {ROW_KINDS}, got {type_name(value)}")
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
                    f"must be a mapping of warnings to distributions, got {type_name(spec)}")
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
            if not is_number(p) or not 0.0 <= float(p) <= 1.0:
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
def load_default_transition() -> TransitionTable:
    path = DATA_DIR / "transition_default.yaml"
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
            raise where.error(f"must be a mapping {{blind: p, safe: p}}, got {type_name(value)}")
        probs = {}
        for k, p in value.items():
            key = str(k).lower()
            if key not in ("blind", "safe"):
                raise where.child(str(k)).error("unknown mode; allowed: blind, safe")
            if not is_number(p) or not 0.0 <= float(p) <= 1.0:
                raise where.child(str(k)).error(f"probability must be in [0, 1], got {p!r}")
            probs[key] = float(p)
        total = sum(probs.values())
        if abs(total - 1.0) > PROB_TOL:
            raise where.error(f"probabilities must sum to 1 (tolerance {PROB_TOL:g}), sum to "
                              f"{total!r}")
        return cls(probs.get("blind", 0.0), probs.get("safe", 0.0))

    def to_yaml(self) -> Any:
        return {"blind": self.blind, "safe": self.safe}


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
                              f"{type_name(value)}")
        for key, sub in value.items():
            if key not in TRUTH_SECTIONS:
                raise where.child(str(key)).error(
                    f"unknown key; allowed: {', '.join(TRUTH_SECTIONS)}")
            if sub is not None and not isinstance(sub, Mapping):
                raise where.child(key).error(f"must be a mapping, got {type_name(sub)}")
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
