"""numpy's own loops called from compiled kernels (:mod:`warnsim.numpy_loops`): ``log``,
``exp`` and the vector-matrix product give numpy's bits, on random arrays, zeros, infinities,
NaN, strided views and every mode space's advance matrix; where they cannot be used the
callers are told so."""

from __future__ import annotations

import numpy as np
import pytest

from warnsim import _jit, numpy_loops
from warnsim.modes import ModeSpace

needs_loops = pytest.mark.skipif(numpy_loops.loops() is None,
                                 reason="numpy's loops are not available here")


def _work() -> np.ndarray:
    table = numpy_loops.loops()
    assert table is not None
    return numpy_loops.work_array(table)


def test_the_loops_are_there_where_numba_compiles() -> None:
    """On this project's own set-up (numba installed, compilation on) the loops are read:
    the fast estimator step is not silently lost."""
    if _jit.JIT_ENABLED:
        assert numpy_loops.loops() is not None


@needs_loops
@pytest.mark.parametrize(("at", "ufunc"), [(numpy_loops.LOG, np.log),
                                           (numpy_loops.EXP, np.exp)], ids=["log", "exp"])
def test_unary_is_numpys_ufunc_bit_for_bit(at: int, ufunc: np.ufunc) -> None:
    rng = np.random.default_rng(11)
    work = _work()
    for trial in range(3000):
        n = int(rng.integers(1, 140))
        if ufunc is np.log:
            x = rng.random(n) * 10.0 ** rng.uniform(-300, 3)
        else:
            x = rng.normal(0.0, 10.0 ** rng.uniform(-3, 2.9), n)
        if trial % 5 == 0:
            x[rng.integers(0, n, 3)] = rng.choice([0.0, -0.0, np.inf, -np.inf, np.nan, -1.0])
        out = np.empty(n)
        numpy_loops.unary(at, x, out, work)
        with np.errstate(all="ignore"):
            assert out.tobytes() == ufunc(x).tobytes(), (trial, x)
    x = rng.random(50)[::3]  # a strided view
    out = np.empty(len(x))
    numpy_loops.unary(at, x, out, work)
    assert out.tobytes() == ufunc(x).tobytes()


@needs_loops
def test_vecmat_is_numpys_product_on_every_advance_matrix() -> None:
    """The filter's ``w @ advance_matrix``: SAFE's column sums three modes, in BLAS's order
    (a plain loop's order differs in last bits)."""
    rng = np.random.default_rng(12)
    work = _work()
    for td in range(0, 31, 2):
        for tr in range(0, 21, 3):
            space = ModeSpace(td, tr)
            a = space.advance_matrix
            for _ in range(40):
                b = rng.random(len(space)) ** rng.uniform(1, 40)
                b /= b.sum()
                out = np.empty(len(space))
                numpy_loops.vecmat(b, a, out, work)
                assert out.tobytes() == (b @ a).tobytes(), (td, tr)


@needs_loops
def test_vecmat_is_numpys_product_on_random_matrices() -> None:
    rng = np.random.default_rng(13)
    work = _work()
    for _ in range(500):
        n, p = (int(v) for v in rng.integers(1, 90, 2))
        x, a = rng.normal(size=n), rng.normal(size=(n, p))
        out = np.empty(p)
        numpy_loops.vecmat(x, a, out, work)
        assert out.tobytes() == (x @ a).tobytes()


def test_a_table_that_does_not_read_as_numpys_is_refused() -> None:
    assert numpy_loops.loop_of(np.vectorize(abs)) is None  # type: ignore[arg-type]
    found = numpy_loops.loop_of(np.log)
    assert found is None or found[0] != 0


def test_loops_that_fail_their_check_are_not_used(monkeypatch: pytest.MonkeyPatch) -> None:
    """A check that fails (another numpy's loops, say) leaves the callers on numpy's calls:
    the estimator's filters then take the two-call step."""
    from warnsim.config import load_config
    from warnsim.driver import DriverModel
    from warnsim.estimator import BeliefFilter

    monkeypatch.setattr(numpy_loops, "_LOOPS_READ", False)
    monkeypatch.setattr(numpy_loops, "_LOOPS", None)
    monkeypatch.setattr(numpy_loops, "_checked", lambda table: False)
    assert numpy_loops.loops() is None
    cfg = load_config(None, {"reward.v_desire": 13.0})
    model = DriverModel.from_config(cfg, 13.0, 0.1)
    belief = BeliefFilter.from_config(cfg, model, ModeSpace(10, 10))
    assert belief._work is None
    belief.observe_step(10.0, 20.0, 9.0, -0.5)
    assert np.isclose(belief.belief.sum(), 1.0)


def test_switched_off_gives_the_two_call_step_within_only() -> None:
    """What ``warnsim bench episode`` compares: filters built within take numpy's calls."""
    from warnsim.config import load_config
    from warnsim.driver import DriverModel
    from warnsim.estimator import BeliefFilter

    cfg = load_config(None, {"reward.v_desire": 13.0})
    model = DriverModel.from_config(cfg, 13.0, 0.1)
    available = numpy_loops.loops() is not None
    with numpy_loops.switched_off():
        assert numpy_loops.loops() is None
        assert BeliefFilter.from_config(cfg, model, ModeSpace(10, 10))._work is None
    assert (numpy_loops.loops() is not None) == available
    assert (BeliefFilter.from_config(cfg, model, ModeSpace(10, 10))._work is not None) \
        == available
