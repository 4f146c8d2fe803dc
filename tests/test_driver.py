"""Driver modes of Table I: actions, clocks, ground-truth sampling."""

from __future__ import annotations

import numpy as np
import pytest

from warnsim import dynamics
from warnsim.config import Config, build_config
from warnsim.driver import DriverModel, GroundTruthDriver, gaussian_loglik
from warnsim.modes import BLIND, SAFE, Kind, Mode, ModeSpace, brake, delay, parse_label
from warnsim.transition import TransitionModel
from warnsim.warning import WarningLevel


def test_blind_ignores_a_braking_leader_that_safe_brakes_for(model: DriverModel) -> None:
    safe, blind, brk = model.behaviour_means(11.0, 12.0, 8.0)
    assert safe < -1.5  # closing at 3 m/s on 12 m: SAFE brakes hard
    assert blind == pytest.approx(0.0, abs=1e-9)  # at v0 on what it sees as a free road
    assert brk == model.a_decelerate


def run_mode(mode: Mode, model: DriverModel, space: ModeSpace, steps: int) -> list[Kind]:
    """The behaviour acted at each step, with a leader far ahead braking (SAFE != BLIND)."""
    acted = []
    for _ in range(steps):
        acted.append(mode.behaviour)
        mode = mode.advance(space.T_R_steps)
    return acted


def test_delay_blind_to_safe_acts_blind_for_exactly_10_steps(model: DriverModel,
                                                              space: ModeSpace) -> None:
    mode = space.fresh_delay(Kind.BLIND, Kind.SAFE)
    assert mode == Mode(Kind.DELAY, 10, Kind.BLIND, Kind.SAFE)
    acted = run_mode(mode, model, space, 15)
    assert acted == [Kind.BLIND] * 10 + [Kind.SAFE] * 5


def test_delay_to_brake_then_brake_then_safe(model: DriverModel, space: ModeSpace) -> None:
    acted = run_mode(space.fresh_delay(Kind.BLIND, Kind.BRAKE), model, space, 25)
    assert acted == [Kind.BLIND] * 10 + [Kind.BRAKE] * 10 + [Kind.SAFE] * 5


def test_brake_returns_to_safe_after_10_steps(model: DriverModel, space: ModeSpace) -> None:
    mode = space.fresh_brake()
    assert mode == brake(10)
    acted = run_mode(mode, model, space, 12)
    assert acted == [Kind.BRAKE] * 10 + [Kind.SAFE] * 2


def test_zero_clocks_resolve_at_once() -> None:
    assert brake(0) == SAFE
    assert delay(Kind.BLIND, Kind.BRAKE, 0, 7) == brake(7)
    with pytest.raises(ValueError, match="not a delay"):
        delay(Kind.SAFE, Kind.SAFE, 3, 3)


def test_mode_space_is_finite_hashable_and_closed(space: ModeSpace) -> None:
    assert len(space) == 2 + 10 + 3 * 10
    assert len(set(space.modes)) == len(space)
    for i, m in enumerate(space.modes):
        assert parse_label(m.label) == m
        assert space.modes[space.advance[i]] == m.advance(space.T_R_steps)
    b = np.full(len(space), 1.0 / len(space))
    assert space.advance_belief(b).sum() == pytest.approx(1.0)


def test_actions_are_clipped_and_realisable(model: DriverModel) -> None:
    means = model.behaviour_means(np.array([11.0, 0.2]), np.array([0.5, 0.5]), 0.0)
    assert means.shape == (2, 3)
    assert means.min() >= -model.decel_max
    assert np.all(means[1] >= -0.2 / model.step_length - 1e-12)  # cannot go below 0 m/s
    fast = model.behaviour_means(0.0, np.inf, 0.0)
    assert fast[1] <= model.accel_max


def test_gaussian_likelihood_peaks_at_the_mean() -> None:
    ll = gaussian_loglik(0.0, np.array([0.0, 0.3, -0.6]), 0.3)
    assert ll[0] > ll[1] > ll[2]
    assert ll[0] == pytest.approx(-np.log(0.3 * np.sqrt(2 * np.pi)))


