"""Risk-bounded decisions (``planner.max_collision_risk``): the searchers' collision
probability of each warning -- issued now, with the best warnings but no take-over after it
-- is what a brute-force count over the joint belief (the driver's mode and BRAKE
deceleration) and the predicted worlds gives, with the plain reference's own physics; the
chosen warning's stays at or below the bound, or the searcher takes over."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from reference_search import ReferenceSearch, exhaustive_unobserved
from scenes import random_scene, unobserved_belief

from warnsim.config import DEFAULT_MAX_COLLISION_RISK, load_config
from warnsim.driver import DriverModel
from warnsim.estimator import BeliefFilter
from warnsim.methods import make_method
from warnsim.methods.base import EpisodeContext, Observation
from warnsim.methods.planners import choose
from warnsim.modes import BLIND, SAFE, Kind, Mode, ModeSpace, brake
from warnsim.planner.delay import DelayAwareSearch
from warnsim.planner.predictors import make_predictor
from warnsim.planner.search import TreeSearch
from warnsim.transition import TransitionModel
from warnsim.warning import WARNINGS, WarningLevel

pytestmark = pytest.mark.slow  # left out of `make test-fast`

RISK_ONLY = {"reward.w_v": 0.0, "reward.w_acc": 0.0, "planner.collision_penalty": 1.0,
             "planner.discount": 1.0, "planner.takeover_cost": 0.0,
             **{f"reward.warning_cost.{w}": 0.0 for w in WARNINGS}}
"""A reference searcher whose value of a plan is minus its collision probability: no
rewards, no costs, a collision worth 1, no discount."""


def _models(horizon: int, overrides: dict | None = None, T_D_steps: int = 10):
    base = {"reward.v_desire": 11.0, "planner.horizon": horizon, **(overrides or {})}
    cfg = load_config(None, base)
    risk_cfg = load_config(None, {**base, **RISK_ONLY})
    model = DriverModel.from_config(cfg, 11.0, 0.1)
    space = ModeSpace(T_D_steps, 10)
    tm = TransitionModel(cfg.transition, space)
    return cfg, risk_cfg, model, space, tm


def _reference(risk_cfg, model: DriverModel, tm: TransitionModel, a_dec: float
               ) -> ReferenceSearch:
    return ReferenceSearch(risk_cfg, dataclasses.replace(model, a_decelerate=a_dec), tm, 5)


def sequence_risks(ref: ReferenceSearch, root: Mode, scene, pred, plan) -> np.ndarray:
    """P(collision within the horizon) of one root mode under each first warning ``w``
    followed by ``plan[1:]`` on its spine (branch-offs warn no more), from the reference's
    own tree."""
    _, contact, modes, rollouts = ref.tree(root, scene.ego_s, scene.ego_v, pred,
                                           scene.ego_a)
    out = np.zeros(len(WARNINGS))
    for w0 in range(len(WARNINGS)):
        reach, value = 1.0, 0.0
        for t, w in enumerate([w0, *plan[1:]]):
            if not ref.alive(contact, t):
                break
            dist = ref.dist(modes[t], WarningLevel(w))
            stay = dist.get(modes[t], 0.0)
            hit = -1.0 if contact is not None and contact // ref.every == t else 0.0
            value += reach * (stay * hit + sum(p * rollouts[(t, o)] for o, p in dist.items()
                                               if o != modes[t]))
            reach *= stay
        out[w0] = -value
    return out


def test_tree_risk_equals_a_brute_force_count_per_root_and_deceleration() -> None:
    cfg, risk_cfg, model, space, tm = _models(10)
    fast = TreeSearch(cfg, model, space, tm, 5)
    rng = np.random.default_rng(23)
    risky = 0
    for i in range(80):
        scene, sc, t = random_scene(rng, gap_max=30.0)
        pred = make_predictor("oracle", sc).predict(scene, t, 50, 0.1)
        roots = [space.index[BLIND], space.index[SAFE],
                 int(rng.integers(len(space)))]
        decels = [-float(d) for d in rng.uniform(2.0, 9.0, size=len(roots))]
        _, _, risk, seq = fast.evaluate(scene.ego_s, scene.ego_v, pred, roots, scene.ego_a,
                                        decels)
        assert not np.any(seq[:, 1:] == WarningLevel.takeover)
        for r, (root, a_dec) in enumerate(zip(roots, decels, strict=True)):
            ref = _reference(risk_cfg, model, tm, a_dec)
            want = sequence_risks(ref, space.modes[root], scene, pred, seq[r])
            np.testing.assert_allclose(risk[r], want, rtol=0.0, atol=1e-12,
                                       err_msg=f"scene {i}, row {r}")
            risky += int(np.any((want > 0.0) & (want < 1.0)))
    assert risky >= 5, "the scenes must carry collision probabilities strictly in (0, 1)"


def test_delay_aware_risk_equals_a_brute_force_count() -> None:
    cfg, risk_cfg, model, space, tm = _models(3, T_D_steps=10)
    fast = TreeSearch(cfg, model, space, tm, 5)
    delay = DelayAwareSearch(fast)
    rng = np.random.default_rng(5)
    risky = 0
    for i in range(12):
        scene, sc, t = random_scene(rng, gap_max=12.0)
        pred = make_predictor("oracle", sc).predict(scene, t, 15, 0.1)
        worlds, just, belief, expired = unobserved_belief(rng, space)
        a_dec = -float(rng.uniform(2.0, 9.0))
        _, mass, _, risk, plans = delay.evaluate(scene.ego_s, scene.ego_v, pred, belief, expired,
                                              0.0, scene.ego_a, fast.param_rows(1, [a_dec]))
        ref = _reference(risk_cfg, model, tm, a_dec)
        assert not np.any(plans[:, 1:] == WarningLevel.takeover)
        seqs = [tuple(WarningLevel(max(int(w), 0)) for w in row) for row in plans]
        want = -exhaustive_unobserved(ref, worlds + just, scene.ego_s, scene.ego_v, pred, seqs,
                                      a0=scene.ego_a)
        np.testing.assert_allclose(risk, want, rtol=1e-9, atol=1e-12, err_msg=f"scene {i}")
        risky += int(np.any((want > 0.0) & (want < mass - 1e-12)))
    assert risky >= 3


def _pomdp(name: str, overrides: dict):
    cfg = load_config(None, {"reward.v_desire": 11.0, "driver.preset": "literature",
                             "sensors.preset": "ideal", "planner.predictor": "oracle",
                             **overrides})
    model = DriverModel.from_config(cfg, 11.0, 0.1)
    return cfg, model


@pytest.mark.parametrize("name", ["pomdp", "mdp"])
def test_decisions_respect_the_bound_over_the_joint_belief(name: str) -> None:
    """On random scenes and random joint beliefs over (mode, deceleration point), the
    method's risk per warning is the brute-force count, and its choice is the best Q among
    the warnings within the bound, or a take-over when none is."""
    bound = 0.05
    # a collision priced low enough that the cost-only choice often carries more risk
    cfg, model = _pomdp(name, {"planner.max_collision_risk": bound,
                               "planner.collision_penalty": 1000.0})
    risk_cfg = load_config(None, {**{"reward.v_desire": 11.0, "driver.preset": "literature"},
                                  **RISK_ONLY})
    rng = np.random.default_rng(77)
    seen = {"bound": 0, "takeover": 0, "free": 0}
    for i in range(30):
        scene, sc, t = random_scene(rng, gap_max=30.0)
        method = make_method(name)
        method.reset(EpisodeContext(cfg, sc, model, 0.1, 5))
        space = method.space
        filt = BeliefFilter.from_config(cfg, model, space)
        assert filt.learns_driver and len(filt.brake_grid) == 7
        joint = np.zeros_like(filt.joint)
        modes = [space.index[BLIND], space.index[SAFE], int(rng.integers(len(space)))]
        for m in modes:
            joint[:, m] += rng.dirichlet(np.ones(joint.shape[0])) * rng.uniform(0.2, 1.0)
        filt._set_joint(joint / joint.sum())
        li, gap, v_lead = scene.leader()
        obs = Observation(t, scene, li, gap, v_lead, 1.0, None)
        chosen = method.decide(obs, filt)
        log = method.last_decision()
        q = np.array([log[f"q_{w}"] for w in WARNINGS])
        risk = np.array([log[f"risk_{w}"] for w in WARNINGS])
        # the brute force: every (mode, deceleration) row the method plans for, each world
        roots, root_w = method.roots(obs, filt)
        keep = method._decel_points(filt)
        want = np.zeros(len(WARNINGS))
        for wt, pred in method.worlds(obs):
            num, den = np.zeros(len(WARNINGS)), 0.0
            for r, rw in zip(roots, root_w, strict=True):
                for k in keep:
                    p = rw * filt.joint[k, r] / filt.belief[r]
                    a_dec = float(filt.brake_grid[k])
                    *_, seq = method.search.evaluate(scene.ego_s, scene.ego_v, pred, [r],
                                                     scene.ego_a, [a_dec])
                    ref = _reference(risk_cfg, model, method.search.transition, a_dec)
                    num += p * sequence_risks(ref, space.modes[r], scene, pred, seq[0])
                    den += p
            want += wt * num / den
        np.testing.assert_allclose(risk, want, rtol=1e-9, atol=1e-12, err_msg=f"scene {i}")
        allowed = risk <= bound
        if allowed.any():
            assert risk[chosen] <= bound
            assert q[chosen] == max(q[allowed])
            seen["bound" if int(np.argmax(q)) != chosen else "free"] += 1
        else:
            assert chosen is WarningLevel.takeover
            seen["takeover"] += 1
        assert log["bound_binding"] == int(chosen != int(np.argmax(q)))
    assert seen["bound"] >= 1 and seen["free"] >= 1, seen


def test_the_decision_rule() -> None:
    q = np.array([-1.0, -2.0, -3.0, -4.0, -5.0])
    assert choose(q, np.ones(5), None) is WarningLevel.none  # cost-only: the best Q
    assert choose(q, np.array([0.2, 0.1, 0.0, 0.0, 0.0]), 0.05) is WarningLevel.voice
    assert choose(q, np.array([0.2, 0.1, 0.09, 0.08, 0.07]), 0.05) is WarningLevel.takeover
    # at the bound is within it; of equal Q the less severe warning
    assert choose(np.array([0.0, 1.0, 1.0, 0.0, 0.0]), np.array([1.0, 0.05, 0.0, 0.0, 0.0]),
                  0.05) is WarningLevel.text


def test_the_default_bound_is_the_papers_cost_ratio() -> None:
    cfg = load_config(None, {})
    assert cfg.planner.max_collision_risk == DEFAULT_MAX_COLLISION_RISK
    ratio = -cfg.reward.warning_cost.takeover / cfg.planner.collision_penalty
    assert pytest.approx(ratio) == DEFAULT_MAX_COLLISION_RISK


def test_rows_of_one_mode_share_only_what_never_brakes() -> None:
    """A root mode planned once per deceleration: its later rows copy the trajectories that
    never brake from the first (search.TreeSearch._same), and every row comes out exactly as
    when searched alone."""
    cfg, _, model, space, tm = _models(10)
    fast = TreeSearch(cfg, model, space, tm, 5)
    rng = np.random.default_rng(8)
    shared = 0
    for _ in range(20):
        scene, sc, t = random_scene(rng, gap_max=25.0)
        pred = make_predictor("oracle", sc).predict(scene, t, 50, 0.1)
        modes = [space.index[BLIND]] * 3 + [space.index[SAFE]] * 2 + [space.index[brake(4)]] * 2
        decels = [-float(d) for d in rng.uniform(2.0, 9.0, size=len(modes))]
        together = fast.evaluate(scene.ego_s, scene.ego_v, pred, modes, scene.ego_a, decels)
        for r, (m, a_dec) in enumerate(zip(modes, decels, strict=True)):
            alone = fast.evaluate(scene.ego_s, scene.ego_v, pred, [m], scene.ego_a, [a_dec])
            for x, y in zip(together, alone, strict=True):
                assert np.array_equal(x[r], y[0])
        b = fast.batch(modes)
        shared += int((b.roll_same >= 0).sum())
        assert b.spine_same.tolist()[:3] == [-1, 0, 0]  # BLIND's spine never brakes
        assert b.spine_same.tolist()[5:] == [-1, -1]  # BRAKE's always does
    assert shared > 0


def test_pomdp_delay_risk_over_the_joint_belief_is_the_brute_force_count() -> None:
    """pomdp_delay with a belief over 7 deceleration points: per point, the observed modes
    through the reference's tree and the unobserved ones through the exhaustive delay-aware
    search, with that point's deceleration and the floor scaled by its share; the logged risk
    is their mass-weighted sum, averaged over the worlds."""
    bound = 0.05
    over = {"planner.max_collision_risk": bound, "planner.collision_penalty": 1000.0,
            "planner.horizon": 3}
    cfg, model = _pomdp("pomdp_delay", over)
    risk_cfg = load_config(None, {"reward.v_desire": 11.0, "driver.preset": "literature",
                                  "planner.horizon": 3, **RISK_ONLY})
    floor = cfg.planner.belief_floor
    rng = np.random.default_rng(31)
    risky = 0
    for i in range(8):
        scene, sc, t = random_scene(rng, gap_max=12.0)
        method = make_method("pomdp_delay")
        method.reset(EpisodeContext(cfg, sc, model, 0.1, 5))
        space = method.space
        filt = BeliefFilter.from_config(cfg, model, space)
        joint = np.zeros_like(filt.joint)
        c = int(rng.integers(1, space.T_D_steps + 1))
        for m in (BLIND, SAFE, Mode(Kind.DELAY, c, Kind.BLIND, Kind.SAFE)):
            joint[:, space.index[m]] += rng.dirichlet(np.ones(7)) * rng.uniform(0.2, 1.0)
        filt._set_joint(joint / joint.sum())
        li, gap, v_lead = scene.leader()
        obs = Observation(t, scene, li, gap, v_lead, 1.0, None)
        method.decide(obs, filt)
        risk = np.array([method.last_decision()[f"risk_{w}"] for w in WARNINGS])
        u_mask = method.delay.u_mask
        want = np.zeros(len(WARNINGS))
        for wt, pred in method.worlds(obs):
            num, den = np.zeros(len(WARNINGS)), 0.0
            for k in method._decel_points(filt):
                b, a_dec = filt.joint[k], float(filt.brake_grid[k])
                floor_k = floor * filt.decel_weights[k]
                ref = _reference(risk_cfg, model, method.search.transition, a_dec)
                for r in np.flatnonzero(~u_mask & (b >= floor_k)):
                    *_, seq = method.search.evaluate(scene.ego_s, scene.ego_v, pred, [int(r)],
                                                     scene.ego_a, [a_dec])
                    num += b[r] * sequence_risks(ref, space.modes[r], scene, pred, seq[0])
                    den += b[r]
                unobserved = [(space.modes[j], float(b[j]))
                              for j in np.flatnonzero(u_mask & (b >= floor_k))]
                *_, plans = method.delay.evaluate(
                    scene.ego_s, scene.ego_v, pred, b, np.zeros_like(b), floor_k, scene.ego_a,
                    method.search.param_rows(1, [a_dec]))
                seqs = [tuple(WarningLevel(max(int(w), 0)) for w in row) for row in plans]
                if unobserved:
                    num += -exhaustive_unobserved(ref, unobserved, scene.ego_s, scene.ego_v,
                                                  pred, seqs, a0=scene.ego_a)
                    den += sum(p for _, p in unobserved)
            want += wt * num / den
        np.testing.assert_allclose(risk, want, rtol=1e-9, atol=1e-12, err_msg=f"scene {i}")
        risky += int(np.any((want > 1e-9) & (want < 1.0 - 1e-9)))
    assert risky >= 2
