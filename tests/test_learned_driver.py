"""The estimator learns this driver's BRAKE deceleration (``estimator.brake_decel_points``):
the joint filter is a mixture of one mode filter per deceleration point weighted by its
evidence, one point is the paper's filter, and in real SUMO episodes the posterior sits on
the driver's own deceleration after a stated time of braking."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from warnsim.config import load_config
from warnsim.driver import DriverModel
from warnsim.episode import run_episode
from warnsim.estimator import BeliefFilter, brake_decel_grid
from warnsim.methods import make_method
from warnsim.methods.simple import Schedule
from warnsim.modes import ModeSpace
from warnsim.scenario import load_scenario
from warnsim.transition import TransitionModel
from warnsim.warning import WarningLevel

ROOT = Path(__file__).resolve().parents[1]
HARD_BRAKE = ROOT / "sumo_scenarios" / "hard_brake" / "scenario.yaml"
LITERATURE = {"driver.preset": "literature", "aeb.independent": False,
              "sensors.preset": "ideal", "planner.predictor": "oracle"}
SLACK = 0.1
"""m/s^2: the posterior mean must be within half the spacing of the two support points
around the driver's deceleration (0.8-1.2 m/s^2 apart: a discrete belief settles on the
nearer) plus this."""


def tolerance(grid: np.ndarray, decel: float) -> float:
    """(Beyond the outermost points: the outermost spacing.)"""
    lo = min(max(int(np.searchsorted(grid, decel)) - 1, 0), len(grid) - 2)
    return 0.5 * float(grid[lo + 1] - grid[lo]) + SLACK


def test_the_prior_is_the_populations_equal_probability_points() -> None:
    cfg = load_config(None, {"driver.preset": "literature"})
    grid = brake_decel_grid(cfg)
    assert len(grid) == cfg.estimator.brake_decel_points == 7
    pop = cfg.driver.brake_decel
    assert grid == tuple(sorted(pop.quantile((i + 0.5) / 7) for i in range(7)))
    assert 2.0 < grid[0] < 3.0 and 7.5 < grid[-1] < 9.0
    # the paper's population has no spread, and one point is asked for: no learning
    assert brake_decel_grid(load_config(None, {})) == ()
    assert brake_decel_grid(load_config(None, {"driver.preset": "literature",
                                               "estimator.brake_decel_points": 1})) == ()


def _filters(n_points: int):
    cfg = load_config(None, {"driver.preset": "literature",
                             "estimator.brake_decel_points": n_points})
    model = DriverModel.from_config(cfg, 11.0, 0.1)
    space = ModeSpace(9, 10)
    return cfg, model, space, BeliefFilter.from_config(cfg, model, space)


def _drive(filters: list[BeliefFilter], rng: np.random.Generator, steps: int = 60) -> None:
    """The same random observations and warnings into every filter."""
    a_prev = 0.0
    for k in range(steps):
        if k % 5 == 0:
            w = WarningLevel(int(rng.integers(5)))
            for f in filters:
                f.predict(w)
        v, gap, vl = float(rng.uniform(3, 15)), float(rng.uniform(2, 40)), float(
            rng.uniform(0, 15))
        a = float(rng.uniform(-8.0, 1.5))
        for f in filters:
            f.observe_step(v, gap, vl, a, 0.0, a_prev)
        a_prev = a


def test_joint_filter_is_the_evidence_weighted_mixture_of_one_filter_per_point() -> None:
    cfg, model, space, joint = _filters(5)
    grid = -joint.brake_grid
    singles = []
    for d in grid:
        m = dataclasses.replace(model, a_decelerate=-float(d))
        singles.append(BeliefFilter(m, TransitionModel.cached(cfg.model_transition, space),
                                    cfg.driver.likelihood_sigma, {"blind": 0.99, "safe": 0.01},
                                    cfg.estimator.outlier_weight))
    joint = BeliefFilter(model, TransitionModel.cached(cfg.model_transition, space),
                         cfg.driver.likelihood_sigma, {"blind": 0.99, "safe": 0.01},
                         cfg.estimator.outlier_weight, brake_decels=tuple(grid))
    # each single filter's evidence, accumulated by hand
    log_ev = np.zeros(len(grid))
    rng = np.random.default_rng(3)
    a_prev = 0.0
    for k in range(60):
        if k % 5 == 0:
            w = WarningLevel(int(rng.integers(5)))
            for f in [joint, *singles]:
                f.predict(w)
        v, gap, vl = float(rng.uniform(3, 15)), float(rng.uniform(2, 40)), float(
            rng.uniform(0, 15))
        a = float(rng.uniform(-8.0, 1.5))
        for i, f in enumerate(singles):
            ll = f.log_likelihood(v, gap, vl, a, 0.0, a_prev)
            log_ev[i] += math.log(float(np.exp(ll) @ f.belief))
            f.observe_step(v, gap, vl, a, 0.0, a_prev)
        joint.observe_step(v, gap, vl, a, 0.0, a_prev)
        a_prev = a
    weights = np.exp(log_ev - log_ev.max())
    weights /= weights.sum()
    np.testing.assert_allclose(joint.decel_weights, weights, rtol=1e-8, atol=1e-12)
    for i, f in enumerate(singles):
        np.testing.assert_allclose(joint.joint[i] / joint.decel_weights[i], f.belief,
                                   rtol=1e-7, atol=1e-10)


def test_one_point_is_the_papers_filter_operation_for_operation() -> None:
    _, _, _, plain = _filters(1)
    assert not plain.learns_driver and plain.brake_grid.tolist() == [-4.9]
    cfg = load_config(None, {"driver.preset": "literature", "driver.brake_decel": None})
    model = DriverModel.from_config(cfg, 11.0, 0.1)
    other = BeliefFilter.from_config(cfg, model, ModeSpace(9, 10))
    _drive([plain, other], np.random.default_rng(9))
    assert np.array_equal(plain.belief, other.belief)


class _Recorder(Schedule):
    """A take-over at 1.0 s (the paper's reflex: the driver brakes at its own deceleration for
    T_R = 1 s), recording the estimator's deceleration belief at every decision."""

    def __init__(self) -> None:
        super().__init__([(1.0, WarningLevel.takeover)])
        self.seen: dict[float, tuple[float, float]] = {}

    def decide(self, obs, belief):  # type: ignore[no-untyped-def]
        self.seen[round(obs.t, 6)] = belief.decel_summary()
        return super().decide(obs, belief)