def drive_truth(driver: GroundTruthDriver, steps: int) -> list[float]:
    x, v, xl, vl = 0.0, 11.0, 20.0, 12.0
    out = []
    for _ in range(steps):
        a = driver.act(v, xl - x, vl)
        x, v, a_app = (float(q) for q in dynamics.step(x, v, a, 0.1))
        xl, vl, _ = (float(q) for q in dynamics.step(xl, vl, -8.0 if vl > 8.0 else 0.0, 0.1))
        driver.advance()
        out.append(a_app)
    return out


def test_ground_truth_driver_is_reproducible_from_its_generator(cfg: Config,
                                                                model: DriverModel) -> None:
    a = GroundTruthDriver.from_config(cfg, model, np.random.default_rng(7))
    b = GroundTruthDriver.from_config(cfg, model, np.random.default_rng(7))
    c = GroundTruthDriver.from_config(cfg, model, np.random.default_rng(8))
    assert drive_truth(a, 30) == drive_truth(b, 30)
    assert drive_truth(a, 30) != drive_truth(c, 30)


def test_noise_stream_is_independent_of_the_warnings(cfg: Config, model: DriverModel) -> None:
    """Common random numbers: warnings do not shift the noise a BLIND driver sees. For T_D
    (1 s) after a text a driver acts blind whether or not they noticed it, so the first 10
    actions equal an unwarned driver's, for every seed; a noticed warning shows after."""
    noticed = 0
    for seed in range(20):
        quiet = GroundTruthDriver.from_config(cfg, model, np.random.default_rng(seed))
        warned = GroundTruthDriver.from_config(cfg, model, np.random.default_rng(seed))
        quiet.warn(WarningLevel.none)
        warned.warn(WarningLevel.text)
        was_noticed = warned.mode != BLIND
        a_quiet, a_warned = drive_truth(quiet, 25), drive_truth(warned, 25)
        assert a_quiet[:10] == a_warned[:10]
        assert (a_quiet[10:] != a_warned[10:]) == was_noticed
        noticed += was_noticed
    assert 0 < noticed < 20  # both outcomes occurred (text is noticed with p = 0.4)


def test_population_draws_timings_per_driver(model: DriverModel) -> None:
    cfg = build_config({"driver": {"T_D": {"dist": "uniform", "low": 0.5, "high": 1.5}}})
    draws = [GroundTruthDriver.from_config(cfg, model, np.random.default_rng(s)).T_D
             for s in range(50)]
    assert min(draws) >= 0.5 and max(draws) <= 1.5 and len(set(draws)) == 50
    d = GroundTruthDriver.from_config(cfg, model, np.random.default_rng(0))
    assert d.space.T_D_steps == round(d.T_D / 0.1)


def test_warned_driver_samples_the_table(cfg: Config, space: ModeSpace) -> None:
    tm = TransitionModel(cfg.transition, space)
    rng = np.random.default_rng(0)
    n = 20000
    counts: dict[Mode, int] = {}
    for _ in range(n):
        m = tm.sample(BLIND, WarningLevel.voice, float(rng.random()))
        counts[m] = counts.get(m, 0) + 1
    exact = tm.distribution(BLIND, WarningLevel.voice)
    assert set(counts) == set(exact)
    for m, p in exact.items():
        assert counts[m] / n == pytest.approx(p, abs=4 * np.sqrt(p * (1 - p) / n))


def test_scalar_means_equal_the_batch_means(model: DriverModel) -> None:
    rng = np.random.default_rng(1)
    v = rng.uniform(0, 15, 300)
    gap = np.where(rng.random(300) < 0.2, np.inf, rng.uniform(-1, 60, 300))
    v_lead = rng.uniform(0, 15, 300)
    batch = model.behaviour_means(v, gap, v_lead)
    for i in range(300):
        np.testing.assert_allclose(model.behaviour_means_scalar(v[i], gap[i], v_lead[i]),
                                   batch[i], rtol=1e-12, atol=1e-12)
