"""The compiled boundaries' interfaces: every compiled (``@njit``) function takes at most
:data:`MAX_POSITIONAL` positional parameters (a named tuple counts as one), every column
constant is derived from its array's one field list, and the behaviour codes have one
definition (:mod:`warnsim.modes`)."""

from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import pkgutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

import warnsim
from warnsim import _jit, aeb, modes
from warnsim.planner import delay_kernel, kernel, oracle_kernel
from warnsim.scenario.spec import VehicleType
from warnsim.script import ScriptState
from warnsim.sumo import segment_kernel

ROOT = Path(__file__).resolve().parents[1]
MAX_POSITIONAL = 8
OUT_OF_SCOPE: dict[str, int] = {}
"""Compiled functions allowed over the limit, with their counts: none (the IDM's scalar
forms take its numbers as one tuple, :data:`warnsim.idm.IDM_FIELDS`)."""


def _all_modules() -> list[ModuleType]:
    return [importlib.import_module(m.name)
            for m in pkgutil.walk_packages(warnsim.__path__, "warnsim.")]


def _positional(fn: Callable[..., Any]) -> float:
    """How many positional parameters ``fn`` takes (``inf`` with ``*args``)."""
    n = 0.0
    for p in inspect.signature(fn).parameters.values():
        if p.kind is p.VAR_POSITIONAL:
            return float("inf")
        if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD):
            n += 1
    return n


def test_every_compiled_function_is_registered() -> None:
    """Every numba dispatcher a ``warnsim`` module holds came through :func:`_jit.njit` (so
    that the registry the next test reads is complete), and the registry knows every kernel
    module."""
    mods = _all_modules()
    registered = {id(f) for f in _jit.COMPILED.values()}
    stray = []
    for mod in mods:
        for name, obj in vars(mod).items():
            py_func = getattr(obj, "py_func", None)
            if py_func is not None and getattr(obj, "__module__", None) == mod.__name__ \
                    and id(py_func) not in registered:
                stray.append(f"{mod.__name__}.{name}")
    assert not stray, f"compiled without warnsim._jit.njit: {stray}"
    owners = {k.rsplit(".", 1)[0] for k in _jit.COMPILED}
    assert {"warnsim.planner.kernel", "warnsim.planner.oracle_kernel",
            "warnsim.planner.delay_kernel", "warnsim.planner.causal", "warnsim.idm",
            "warnsim.aeb", "warnsim.scene", "warnsim.tracker"} <= owners


def test_no_compiled_function_takes_more_than_eight_positional_parameters() -> None:
    _all_modules()
    assert len(_jit.COMPILED) >= 30
    over = {name: _positional(fn) for name, fn in _jit.COMPILED.items()
            if _positional(fn) > MAX_POSITIONAL}
    assert over == OUT_OF_SCOPE, (
        f"over {MAX_POSITIONAL} positional parameters: "
        f"{ {k: v for k, v in over.items() if k not in OUT_OF_SCOPE} }; group the arguments "
        f"that travel together in a typing.NamedTuple")


def _check_columns(module: ModuleType, fields: tuple[str, ...], prefix: str) -> None:
    """``module`` has ``PREFIX + FIELD.upper()`` = the field's index for every field, and no
    other int constant with that prefix."""
    want = {prefix + f.upper(): i for i, f in enumerate(fields)}
    assert len(want) == len(fields), "field names must differ beyond case"
    have = {k: v for k, v in vars(module).items()
            if k.startswith(prefix) and k.isupper() and type(v) is int}
    assert have == want


@pytest.mark.parametrize(("module", "fields", "prefix"), [
    (oracle_kernel, oracle_kernel.MAN_FIELDS, "M_"),
    (oracle_kernel, oracle_kernel.STATE_FIELDS, "S_"),
    (oracle_kernel, oracle_kernel.VTYPE_FIELDS, "V_"),
    (oracle_kernel, oracle_kernel.TYPES, ""),
    (kernel, kernel.PARAM_FIELDS, "P_"),
    (segment_kernel, segment_kernel.ROW_FIELDS, "R_"),
], ids=["manoeuvre", "runner_state", "vehicle_type", "manoeuvre_type", "spine_params",
        "segment_rows"])