@pytest.mark.parametrize("decel", [2.5, 4.0, 6.0, 7.5])
def test_posterior_converges_to_the_drivers_own_deceleration_in_sumo(decel: float) -> None:
    """After 0.5 s of braking (of the reflex's T_R = 1 s) the posterior mean is within
    :func:`tolerance` (0.5-0.7 m/s^2) of the driver's deceleration for a driver up to
    4.5 m/s^2, whom the build-up at 12.65 m/s^3 brings there in 0.4 s; a stronger driver's
    is reached later, and the posterior is there after 1.0 s. Its spread has shrunk from the
    prior's 1.8 m/s^2 to below 0.6."""
    sc = load_scenario(HARD_BRAKE).with_gap(18.5)
    for seed in (0, 1):
        cfg = load_config(None, {**LITERATURE, "takeover.model": "reflex",
                                 "truth.driver.brake_decel": decel})
        probe = _Recorder()
        run_episode(sc, cfg, probe, seed=seed, record_steps=False)
        _, prior_sd = probe.seen[1.0]
        assert prior_sd > 1.5
        when = 1.5 if decel <= 4.5 else 2.0
        mean, sd = probe.seen[when]
        grid = np.array(brake_decel_grid(cfg))
        assert abs(mean - decel) <= tolerance(grid, decel), (seed, when, mean, sd)
        assert sd < 0.6, (seed, mean, sd)


def test_decisions_log_the_deceleration_belief(tmp_path: Path) -> None:
    sc = load_scenario(HARD_BRAKE).with_gap(13.5)
    cfg = load_config(None, LITERATURE)
    r = run_episode(sc, cfg, make_method("pomdp"), seed=0, record_steps=False)
    assert r.decisions and all({"decel_mean", "decel_sd", "risk_none", "risk_takeover",
                                "bound_binding"} <= set(d) for d in r.decisions)
    assert r.decisions[0]["decel_sd"] > 1.5  # the prior's
    paper = run_episode(sc, load_config(None, {**LITERATURE, "driver.preset": "paper"}),
                        make_method("pomdp"), seed=0, record_steps=False)
    assert "decel_mean" not in paper.decisions[0]
