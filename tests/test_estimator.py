"""Bayesian mode estimation (paper section IV) on synthetic scenes, seeded."""

from __future__ import annotations

import numpy as np
import pytest

from warnsim import dynamics
from warnsim.config import Config
from warnsim.driver import DriverModel, GroundTruthDriver
from warnsim.estimator import BeliefFilter
from warnsim.modes import BLIND, SAFE, Kind, Mode, ModeSpace
from warnsim.transition import TransitionModel
from warnsim.warning import WarningLevel

DT = 0.1
DIVERGENCE = 0.3  # m/s^2 between the true mode's mean and the alternative's: one likelihood sigma
SEEDS = range(200)


def leader_braking_episode(cfg: Config, model: DriverModel, space: ModeSpace, truth: Mode,
                           warning: WarningLevel, alternative: Kind, seed: int,
                           seconds: float = 4.0, gap: float = 25.0) -> tuple[float, float]:
    """Leader 12 m/s brakes at 8 m/s^2 to 8 m/s at t = 0.5 s; the ego starts at 11 m/s.

    The filter is told ``warning`` at t = 0 (the truth is already in ``truth``). Returns the
    first time the true mode's action mean differs from ``alternative``'s by DIVERGENCE and the
    first time the posterior on the true (exact) mode reaches 0.9 from then on.
    """
    driver = GroundTruthDriver(model, TransitionModel(cfg.transition, space), truth,
                               cfg.driver.action_noise_sigma, np.random.default_rng(seed))
    filt = BeliefFilter.from_config(cfg, model, space)
    filt.predict(warning)
    x, v, xl, vl = 0.0, 11.0, gap, 12.0
    t_div = t_conf = np.inf
    for k in range(round(seconds / DT)):
        t = k * DT
        if t_div == np.inf:
            means = model.behaviour_means(v, xl - x, vl)
            if abs(means[int(driver.mode.behaviour)] - means[int(alternative)]) >= DIVERGENCE:
                t_div = t
        a = driver.act(v, xl - x, vl)
        x_next, v_next, a_applied = (float(q) for q in dynamics.step(x, v, a, DT))
        filt.correct(v, xl - x, vl, a_applied)
        if t_div < np.inf and t_conf == np.inf and filt.belief[space.index[driver.mode]] >= 0.9:
            t_conf = t
        filt.advance()
        driver.advance()
        lead_a = max(-8.0, (8.0 - vl) / DT) if t >= 0.5 else 0.0
        xl, vl, _ = (float(q) for q in dynamics.step(xl, vl, lead_a, DT))
        x, v = x_next, v_next
    return t_div, t_conf


@pytest.mark.parametrize(("truth", "alternative"), [(BLIND, Kind.SAFE), (SAFE, Kind.BLIND)])
def test_posterior_concentrates_on_the_true_mode(cfg: Config, model: DriverModel,
                                                 space: ModeSpace, truth: Mode,
                                                 alternative: Kind) -> None:
    ok = 0
    for seed in SEEDS:
        t_div, t_conf = leader_braking_episode(cfg, model, space, truth, WarningLevel.none,
                                               alternative, seed)
        assert t_div < np.inf, "the scene must make the modes' actions differ"
        ok += t_conf - t_div <= 1.5 + 1e-9
    assert ok >= 0.95 * len(SEEDS)


def test_after_a_noticed_warning_the_delay_expires_into_safe(cfg: Config, model: DriverModel,
                                                            space: ModeSpace) -> None:
    """Truth: the voice warning at t = 0 was noticed, DELAY(BLIND->SAFE) for T_D = 1 s.

    Until the delay expires the actions are blind's and cannot separate the modes; after it,
    the posterior must find SAFE within 1.5 s of SAFE's action diverging from BLIND's.
    """
    truth = space.fresh_delay(Kind.BLIND, Kind.SAFE)
    ok = 0
    for seed in SEEDS:
        t_div, t_conf = leader_braking_episode(cfg, model, space, truth, WarningLevel.voice,
                                               Kind.BLIND, seed)
        assert t_div >= 1.0 - 1e-9  # the delay hides the reaction for T_D
        ok += t_conf - t_div <= 1.5 + 1e-9
    assert ok >= 0.95 * len(SEEDS)


def test_indistinguishable_modes_keep_the_prior(cfg: Config, model: DriverModel,
                                                space: ModeSpace) -> None:
    """Free road at v0: SAFE and BLIND act alike, so the posterior must not invent certainty."""
    for seed in range(20):
        driver = GroundTruthDriver(model, TransitionModel(cfg.transition, space), BLIND,
                                   cfg.driver.action_noise_sigma, np.random.default_rng(seed))
        filt = BeliefFilter.from_config(cfg, model, space)
        x, v = 0.0, 11.0
        for _ in range(80):
            a = driver.act(v, np.inf, 0.0)
            x, v_next, a_applied = (float(q) for q in dynamics.step(x, v, a, DT))
            filt.observe_step(v, np.inf, 0.0, a_applied)
            driver.advance()
            v = v_next
        p = filt.kind_probabilities()
        assert p["BLIND"] == pytest.approx(0.5, abs=0.02)
        assert p["SAFE"] == pytest.approx(0.5, abs=0.02)