def test_column_constants_match_their_field_list(module: ModuleType, fields: tuple[str, ...],
                                                 prefix: str) -> None:
    if prefix:
        _check_columns(module, fields, prefix)
    else:  # the manoeuvre types' codes: their names upper-cased
        assert [getattr(module, f.upper()) for f in fields] == list(range(len(fields)))


def test_field_lists_match_what_fills_the_arrays() -> None:
    """The field lists name what the arrays are built from: the script runner's state, the
    vehicle type's IDM fields, the AEB's vector, the triggers' codes."""
    state_fields = tuple(f.name for f in dataclasses.fields(ScriptState))
    assert state_fields == oracle_kernel.STATE_FIELDS
    vt_fields = {f.name for f in dataclasses.fields(VehicleType)}
    assert set(oracle_kernel.VTYPE_FIELDS[:oracle_kernel.V_DESIRED_SPEED]) <= vt_fields
    vt = VehicleType()
    row = oracle_kernel.vtype_row(vt, 13.0)
    assert row[oracle_kernel.V_TAU] == vt.tau and row[oracle_kernel.V_MIN_GAP] == vt.min_gap
    assert row[oracle_kernel.V_DESIRED_SPEED] == 13.0 and row[oracle_kernel.V_IDM] == 1.0
    assert len(row) == len(oracle_kernel.VTYPE_FIELDS)
    aeb_fields = tuple(f"aeb_{f}" for f in aeb.AEB_PARAMS)
    assert aeb_fields == kernel.AEB_FIELDS
    assert kernel.P_AEB_RELEASE_THW - kernel.AEB_PARAMS_AT == aeb.RELEASE_THW
    n_aeb = kernel.AEB_PARAMS_END - kernel.AEB_PARAMS_AT
    assert n_aeb == len(aeb.AEB_PARAMS)
    triggers = oracle_kernel.TRIGGERS
    codes = (oracle_kernel.NO_TRIGGER, oracle_kernel.GAP_BELOW, oracle_kernel.TTC_BELOW,
             oracle_kernel.EGO_POSITION_ABOVE)
    assert codes == tuple(range(len(triggers)))
    assert triggers[oracle_kernel.TTC_BELOW] == "ttc_below"


def test_the_searchers_parameter_row_is_in_param_fields_order() -> None:
    from warnsim.config import load_config
    from warnsim.driver import DriverModel
    from warnsim.planner.search import TreeSearch
    from warnsim.transition import TransitionModel

    cfg = load_config(None, {"reward.v_desire": 11.0, "driver.a_decelerate": -4.5})
    model = DriverModel.from_config(cfg, 11.0, 0.1)
    space = modes.ModeSpace(10, 10)
    search = TreeSearch(cfg, model, space, TransitionModel(cfg.transition, space), 5)
    p = search.params
    assert p.shape == (len(kernel.PARAM_FIELDS),)
    assert p[kernel.P_A_DECELERATE] == model.a_decelerate == -4.5
    assert p[kernel.P_DT] == 0.1 and p[kernel.P_V_DESIRE] == 11.0
    assert p[kernel.P_T] == model.idm.T and p[kernel.P_DELTA] == model.idm.delta
    assert tuple(p[kernel.P_CAH:]) == model.vector
    rows = search.param_rows(2, [-3.0, -6.0])
    assert rows[:, kernel.P_A_DECELERATE].tolist() == [-3.0, -6.0]


