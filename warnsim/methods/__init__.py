"""Warning methods by name. ``make_method`` is the one way the CLI and sweeps build them.

A method is named in three ways (``--method`` and an experiment's ``methods`` alike):

- a built-in name (:data:`METHODS`);
- ``package.module:ClassName`` (an importable module) or ``path/to/file.py:ClassName`` (a
  file, relative to the working directory for ``warnsim run``, to the experiment file in
  an experiment): a :class:`WarningMethod` subclass with its own ``name``;
- the name of an entry point of the group ``warnsim.methods`` (an installed package
  declares ``[project.entry-points."warnsim.methods"] headway = "pkg.mod:Class"``).

The method's ``name`` attribute is what ``episodes.csv`` and the reports show; a plug-in may
not take a built-in's name, and two methods of one experiment may not share one.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import inspect
import re
import sys
from collections.abc import Callable
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

from warnsim.methods.base import EpisodeContext, Observation, WarningMethod
from warnsim.methods.baselines import RuleReissue, RuleWarning, TtcReissue, TtcWarning
from warnsim.methods.planners import (
    ApproximatePOMDP,
    DelayAwarePOMDP,
    EstimatedStateMDP,
    TrueStateMDP,
)
from warnsim.methods.simple import NoWarning, Schedule

Factory = Callable[..., WarningMethod]

METHODS: dict[str, Factory] = {
    "none": lambda **_: NoWarning(),
    "schedule": lambda schedule="", **_: Schedule(
        Schedule.parse(schedule) if isinstance(schedule, str) else list(schedule)),
    "mdp": lambda **_: EstimatedStateMDP(),
    "pomdp": lambda **_: ApproximatePOMDP(),
    "mdp_true": lambda **_: TrueStateMDP(),
    "pomdp_delay": lambda **_: DelayAwarePOMDP(),
    "ttc": lambda **_: TtcWarning(),
    "rule": lambda **_: RuleWarning(),
    "ttc_reissue": lambda **_: TtcReissue(),
    "rule_reissue": lambda **_: RuleReissue(),
}

ENTRY_POINT_GROUP = "warnsim.methods"
NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_.-]*$")
"""What a plug-in's ``name`` may be (it names CSV rows and ``configs/NAME.yaml``)."""


class UnknownMethodError(ValueError):
    """A method that cannot be found or built; the message says what is allowed."""


def plugin_names() -> list[str]:
    """The names of the installed entry points of :data:`ENTRY_POINT_GROUP`."""
    return sorted({ep.name for ep in entry_points(group=ENTRY_POINT_GROUP)})


def available() -> str:
    """The names a method may have, for error messages."""
    plugins = [n for n in plugin_names() if n not in METHODS]
    return (", ".join([*METHODS, *plugins])
            + ", or package.module:ClassName, or path/to/file.py:ClassName")


def _check_class(obj: Any, spec: str) -> type[WarningMethod]:
    if not (inspect.isclass(obj) and issubclass(obj, WarningMethod)):
        raise UnknownMethodError(f"{spec!r} is {type(obj).__name__} {obj!r}, not a subclass "
                                 "of warnsim.methods.WarningMethod")
    if inspect.isabstract(obj):
        raise UnknownMethodError(f"{spec!r}: class {obj.__name__} does not implement "
                                 f"{', '.join(sorted(obj.__abstractmethods__))}")
    name = getattr(obj, "name", None)
    if not isinstance(name, str) or not NAME_RE.match(name):
        raise UnknownMethodError(f"{spec!r}: class {obj.__name__} must set name = '...' (a "
                                 "letter, then letters, digits, '_', '.' or '-'; it names the "
                                 f"rows of episodes.csv), got {name!r}")
    if name in METHODS:
        raise UnknownMethodError(f"{spec!r}: name {name!r} is a built-in method's; choose "
                                 "another")
    return obj


def _load_module(target: str, base: Path | None, spec: str) -> Any:
    if target.endswith(".py"):
        path = Path(target)
        if not path.is_absolute():
            path = (base or Path.cwd()) / path
        path = path.resolve()
        if not path.is_file():
            raise UnknownMethodError(f"{spec!r}: file {path} not found")
        mod_name = "warnsim_plugin_" + hashlib.sha1(str(path).encode()).hexdigest()[:12]
        if mod_name in sys.modules:
            return sys.modules[mod_name]
        loader_spec = importlib.util.spec_from_file_location(mod_name, path)
        if loader_spec is None or loader_spec.loader is None:
            raise UnknownMethodError(f"{spec!r}: cannot load {path} as Python")
        module = importlib.util.module_from_spec(loader_spec)
        sys.modules[mod_name] = module
        try:
            loader_spec.loader.exec_module(module)
        except Exception as exc:
            del sys.modules[mod_name]
            raise UnknownMethodError(f"{spec!r}: importing {path} failed: "
                                     f"{type(exc).__name__}: {exc}") from None
        return module
    try:
        return importlib.import_module(target)
    except Exception as exc:
        raise UnknownMethodError(f"{spec!r}: cannot import module {target!r} "
                                 f"({type(exc).__name__}: {exc})") from None


def resolve(spec: str, base: Path | None = None) -> Factory:
    """The factory of method ``spec`` (see the module doc); ``base`` is the directory a
    relative ``file.py`` is read from. Unknown: :class:`UnknownMethodError`."""
    if not isinstance(spec, str) or not spec:
        raise UnknownMethodError(f"a method is named by a string, got {spec!r}; available: "
                                 f"{available()}")
    if spec in METHODS:
        return METHODS[spec]
    if ":" in spec:
        target, _, attr = spec.rpartition(":")
        if not target or not attr:
            raise UnknownMethodError(f"{spec!r}: give module:ClassName or file.py:ClassName")
        module = _load_module(target, base, spec)
        if not hasattr(module, attr):
            raise UnknownMethodError(f"{spec!r}: {target} has no attribute {attr!r}")
        cls = _check_class(getattr(module, attr), spec)
        return lambda **options: cls(**options)
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.name == spec:
            try:
                obj = ep.load()
            except Exception as exc:
                raise UnknownMethodError(f"entry point {spec!r} ({ep.value}) failed to load: "
                                         f"{type(exc).__name__}: {exc}") from None
            cls = _check_class(obj, f"{spec} = {ep.value}")
            return lambda **options: cls(**options)
    raise UnknownMethodError(f"unknown method {spec!r}; available: {available()}")


def method_name(spec: str, base: Path | None = None) -> str:
    """The name ``episodes.csv`` gives method ``spec`` (its class's ``name``)."""
    if spec in METHODS:
        return spec
    return str(resolve(spec, base)().name)


def make_method(spec: str, base: Path | None = None, **options: Any) -> WarningMethod:
    """A fresh method instance; an unknown name is an error listing the known ones."""
    factory = resolve(spec, base)
    try:
        return factory(**options)
    except TypeError as exc:
        raise UnknownMethodError(f"{spec!r} cannot be built with options "
                                 f"{sorted(options)}: {exc}") from None


__all__ = ["ENTRY_POINT_GROUP", "METHODS", "EpisodeContext", "Observation",
           "UnknownMethodError", "WarningMethod", "available", "make_method", "method_name",
           "plugin_names", "resolve"]
