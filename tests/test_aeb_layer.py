"""The independent AEB layer (``aeb.independent``, :func:`warnsim.aeb.aeb_triggers`): its
braking distance against a numerical integration, its trigger time against the analytic rule
on a closing at constant speed, and in SUMO: it fires when the rule says, brakes whatever the
method decided, leaves a method's own take-over alone, and off changes nothing."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from warnsim.aeb import aeb_triggers, braking_distance
from warnsim.config import load_config
from warnsim.driver import DriverModel, GroundTruthDriver
from warnsim.episode import EpisodeResult, run_episode
from warnsim.methods import make_method
from warnsim.methods.simple import Schedule
from warnsim.modes import BLIND, SAFE, brake
from warnsim.scenario import load_scenario
from warnsim.warning import WarningLevel

ROOT = Path(__file__).resolve().parents[1]
CCR = ROOT / "sumo_scenarios" / "protocols" / "euro_ncap_ccr.yaml"
NUISANCE = ROOT / "sumo_scenarios" / "protocols" / "nuisance.yaml"
DECEL, JERK, MARGIN = 9.0, 12.65, 2.0
P = np.array([DECEL, JERK, MARGIN, 1.0, 1.0, 0.1])


def integrated(dv: float, decel: float, jerk: float, h: float = 1e-5) -> float:
    """The distance a speed difference ``dv`` takes to end under jerk-limited braking, by
    Euler steps of ``h`` s."""
    a = x = 0.0
    while dv > 0.0:
        a = min(decel, a + jerk * h)
        x += dv * h - 0.5 * a * h * h
        dv -= a * h
    return x


@pytest.mark.parametrize("dv", [0.5, 2.0, 3.2, 8.0, 13.9, 22.2])
def test_braking_distance_is_the_jerk_limited_stop(dv: float) -> None:
    assert braking_distance(dv, DECEL, JERK) == pytest.approx(integrated(dv, DECEL, JERK),
                                                              abs=2e-3)


@pytest.mark.parametrize("v, v_lead, margin_s", [(13.889, 0.0, 0.2), (22.222, 0.0, 0.2),
                                                  (13.889, 5.556, 0.0), (22.222, 5.556, 0.5)])
def test_the_trigger_fires_at_the_analytic_time_on_a_constant_closing(
        v: float, v_lead: float, margin_s: float) -> None:
    """Both at constant speed from 100 m: the first 0.1 s step at which it fires is the first
    at or after ``(100 - margin - D - closing * margin_s) / closing``."""
    closing, dt = v - v_lead, 0.1
    need = braking_distance(closing, DECEL, JERK) + closing * margin_s
    t_rule = (100.0 - MARGIN - need) / closing
    fired = next(k for k in range(2000)
                 if aeb_triggers(v, 100.0 - closing * k * dt, v_lead, 0.0, P, margin_s))
    assert fired == math.ceil(t_rule / dt - 1e-9)
    # the activation TTC at 50 km/h on a stopped car (the default margin 0.2 s): about 1.4 s
    if (v, v_lead, margin_s) == (13.889, 0.0, 0.2):
        assert (100.0 - closing * fired * dt) / closing == pytest.approx(1.43, abs=0.05)


def test_the_trigger_stays_off_when_nothing_closes() -> None:
    assert not aeb_triggers(20.0, 30.0, 20.0, 0.0, P, 0.2)  # following at its speed
    assert not aeb_triggers(20.0, math.inf, 0.0, 0.0, P, 0.2)  # nobody ahead
    assert not aeb_triggers(0.0, 1.0, 0.0, 0.0, P, 0.2)  # standing
    # a lead braking hard at the ego's speed: 30 m ahead not yet (the ego's stop, 29 m, plus
    # the margins, less the lead's 22 m), 8 m ahead yes
    assert not aeb_triggers(20.0, 30.0, 20.0, -9.0, P, 0.2)
    assert aeb_triggers(20.0, 8.0, 20.0, -9.0, P, 0.2)
    assert not aeb_triggers(2.0, 2.5, 0.0, 0.0, P, 0.2, min_speed=2.78)  # below its speed
    assert aeb_triggers(2.0, 2.5, 0.0, 0.0, P, 0.2)


def _run(case: str, method: str = "none", path: Path = CCR, seed: int = 0,
         **sets: object) -> EpisodeResult:
    cfg = load_config(None, {"sensors.preset": "ideal", **sets})
    sc = load_scenario(f"{path}#{case}")
    return run_episode(sc, cfg, make_method(method), seed=seed)


def test_in_sumo_the_layer_fires_by_the_rule_and_avoids_the_stopped_car() -> None:
    """CCRs 50 (a stopped car, nobody warns): the layer fires at the first step at which its
    rule holds on the scene SUMO gives, and the ego stops short; off, the ego collides."""
    on = _run("ccrs_50")
    off = _run("ccrs_50", **{"aeb.independent": False})
    assert off.summary.collided == 1 and off.summary.aeb_activations == 0
    assert math.isnan(off.summary.aeb_first_time)
    assert on.summary.collided == 0 and on.summary.aeb_activations == 1
    first = on.summary.aeb_first_time
    expect = next(s.t for s in off.steps
                  if aeb_triggers(s.ego_v, s.gap, s.ego_v - s.rel_speed, 0.0, P, 0.2, 2.78))
    assert first == expect
    labels = [s.true_mode for s in on.steps]
    assert labels[round(first / 0.1)] == "AEB"
    assert "AEB" not in labels[:round(first / 0.1)]
    # the same steps up to the trigger
    for a, b in zip(on.steps[:round(first / 0.1)], off.steps, strict=False):
        assert a.ego_v == b.ego_v and a.gap == b.gap


def test_a_method_that_takes_over_first_leaves_the_layer_nothing_to_do() -> None:
    cfg = load_config(None, {"sensors.preset": "ideal"})
    sc = load_scenario(f"{CCR}#ccrs_50")
    res = run_episode(sc, cfg, Schedule([(0.5, WarningLevel.takeover)]), seed=0)
    assert res.summary.n_takeover == 1 and res.summary.aeb_activations == 0
    assert res.summary.collided == 0


def test_off_or_never_firing_the_layer_changes_nothing() -> None:
    """Steady following (nothing closes): the layer never fires, and the episode is the one
    with the layer off, step for step, for a searcher on production sensors too."""
    for sets in ({"sensors.preset": "ideal"}, {"sensors.preset": "production"}):
        on = _run("steady_following", "pomdp", NUISANCE, 3, **sets)
        off = _run("steady_following", "pomdp", NUISANCE, 3, **{**sets,
                                                                 "aeb.independent": False})
        assert on.summary == off.summary
        assert on.decisions == off.decisions
        for a, b in zip(on.steps, off.steps, strict=True):
            assert np.array_equal(a.belief, b.belief)
            assert a == b  # every column but the belief (compared above)


def _driver(mode_label: str = "safe") -> GroundTruthDriver:
    cfg = load_config(None, {"driver.initial_mode": mode_label, "driver.action_noise_sigma": 0.0})
    model = DriverModel.from_config(cfg, 25.0, 0.1)
    return GroundTruthDriver.from_config(cfg, model, np.random.default_rng(0))


def test_the_layer_never_brakes_less_than_the_driver_and_hands_back_to_a_safe_driver() -> None:
    """A driver already braking at 4 m/s^2 (BRAKE), 40 m behind a stopped car at 10 m/s: the
    layer's AEB, engaged, would ease off to its jerk-limited build-up (about -1.3 m/s^2 in its
    first step); it brakes as the driver does. A take-over's AEB brakes by its law alone. The
    layer keeps the driver's mode while it brakes and hands back to SAFE."""
    for layer in (True, False):
        d = _driver()
        d.mode = brake(10)
        own = d.model.behaviour_means_scalar(10.0, 40.0, 0.0, 0.0, 0.0)[int(d.mode.behaviour)]
        d.engage(d.aeb if d.aeb is not None else P, layer=layer)
        a = d.act(10.0, 40.0, 0.0, 0.0)
        law = -1.265  # one step of the 12.65 m/s^3 build-up from 0
        if layer:
            assert a == pytest.approx(own) and own < law
            assert d.mode.behaviour == brake(10).behaviour
        else:
            assert a == pytest.approx(law, abs=1e-9)
    d = _driver("blind")
    d.engage(P, layer=True)
    assert d.mode == BLIND
    d.act(0.0, 5.0, 0.0, 0.0)  # stopped: it hands back
    assert not d.aeb_active and d.mode == SAFE


def test_a_false_target_is_braked_for_while_the_sensors_see_it() -> None:
    """Radar clutter every few seconds, steady following, nobody warns: each firing of the
    layer is one run of AEB steps in steps.csv (it brakes and hands back on what the sensors
    see, not on the true, free road), and the driver is SAFE once it has."""
    r = _run("steady_following", "none", NUISANCE, 0,
             **{"sensors.preset": "production", "sensors.radar.false_rate": 0.5,
                "sensors.radar.false_duration": 1.0})
    labels = [s.true_mode for s in r.steps]
    runs = sum(1 for i, x in enumerate(labels) if x == "AEB" and (i == 0 or labels[i - 1] != "AEB"))
    assert r.summary.aeb_activations == runs >= 1
    first = labels.index("AEB")
    assert labels[first + 1] == "AEB"  # more than one step
    assert all(x != "BLIND" for x in labels[first:])  # SAFE once handed back
