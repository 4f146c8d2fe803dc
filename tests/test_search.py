"""The fast searcher is provably what the paper says: it agrees with a plain reference, and
the tree's choice is the optimum over every warning sequence under its own simplification."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from reference_search import ReferenceSearch, exhaustive_unobserved
from scenes import random_scene, unobserved_belief

from warnsim.config import load_config
from warnsim.driver import DriverModel
from warnsim.modes import BLIND, ModeSpace
from warnsim.planner.delay import DelayAwareSearch
from warnsim.planner.predictors import make_predictor
from warnsim.planner.search import TreeSearch
from warnsim.transition import TransitionModel
from warnsim.warning import WarningLevel

pytestmark = pytest.mark.slow  # left out of `make test-fast`

PREDICTORS = ("oracle", "constant_velocity", "constant_acceleration")


def searchers(horizon: int, T_D_steps: int = 10, T_R_steps: int = 10,
              overrides: dict | None = None):
    cfg = load_config(None, {"reward.v_desire": 11.0, "planner.horizon": horizon,
                             **(overrides or {})})
    model = DriverModel.from_config(cfg, 11.0, 0.1)
    space = ModeSpace(T_D_steps, T_R_steps)
    tm = TransitionModel(cfg.transition, space)
    return TreeSearch(cfg, model, space, tm, 5), ReferenceSearch(cfg, model, tm, 5), space


def dangerous_scene(rng: np.random.Generator, horizon: int):
    """Short horizons see danger only when it is close: smaller gaps for them."""
    scene, sc, t = random_scene(rng, gap_max=30.0 if horizon > 5 else 12.0)
    pred = make_predictor(PREDICTORS[int(rng.integers(3))], sc).predict(scene, t, 5 * horizon,
                                                                      0.1)
    return scene, pred


def test_fast_search_equals_the_reference_on_200_random_scenes() -> None:
    rng = np.random.default_rng(2024)
    by_h = {h: searchers(h) for h in (10, 6)}
    nontrivial = 0
    for i in range(200):
        h = 10 if i % 4 else 6
        fast, ref, space = by_h[h]
        scene, pred = dangerous_scene(rng, h)
        roots = [int(r) for r in rng.choice(len(space), size=3, replace=False)]
        roots[0] = space.index[BLIND] if i % 2 else roots[0]
        q_fast, _ = fast.q_values(scene.ego_s, scene.ego_v, pred, roots, scene.ego_a)
        for row, r in zip(q_fast, roots, strict=True):
            q_ref = ref.q_values(space.modes[r], scene.ego_s, scene.ego_v, pred, scene.ego_a)
            np.testing.assert_allclose(row, q_ref, rtol=1e-9, atol=1e-9,
                                       err_msg=f"scene {i}, root {space.modes[r]}")
            nontrivial += int(np.argmax(q_ref) != 0)
    assert nontrivial >= 40, "the scenes must make warnings matter"


def test_fast_search_equals_the_reference_for_the_literature_driver() -> None:
    """IDM + CAH (the leader's acceleration: measured at the root, predicted after), the
    jerk limit from the ego's last acceleration, the sourced BRAKE: the kernel and the plain
    reference agree."""
    rng = np.random.default_rng(14)
    fast, ref, space = searchers(10, 9, 10, {"driver.preset": "literature"})
    by_paper = searchers(10, 9, 10)[0]
    assert fast.params[-3:].tolist() == [1.0, 0.99, 12.65]
    differs = 0
    for i in range(100):
        scene, pred = dangerous_scene(rng, 10)
        a0 = float(rng.uniform(-6.0, 1.5))
        roots = [space.index[BLIND], int(rng.integers(len(space)))]
        q_fast, _ = fast.q_values(scene.ego_s, scene.ego_v, pred, roots, a0)
        for row, r in zip(q_fast, roots, strict=True):
            q_ref = ref.q_values(space.modes[r], scene.ego_s, scene.ego_v, pred, a0)
            np.testing.assert_allclose(row, q_ref, rtol=1e-9, atol=1e-9,
                                       err_msg=f"scene {i}, root {space.modes[r]}")
        paper, _ = by_paper.q_values(scene.ego_s, scene.ego_v, pred, roots, a0)
        differs += int(not np.allclose(paper, q_fast))
    assert differs >= 50, "the literature driver must change the planner's values"


@pytest.mark.parametrize("horizon", [3, 4])
def test_exhaustive_search_confirms_the_trees_choice(horizon: int) -> None:
    fast, ref, space = searchers(horizon)
    rng = np.random.default_rng(horizon)
    warned = 0
    for i in range(200):
        scene, pred = dangerous_scene(rng, horizon)
        root = space.index[BLIND] if i % 3 else int(rng.integers(len(space)))
        q_tree, _ = fast.q_values(scene.ego_s, scene.ego_v, pred, [root])
        q_all = ref.exhaustive(space.modes[root], scene.ego_s, scene.ego_v, pred)
        assert int(np.argmax(q_tree[0])) == int(np.argmax(q_all)), f"scene {i}"
        np.testing.assert_allclose(q_tree[0], q_all, rtol=1e-9, atol=1e-9)
        warned += int(np.argmax(q_all) != 0)
    assert warned >= 20


@pytest.mark.parametrize(("horizon", "T_D_steps", "n"), [(3, 10, 12), (3, 7, 6), (3, 15, 6),
                                                          (4, 10, 3)])
def test_delay_aware_dynamic_program_equals_exhaustive_search(horizon, T_D_steps, n) -> None:
    fast, ref, space = searchers(horizon, T_D_steps)
    delay = DelayAwareSearch(fast)
    rng = np.random.default_rng(T_D_steps + horizon)
    for i in range(n):
        scene, pred = dangerous_scene(rng, horizon)
        worlds, just, belief, expired = unobserved_belief(rng, space)
        q_dp, mass, plans = delay.q_values(scene.ego_s, scene.ego_v, pred, belief, expired, 0.0,
                                           scene.ego_a)
        q_all = exhaustive_unobserved(ref, worlds + just, scene.ego_s, scene.ego_v, pred,
                                      a0=scene.ego_a)
        assert mass == pytest.approx(sum(p for _, p in worlds + just))
        np.testing.assert_allclose(q_dp, q_all, rtol=1e-9, atol=1e-6, err_msg=f"scene {i}")
        # each plan starts with its warning and achieves its Q (after the spine's contact,
        # -1, nothing matters: evaluated as no warning)
        assert list(plans[:, 0]) == list(range(len(q_dp)))
        seqs = [tuple(WarningLevel(max(int(w), 0)) for w in row) for row in plans]
        q_plan = exhaustive_unobserved(ref, worlds + just, scene.ego_s, scene.ego_v, pred, seqs,
                                       a0=scene.ego_a)
        np.testing.assert_allclose(q_plan, q_dp, rtol=1e-9, atol=1e-6, err_msg=f"plan {i}")


def test_collision_penalty_makes_takeover_emerge() -> None:
    """A blind driver 3 m behind a stopped car at 12 m/s: only a take-over avoids contact."""
    fast, _, space = searchers(10)
    rng = np.random.default_rng(0)
    scene, sc, _ = random_scene(rng)

    scene = dataclasses.replace(scene, ego_v=12.0, s=np.array([100.0 + 16.0, 300.0, 80.0]),
                                v=np.array([0.0, 11.0, 12.0]), y=np.full(3, -4.8),
                                vy=np.zeros(3), a=np.zeros(3))
    pred = make_predictor("constant_velocity", sc).predict(scene, 0.0, 50, 0.1)
    q, _ = fast.q_values(scene.ego_s, scene.ego_v, pred, [space.index[BLIND]])
    assert int(np.argmax(q[0])) == 4  # takeover
    assert np.all(np.isfinite(q)) and q[0, 0] < -1e11  # no warning: the collision's price


def test_rollouts_that_repeat_a_branch_give_the_same_bits_as_simulated() -> None:
    """A rollout that begins with its spine's (or an earlier sibling's) behaviours copies
    those steps (kernel.Branches.roll_parent, roll_shared): the paper's trees have such
    steps, and their Q, plans and risks are the bits of the same trees simulated in full."""
    from warnsim.planner import kernel

    fast, _, space = searchers(10)
    rng = np.random.default_rng(5)
    shared_steps = 0
    for i in range(60):
        scene, pred = dangerous_scene(rng, 10)
        roots = sorted({int(r) for r in rng.choice(len(space), size=3, replace=False)}
                       | {space.index[BLIND]})
        b = fast.batch(roots)
        shared_steps += int(b.roll_shared.sum())
        plain = b.branches._replace(roll_shared=np.zeros_like(b.roll_shared))
        args = (float(scene.ego_s), float(scene.ego_v), float(scene.ego_a))
        got = kernel.search_tree(*args, tuple(b.branches), tuple(b.outcomes),
                                 tuple(pred.arrays), fast.param_rows(len(roots)),
                                 tuple(fast.settings))
        want = kernel.search_tree(*args, tuple(plain), tuple(b.outcomes), tuple(pred.arrays),
                                  fast.param_rows(len(roots)), tuple(fast.settings))
        for g, w in zip(got, want, strict=True):
            assert g.tobytes() == w.tobytes(), f"scene {i}"
    assert shared_steps > 1000  # the trees do repeat steps


def test_the_sweep_gives_the_branch_by_branch_simulations_bits() -> None:
    """The kernel's sweep (every live branch a step at a time, the step inline, a rollout
    copying the steps it repeats) against the branch-by-branch simulation it replaced
    (``reference_tree.py``): every reward, every contact step, bit for bit, on random scenes
    with the AEB's take-over branches, repeated roots whose rows differ in their BRAKE
    deceleration (the rows a learnt braking plans, copied where they never brake) and every
    predictor."""
    from reference_tree import simulate_tree as branch_by_branch

    from warnsim.planner import kernel

    fast, _, space = searchers(10)
    rng = np.random.default_rng(17)
    for i in range(120):
        scene, pred = dangerous_scene(rng, 10)
        modes = [int(r) for r in rng.choice(len(space), size=2, replace=False)]
        roots = [modes[0], modes[0], modes[0], modes[1]]  # a mode at three decelerations
        brake = [-4.0, -6.5, -2.5, -4.0]
        b = fast.batch(roots)
        args = (float(scene.ego_s), float(scene.ego_v), float(scene.ego_a), tuple(b.branches),
                tuple(pred.arrays), fast.param_rows(len(roots), brake), tuple(fast.settings))
        for got, want in zip(kernel.simulate_tree(*args), branch_by_branch(*args), strict=True):
            assert got.tobytes() == want.tobytes(), f"scene {i}, roots {roots}"


def test_a_takeover_that_hands_back_at_once_takes_its_spines_numbers() -> None:
    """A take-over's rollout whose AEB hands back at its first step drives SAFE from its
    spine's state; where the spine is SAFE to the end (and had no contact before), the kernel
    takes the spine's rewards and contact for it instead of simulating it. Bit for bit the
    branch-by-branch simulation's: on a free road, where every take-over hands back at once
    (the path is free), and on random scenes, where some brake first and some start after
    the spine's contact, for every root whose spine ends SAFE."""
    from reference_tree import simulate_tree as branch_by_branch

    from warnsim.modes import AEB_B, SAFE_B
    from warnsim.planner import kernel

    fast, _, space = searchers(10)
    every_mode = fast.batch(list(range(len(space))))
    ends_safe = [r for r in range(len(space)) if every_mode.branches.spine_sched[r, -1] == SAFE_B]
    assert space.index[BLIND] not in ends_safe and len(ends_safe) > 3
    steps = fast.n_steps
    free = (np.full((steps + 1, 1), 1e6), np.full((steps + 1, 1), 1e6 - 5.0),
            np.full((steps + 1, 1), 10.0), np.zeros((steps + 1, 1), dtype=bool), np.zeros(1))
    rng = np.random.default_rng(23)
    fired = 0  # take-overs that take their spine's numbers on the free road, by the rule
    for i in range(80):
        roots = sorted({int(r) for r in rng.choice(ends_safe, size=3, replace=False)})
        b = fast.batch(roots)
        tree = b.branches
        for r in range(len(roots)):
            safe = tree.spine_sched[r] == SAFE_B
            safe_from = steps - int(np.argmin(safe[::-1])) if not safe.all() else 0
            for j in np.flatnonzero(tree.roll_root == r):
                k = int(tree.roll_step[j]) * fast.every
                fired += int(k >= safe_from and tree.roll_shared[j] == 0
                             and tree.spine_same[r] < 0
                             and bool((tree.roll_sched[j, :steps - k] == AEB_B).all()))
        scene, pred = dangerous_scene(rng, 10)
        for arrays, state in ((free, (0.0, 12.0, 0.0)),
                              (tuple(pred.arrays), (float(scene.ego_s), float(scene.ego_v),
                                                    float(scene.ego_a)))):
            args = (*state, tuple(b.branches), arrays, fast.param_rows(len(roots)),
                    tuple(fast.settings))
            for got, want in zip(kernel.simulate_tree(*args), branch_by_branch(*args),
                                 strict=True):
                assert got.tobytes() == want.tobytes(), f"scene {i}, roots {roots}"
    assert fired > 500  # (the free path: every take-over hands back at its first step)
