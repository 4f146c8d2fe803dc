"""IDM arithmetic, no simulator: the car-following physics of SAFE and BLIND."""

from __future__ import annotations

import numpy as np
import pytest

from warnsim import dynamics
from warnsim.config import IdmParams
from warnsim.idm import idm_accel, idm_accel_scalar

P = IdmParams(v0=11.0)


def drive(v: float, gap: float, v_lead: float, seconds: float, dt: float = 0.1,
          decel_max: float = 9.0, accel_max: float = 2.0) -> tuple[float, float]:
    """Integrate an IDM follower behind a leader at constant speed; returns (gap, v)."""
    x, xl = 0.0, gap
    for _ in range(round(seconds / dt)):
        a = float(np.clip(idm_accel(v, v_lead, xl - x, P), -decel_max, accel_max))
        x, v, _ = (float(q) for q in dynamics.step(x, v, a, dt))
        xl += v_lead * dt
    return xl - x, v


def test_free_road_converges_to_v0() -> None:
    _, v = drive(v=3.0, gap=np.inf, v_lead=0.0, seconds=60.0)
    assert v == pytest.approx(P.v0, abs=0.05)
    _, v = drive(v=16.0, gap=np.inf, v_lead=0.0, seconds=60.0)
    assert v == pytest.approx(P.v0, abs=0.05)


def test_comes_to_rest_at_s0_behind_stopped_obstacle() -> None:
    gap, v = drive(v=11.0, gap=80.0, v_lead=0.0, seconds=90.0)
    assert v == pytest.approx(0.0, abs=1e-3)
    assert gap == pytest.approx(P.s0, abs=0.5)


def test_steady_following_keeps_the_equilibrium_gap() -> None:
    v = 8.0  # below v0: the equilibrium gap is s* / sqrt(1 - (v/v0)^delta)
    s_eq = (P.s0 + v * P.T) / np.sqrt(1.0 - (v / P.v0) ** P.delta)
    assert float(idm_accel(v, v, s_eq, P)) == pytest.approx(0.0, abs=1e-12)


def test_vectorised_over_a_batch_and_free_road_ignores_leader() -> None:
    v = np.array([5.0, 11.0, 11.0])
    gap = np.array([np.inf, 10.0, np.inf])
    out = idm_accel(v, np.array([0.0, 8.0, 0.0]), gap, P)
    assert out.shape == (3,)
    assert out[2] == pytest.approx(0.0, abs=1e-12)  # at v0 on a free road
    assert out[1] < -1.0  # closing on a slower leader at 10 m
    assert out[0] == pytest.approx(float(idm_accel(5.0, 99.0, np.inf, P)))


def test_contact_gives_a_finite_large_braking_demand() -> None:
    out = idm_accel(10.0, 5.0, np.array([0.0, -1.0]), P)
    assert np.all(np.isfinite(out)) and np.all(out < -100.0)


def test_scalar_path_equals_the_vectorised_one() -> None:
    rng = np.random.default_rng(0)
    for _ in range(500):
        v, v_lead = rng.uniform(0, 20, 2)
        gap = float(rng.choice([np.inf, rng.uniform(-2, 80)]))
        assert idm_accel_scalar(v, v_lead, gap, P, P.v0) == pytest.approx(
            float(idm_accel(v, v_lead, gap, P)), rel=1e-12, abs=1e-12)
