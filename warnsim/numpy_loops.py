"""numpy's own float64 inner loops of ``log``, ``exp`` and ``matmul``, callable from a compiled
kernel, so that the kernel gets numpy's bits.

The estimator's correction runs between numpy's ``log`` and ``exp`` and ends with numpy's
``belief @ advance_matrix``. A compiled kernel cannot call those, and its own ``log`` and
``exp`` are the C library's: on a CPU with AVX-512 numpy uses its own vectorised ones, which
differ from the C library's in last bits (measured here: 50 of 100,000 logs), and numpy's
product is BLAS's ``gemv``, whose order of sums a plain loop does not reproduce (141 of 16,200
products of a mode space's advance matrix differed). Every committed result would move.

A ufunc keeps its loops in a table (``PyUFuncObject.functions``: one C function per type
signature, set to the best one for this CPU when numpy loads). :func:`loop_of` reads the
float64 entry and :data:`LOOPS` holds the three; :func:`unary` and :func:`vecmat` call them
from a kernel with the arguments numpy's ufunc machinery gives them for one contiguous array
(one call over the whole length), so that the results are numpy's, bit for bit
(``tests/test_numpy_loops.py`` holds them to ``np.log``, ``np.exp`` and ``@`` on random
arrays, zeros and every mode space's matrix). :func:`loops` checks the three on sample
arrays before it hands them out; where the table cannot be read (another numpy's layout),
compilation is off (``WARNSIM_NO_JIT``) or a check fails, it returns ``None`` and the callers
keep calling numpy from Python (the same values, slower).

The loops do not report floating-point errors (numpy checks the CPU's flags after a loop,
and clears them before the next): a kernel's ``log 0`` is ``-inf`` without a warning, as
under ``np.errstate(divide="ignore")``.
"""

from __future__ import annotations

import contextlib
import ctypes
from collections.abc import Iterator
from typing import Any

import numpy as np

from warnsim import _jit
from warnsim._jit import njit

LOG, EXP, MATMUL = 0, 2, 4
"""Where each loop's function (and, one further, its data pointer) sits in :data:`LOOPS` and
in a kernel's work array (:func:`work_array`)."""
ARGS, DIMS, STEPS = 6, 9, 13
"""Where a loop call's argument pointers (3), dimensions (4) and strides (9) are built in a
work array."""
WORK_SIZE = 22
"""A work array's length: the loops, the call's buffers, and one slot for the caller
(:data:`SPARE`)."""
SPARE = 21

_F64 = np.dtype(np.float64).num


class _UFuncHead(ctypes.Structure):
    """The first fields of numpy's ``PyUFuncObject`` (``numpy/ufuncobject.h``, the same in
    numpy 1.x and 2.x)."""

    _fields_ = [("ob_refcnt", ctypes.c_ssize_t), ("ob_type", ctypes.c_void_p),
                ("nin", ctypes.c_int), ("nout", ctypes.c_int), ("nargs", ctypes.c_int),
                ("identity", ctypes.c_int),
                ("functions", ctypes.POINTER(ctypes.c_void_p)),
                ("data", ctypes.POINTER(ctypes.c_void_p)),
                ("ntypes", ctypes.c_int), ("reserved1", ctypes.c_int),
                ("name", ctypes.c_char_p), ("types", ctypes.POINTER(ctypes.c_char))]


def loop_of(ufunc: np.ufunc) -> tuple[int, int] | None:
    """``(function, data)`` addresses of ``ufunc``'s loop whose every operand is float64, or
    ``None`` when its table does not read as numpy's layout says."""
    if not isinstance(ufunc, np.ufunc):
        return None
    head = _UFuncHead.from_address(id(ufunc))
    name = ufunc.__name__.encode()
    if (head.name != name or head.nin != ufunc.nin or head.nout != ufunc.nout
            or head.nargs != ufunc.nargs or head.ntypes != ufunc.ntypes):
        return None
    for i in range(head.ntypes):
        codes = [ord(head.types[i * head.nargs + j]) for j in range(head.nargs)]
        if all(c == _F64 for c in codes):
            fn, data = head.functions[i], head.data[i] if head.data else None
            return (int(fn), int(data or 0)) if fn else None
    return None


def _checked(table: np.ndarray) -> bool:
    """Whether the loops of ``table`` (as :func:`loops` returns it), called by :func:`unary`
    and :func:`vecmat` themselves, give numpy's bits on sample arrays."""
    work = work_array(table)
    rng = np.random.default_rng(7)
    x = rng.random(37) * 40.0
    x[3] = 0.0
    with np.errstate(all="ignore"):
        for at, ufunc, arg in ((LOG, np.log, x), (EXP, np.exp, -x)):
            out = np.empty_like(arg)
            unary(at, arg, out, work)
            if out.tobytes() != ufunc(arg).tobytes():
                return False
    n = 29
    a = np.zeros((n, n))
    a[np.arange(n), rng.integers(0, n, n)] = 1.0
    a[:, 0] = 1.0
    b = rng.random(n) ** 9
    out = np.empty(n)
    vecmat(b, a, out, work)
    return out.tobytes() == (b @ a).tobytes()