def test_prediction_step_spreads_belief_by_the_table(cfg: Config, model: DriverModel,
                                                     space: ModeSpace) -> None:
    filt = BeliefFilter.from_config(cfg, model, space)
    filt.predict(WarningLevel.alarm)
    p = filt.kind_probabilities()
    # 0.5 BLIND x (0.05 stay) ; SAFE x 0.6 stay ; the rest are fresh delays
    assert p["BLIND"] == pytest.approx(0.025)
    assert p["SAFE"] == pytest.approx(0.3)
    assert p["DELAY"] == pytest.approx(0.675)
    filt.predict(WarningLevel.takeover)
    assert filt.belief[space.index[space.fresh_brake()]] == pytest.approx(1.0)


def test_an_action_no_mode_explains_does_not_collapse_the_belief(cfg: Config,
                                                                 model: DriverModel,
                                                                 space: ModeSpace) -> None:
    """Above v0 with a slow leader close ahead, SAFE brakes hard and BLIND slows gently; a
    full acceleration is far from both. The outlier density makes it leave the belief where
    it was; without it (weight 0), the less absurd mode would take all the belief."""
    v, gap, v_lead, a_obs = 15.0, 8.0, 5.0, 1.9
    safe_mean, blind_mean = (float(model.behaviour_means(v, gap, v_lead)[int(k)])
                             for k in (Kind.SAFE, Kind.BLIND))
    sigma = cfg.driver.likelihood_sigma
    assert abs(safe_mean - blind_mean) > 5 * sigma  # the modes differ ...
    assert min(abs(a_obs - safe_mean), abs(a_obs - blind_mean)) > 10 * sigma  # ... and neither
    for weight, kept in ((cfg.estimator.outlier_weight, True), (0.0, False)):
        filt = BeliefFilter(model, TransitionModel(cfg.transition, space), sigma,
                            {"blind": 0.5, "safe": 0.5}, outlier_weight=weight)
        before = filt.belief.copy()
        filt.correct(v, gap, v_lead, a_obs)
        assert np.all(np.isfinite(filt.belief)) and filt.belief.sum() == pytest.approx(1.0)
        assert np.allclose(filt.belief, before, atol=1e-6) == kept, weight
    assert filt.belief[space.index[BLIND]] > 0.999  # the collapse the outlier density prevents
    with pytest.raises(ValueError, match="finite"):
        filt.correct(11.0, np.inf, 0.0, a_obs=float("nan"))


def test_degenerate_belief_falls_back_to_the_initial_one(cfg: Config, model: DriverModel,
                                                         space: ModeSpace) -> None:
    filt = BeliefFilter(model, TransitionModel(cfg.transition, space), 0.3,
                        {"blind": 0.5, "safe": 0.5}, outlier_weight=0.0)
    filt.belief = np.zeros(len(space))
    filt.correct(11.0, np.inf, 0.0, 0.0)
    assert filt.n_fallbacks == 1
    np.testing.assert_array_equal(filt.belief, filt.initial)


def test_the_closed_loops_scalar_reward_and_likelihood_equal_the_array_ones() -> None:
    """The per-step shortcuts of the closed loop give the array formulas' values to the bit:
    ``trajectory_reward_scalar`` and the estimator's per-behaviour log-likelihood."""
    import dataclasses

    from warnsim.config import load_config
    from warnsim.driver import gaussian_loglik
    from warnsim.rewards import trajectory_reward, trajectory_reward_scalar

    cfg = load_config()
    rp = dataclasses.replace(cfg.reward, v_desire=11.0)
    rng = np.random.default_rng(3)
    for v, a in zip(rng.uniform(0, 15, 20000).tolist(), rng.uniform(-9, 2, 20000).tolist(),
                    strict=True):
        assert trajectory_reward_scalar(v, a, rp) == float(trajectory_reward(v, a, rp))
    model = DriverModel.from_config(cfg, 11.0, 0.1)
    f = BeliefFilter.from_config(cfg, model, ModeSpace(10, 15))
    for _ in range(2000):
        v, gap, v_lead, a_obs = (float(x) for x in rng.uniform([0, 1, 0, -9], [15, 40, 15, 2]))
        means = np.asarray(model.behaviour_means_scalar(v, gap, v_lead))[f.space.behaviour]
        ref = np.logaddexp(gaussian_loglik(a_obs, means, f.sigma) + f._log_keep, f._log_outlier)
        assert f.log_likelihood(v, gap, v_lead, a_obs).tobytes() == ref.tobytes()