def test_behaviour_codes_have_one_definition() -> None:
    """``SAFE_B``/``BLIND_B``/``BRAKE_B``/``AEB_B`` are assigned in :mod:`warnsim.modes`
    only; the kernels use those objects, and the mode space's behaviour indices are them."""
    codes = {"SAFE_B", "BLIND_B", "BRAKE_B", "AEB_B"}
    where = []
    for path in (ROOT / "warnsim").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            targets = node.targets if isinstance(node, ast.Assign) else \
                [node.target] if isinstance(node, ast.AnnAssign) else []
            names = {n.id for t in targets for n in ast.walk(t) if isinstance(n, ast.Name)}
            if names & codes:
                where.append(path.relative_to(ROOT).as_posix())
    assert sorted(set(where)) == ["warnsim/modes.py"]
    behaviours = (modes.SAFE_B, modes.BLIND_B, modes.BRAKE_B)
    assert behaviours == tuple(modes.BEHAVIOURS.index(k) for k in (
        modes.Kind.SAFE, modes.Kind.BLIND, modes.Kind.BRAKE))
    assert modes.AEB_B not in (modes.SAFE_B, modes.BLIND_B, modes.BRAKE_B)
    assert kernel.SAFE_B is modes.SAFE_B and kernel.AEB_B is modes.AEB_B
    space = modes.ModeSpace(3, 2)
    assert space.behaviour[space.index[modes.BLIND]] == modes.BLIND_B
    assert space.behaviour[space.index[space.fresh_brake()]] == modes.BRAKE_B


def test_named_tuples_document_every_field() -> None:
    """Each named tuple a kernel takes says what every field holds."""
    tuples = [kernel.Predicted, kernel.Branches, kernel.Outcomes, kernel.SearchSettings,
              oracle_kernel.Candidates, oracle_kernel.Scripts, oracle_kernel.Road,
              oracle_kernel.Trajectories, oracle_kernel.Step, delay_kernel.DelayModel,
              delay_kernel.SpineValues, delay_kernel.Packets, delay_kernel.Unobserved,
              delay_kernel.Credit, segment_kernel.World, segment_kernel.Driver,
              segment_kernel.Filter, segment_kernel.ScriptSet, segment_kernel.Carry,
              segment_kernel.Episode]
    for nt in tuples:
        assert nt.__doc__ and not nt.__doc__.startswith(nt.__name__ + "(")
        src = inspect.getsource(nt)
        tree = ast.parse(src).body[0]
        assert isinstance(tree, ast.ClassDef)
        body = tree.body
        for i, node in enumerate(body):
            if isinstance(node, ast.AnnAssign):
                doc = body[i + 1] if i + 1 < len(body) else None
                assert isinstance(doc, ast.Expr) and isinstance(doc.value, ast.Constant), \
                    f"{nt.__name__}.{node.target.id} has no docstring"  # type: ignore[union-attr]


SIGNATURES = """
import json
from warnsim import bench
from warnsim.methods import make_method
from warnsim.planner import causal, delay, kernel, oracle_kernel

for overrides in (None, bench.LEARNED_SETTINGS, {}):
    obs, belief, ctx, scenes = bench.planner_scene(overrides=overrides)
    for name in ("mdp", "pomdp", "pomdp_delay"):
        method = make_method(name)
        method.reset(ctx)
        for scene in scenes:
            method.observe(scene)
        for _ in range(3):
            method.decide(obs, belief)
print(json.dumps({f"{m.__name__}.{f}": len(getattr(m, f).signatures) for m, f in (
    (kernel, "search_tree"), (kernel, "simulate_tree"), (kernel, "rollout_returns"),
    (delay, "delay_dp"), (delay, "sequence_value"), (oracle_kernel, "oracle_trajectories"),
    (causal, "_integrate"))}))
"""


@pytest.mark.slow
@pytest.mark.skipif(not _jit.JIT_ENABLED, reason="numba is off")
def test_each_kernel_compiles_once_over_every_planner() -> None:
    """The named tuples are homogeneous: the paper's settings, the learned driver with the risk
    bound and the defaults (the causal predictor, production sensors) -- every searcher --
    call each top-level kernel with one signature (a field of another type would compile the
    kernel again). In a process of its own: other tests call kernels with arrays of their
    own."""
    import json

    out = subprocess.run([sys.executable, "-c", SIGNATURES], capture_output=True, text=True,
                         cwd=ROOT, check=True)
    counts = json.loads(out.stdout.strip().splitlines()[-1])
    assert counts == dict.fromkeys(counts, 1)