_LOOPS: np.ndarray | None = None
_LOOPS_READ = False


def loops() -> np.ndarray | None:
    """The loops as an int64 array (``LOG``, ``EXP``, ``MATMUL``: each function's address,
    then its data pointer), or ``None`` where they are not to be used (see the module's
    text). Read and checked once per process."""
    global _LOOPS, _LOOPS_READ
    if _LOOPS_READ:
        return _LOOPS
    _LOOPS_READ = True
    if not _jit.JIT_ENABLED:
        return None
    found = [loop_of(ufunc) for ufunc in (np.log, np.exp, np.matmul)]  # LOG, EXP, MATMUL
    if any(f is None for f in found):
        return None
    table = np.array([x for f in found if f is not None for x in f], dtype=np.int64)
    if not _checked(table):
        return None
    _LOOPS = table
    return _LOOPS


@contextlib.contextmanager
def switched_off() -> Iterator[None]:
    """Within: :func:`loops` returns ``None``, so that filters built there take numpy's calls
    from Python (``warnsim bench episode``'s reference for the one-call step)."""
    global _LOOPS
    loops()
    saved = _LOOPS
    _LOOPS = None
    try:
        yield
    finally:
        _LOOPS = saved


def work_array(table: np.ndarray) -> np.ndarray:
    """A kernel's work array: the loops of ``table`` (:func:`loops`) and room for the calls'
    buffers (one per filter: the calls write into it)."""
    work = np.zeros(WORK_SIZE, dtype=np.int64)
    work[:6] = table
    return work


def _loop_call_intrinsic() -> Any:
    """numba's intrinsic that calls a loop by its address: ``call(fn, args, dims, steps,
    data)``, five int64 (addresses), nothing returned."""
    from llvmlite import ir
    from numba.core import types
    from numba.extending import intrinsic

    @intrinsic
    def call(typingctx: Any, fn: Any, args: Any, dims: Any, steps: Any, data: Any) -> Any:
        i64 = types.int64
        sig = types.void(i64, i64, i64, i64, i64)

        def codegen(context: Any, builder: Any, signature: Any, values: Any) -> Any:
            word = ir.IntType(8).as_pointer()
            fnty = ir.FunctionType(ir.VoidType(), [word, word, word, word])
            target = builder.inttoptr(values[0], fnty.as_pointer())
            builder.call(target, [builder.inttoptr(v, word) for v in values[1:]])
            return context.get_dummy_value()

        return sig, codegen

    return call


if _jit.JIT_ENABLED:
    _loop_call = _loop_call_intrinsic()
else:  # pragma: no cover - the kernels below are not called without compilation
    def _loop_call(fn: int, args: int, dims: int, steps: int, data: int) -> None:
        raise RuntimeError("numpy's loops are called from compiled kernels only")


@njit(helper=True)
def unary(at: int, x: np.ndarray, out: np.ndarray, work: np.ndarray) -> None:
    """``out[:] = ufunc(x)`` with the loop at ``work[at]`` (:data:`LOG` or :data:`EXP`) for
    1-D float64 arrays of one length, as numpy calls it: once, over the whole length."""
    base = work.ctypes.data
    work[ARGS] = x.ctypes.data
    work[ARGS + 1] = out.ctypes.data
    work[DIMS] = x.shape[0]
    work[STEPS] = x.strides[0]
    work[STEPS + 1] = out.strides[0]
    _loop_call(work[at], base + 8 * ARGS, base + 8 * DIMS, base + 8 * STEPS, work[at + 1])


@njit(helper=True)
def vecmat(x: np.ndarray, a: np.ndarray, out: np.ndarray, work: np.ndarray) -> None:
    """``out[:] = x @ a`` (``x`` of length n, ``a`` (n, p)) with numpy's matmul loop, the
    dimensions and strides numpy gives it for a vector times a matrix."""
    base = work.ctypes.data
    work[ARGS] = x.ctypes.data
    work[ARGS + 1] = a.ctypes.data
    work[ARGS + 2] = out.ctypes.data
    work[DIMS] = 1
    work[DIMS + 1] = 1
    work[DIMS + 2] = a.shape[0]
    work[DIMS + 3] = a.shape[1]
    for j in range(4):  # the outer loop's strides (one pass) and the vector's missing row
        work[STEPS + j] = 0
    work[STEPS + 4] = x.strides[0]
    work[STEPS + 5] = a.strides[0]
    work[STEPS + 6] = a.strides[1]
    work[STEPS + 7] = 0
    work[STEPS + 8] = out.strides[0]
    _loop_call(work[MATMUL], base + 8 * ARGS, base + 8 * DIMS, base + 8 * STEPS,
               work[MATMUL + 1])
