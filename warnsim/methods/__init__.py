"""Warning methods by name. ``make_method`` is the one way the CLI and sweeps build them.

A method is named in three ways (``--method`` and an experiment's ``methods`` alike):

- a built-in name (:data:`METHODS`);
- ``package.module:ClassName`` (an importable module) or ``path/to/file.py:ClassName`` (a
  file, relative to the working directory for ``warnsim run``, to the experiment file in
  an experiment): a :class:`WarningMethod` subclass with its own ``name``;
- the name of an entry point of the group ``warnsim.methods`` (an installed package
  declares ``[project.entry-points."warnsim.methods"] headway = "pkg.mod:Class"``).

The method's ``name`` attribute is what ``episodes.csv`` and the reports show; a plug-in may
not take a built-in's name, and two methods of one experiment may not share one. A plug-in is
built with no arguments (``ClassName()``); one whose constructor needs some is refused when it
is named, as is a module that raises or calls ``sys.exit`` while it is imported.

What a method does while it runs is held to its contract by :func:`call_hook` and
:func:`as_warning` (a :class:`MethodError` naming the method and the hook).
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import importlib.util
import inspect
import os
import re
import sys
from collections.abc import Callable, Mapping
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

import numpy as np

from warnsim.config import Config, ConfigError
from warnsim.methods.base import EpisodeContext, MethodError, Observation, WarningMethod
from warnsim.methods.baselines import RuleReissue, RuleWarning, TtcReissue, TtcWarning
from warnsim.methods.planners import (
    ApproximatePOMDP,
    DelayAwarePOMDP,
    EstimatedStateMDP,
    TrueStateMDP,
)
from warnsim.methods.simple import NoWarning, Schedule
from warnsim.scenario import Scenario
from warnsim.warning import WARNINGS, WarningLevel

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
    try:
        signature = inspect.signature(obj)
    except (TypeError, ValueError):  # pragma: no cover - a constructor Python cannot inspect
        return obj
    try:
        signature.bind()
    except TypeError:
        raise UnknownMethodError(f"{spec!r}: class {obj.__name__} cannot be built without "
                                 f"arguments: its constructor is {obj.__name__}{signature}; "
                                 "warnsim builds a plug-in as ClassName(), so give every "
                                 "parameter a default (or read it in reset(ctx))") from None
    return obj


def _import_failed(what: str, exc: BaseException) -> str:
    """What importing a plug-in did instead of defining it, for one line."""
    if isinstance(exc, SystemExit):
        return f"{what} called sys.exit({exc.code!r}) (SystemExit) while being imported"
    return f"{what} failed: {type(exc).__name__}: {' '.join(str(exc).split())}"


def _load_module(target: str, base: Path | None, spec: str) -> Any:
    if target.endswith(".py"):
        path = Path(target)
        if not path.is_absolute():
            path = (base or Path.cwd()) / path
        path = Path(os.path.realpath(path))  # a loop of links: not found, not RuntimeError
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
        except KeyboardInterrupt:
            del sys.modules[mod_name]
            raise
        except BaseException as exc:  # SystemExit too: a plug-in does not end warnsim
            del sys.modules[mod_name]
            raise UnknownMethodError(f"{spec!r}: "
                                     + _import_failed(f"importing {path}", exc)) from None
        return module
    try:
        return importlib.import_module(target)
    except KeyboardInterrupt:
        raise
    except SystemExit as exc:
        raise UnknownMethodError(f"{spec!r}: "
                                 + _import_failed(f"module {target!r}", exc)) from None
    except BaseException as exc:
        raise UnknownMethodError(f"{spec!r}: cannot import module {target!r} "
                                 f"({type(exc).__name__}: {' '.join(str(exc).split())})"
                                 ) from None


_IMPORTED: dict[type, dict[Path, str]] = {}
"""Per plug-in class, the digest of each of its files (:func:`_class_files`) when this
process first resolved it."""


def _class_files(cls: type) -> list[Path]:
    """The files defining ``cls`` and the classes it derives from, outside warnsim."""
    warnsim_root = Path(__file__).resolve().parents[1]
    files: list[Path] = []
    for klass in inspect.getmro(cls):
        if klass in WarningMethod.__mro__:  # the interface, ABC, object
            continue
        file = getattr(sys.modules.get(klass.__module__), "__file__", None)
        if not file:
            continue
        path = Path(file).resolve()
        if path.is_file() and not path.is_relative_to(warnsim_root):
            files.append(path)
    return list(dict.fromkeys(files))


def _unchanged(cls: type[WarningMethod], spec: str) -> type[WarningMethod]:
    """``cls``, if its files are as they were when this process imported it. Python does not
    import a module twice, so an edited plug-in would go on running its old code in this
    process (a sweep's later episodes, a second sweep from a notebook) while a fingerprint
    read from the disk described the new: refused instead."""
    now = {f: hashlib.sha256(f.read_bytes()).hexdigest() for f in _class_files(cls)}
    then = _IMPORTED.setdefault(cls, now)
    changed = [str(f) for f in then if now.get(f) != then[f]]
    if changed:
        raise UnknownMethodError(f"{spec!r}: {changed[0]} changed since this process imported "
                                 "it; a plug-in is not imported again, so its episodes would "
                                 "mix the old code and the new: run it in a new process")
    return cls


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
        return _unchanged(_check_class(getattr(module, attr), spec), spec)
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.name == spec:
            try:
                obj = ep.load()
            except KeyboardInterrupt:
                raise
            except BaseException as exc:
                raise UnknownMethodError(f"entry point {spec!r}: " + _import_failed(
                    f"loading {ep.value}", exc)) from None
            return _unchanged(_check_class(obj, f"{spec} = {ep.value}"), spec)
    raise UnknownMethodError(f"unknown method {spec!r}; available: {available()}")


def method_name(spec: str, base: Path | None = None, timeout: float | None = None) -> str:
    """The name ``episodes.csv`` gives method ``spec`` (its instance's ``name``; building it
    bounded by ``timeout`` as in :func:`make_method`)."""
    if spec in METHODS:
        return spec
    return str(make_method(spec, base, timeout=timeout).name)


def make_method(spec: str, base: Path | None = None, *, timeout: float | None = None,
                **options: Any) -> WarningMethod:
    """A fresh method instance; an unknown name is an error listing the known ones. A
    plug-in's constructor that raises is a :class:`MethodError` (hook ``__init__``). With
    ``timeout`` (s, ``--episode-timeout``) importing a plug-in and constructing it must end
    within it (:func:`warnsim.deadline.episode_deadline`: a loop inside compiled code is not
    reached), else a :class:`ConfigError` with source ``--method``; without it nothing is
    bounded."""
    if timeout is None:
        return _make_method(spec, base, **options)
    from warnsim.deadline import EpisodeTimeout, episode_deadline

    try:
        with episode_deadline(timeout):
            return _make_method(spec, base, **options)
    except EpisodeTimeout:
        raise ConfigError("--method", "", f"method {spec!r}: building it (import and "
                          f"constructor) did not return within --episode-timeout {timeout:g} "
                          "s") from None


def _make_method(spec: str, base: Path | None = None, **options: Any) -> WarningMethod:
    factory = resolve(spec, base)
    if spec not in METHODS and options:
        raise UnknownMethodError(f"{spec!r}: a plug-in takes no options, got {sorted(options)}")
    try:
        method = factory(**options)
    except ConfigError:
        raise
    except (Exception, SystemExit) as exc:
        if spec in METHODS:
            raise
        raise MethodError(f"method {getattr(factory, 'name', spec)!r} ({spec}): its "
                          f"constructor raised {_what(exc)}", exc) from exc
    with contextlib.suppress(AttributeError):  # a class with __slots__ keeps its class name
        method._warnsim_spec = spec  # type: ignore[attr-defined]  # for messages (describe)
    return method


def describe(method: WarningMethod) -> str:
    """``'name' (how it was named)`` for messages: the ``--method`` or ``methods`` text
    :func:`make_method` was given, else the class's file and name."""
    name = getattr(method, "name", type(method).__name__)
    spec = getattr(method, "_warnsim_spec", None)
    if spec is None:
        cls = type(method)
        module = sys.modules.get(cls.__module__)
        where = getattr(module, "__file__", None) or cls.__module__
        spec = f"{where}:{cls.__qualname__}"
    return f"{name!r}" if spec == name else f"{name!r} ({spec})"


def _what(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return type(exc).__name__ + (f": {text}" if text else "")


def call_hook(method: WarningMethod, hook: str, *args: Any) -> Any:
    """``method.HOOK(*args)``; if it raises (anything but a
    :class:`~warnsim.config.ConfigError`, which passes: the documented refusal, or
    KeyboardInterrupt), a :class:`MethodError` naming the method and the hook, whose
    :attr:`~MethodError.user_traceback` starts in the method's own code."""
    try:
        return getattr(method, hook)(*args)
    except ConfigError:
        raise
    except (Exception, SystemExit) as exc:
        raise MethodError(f"method {describe(method)}: {hook} raised {_what(exc)}", exc
                          ) from exc


def check_method(method: WarningMethod, cfg: Config, scenario: Scenario) -> None:
    """``method.check(cfg, scenario)`` held to the contract (:func:`call_hook`)."""
    call_hook(method, "check", cfg, scenario)


ALLOWED_RETURNS = ("a WarningLevel (WarningLevel." + ", WarningLevel.".join(WARNINGS)
                   + ") or its integer value 0-4")
"""What ``decide`` may return, for messages."""


def as_warning(method: WarningMethod, value: Any, t: float) -> WarningLevel:
    """What ``decide`` returned at ``t``, as a :class:`WarningLevel`: a member as it is, an
    integer 0-4 (Python's or NumPy's, as ``argmax`` gives) as the member of that value.
    Anything else -- a bool (``True`` would be ``text``), another integer, a string, ``None``,
    a float -- is a :class:`MethodError` naming the method, the value and its type."""
    if isinstance(value, WarningLevel):
        return value
    if (isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
            and 0 <= value < len(WARNINGS)):
        return WarningLevel(int(value))
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    hint = ""
    if isinstance(value, (bool, np.bool_)):
        hint = " (a bool is not a warning: return the level, e.g. WarningLevel.text)"
    elif isinstance(value, str) and value in WARNINGS:
        hint = f" (for a warning by its name return WarningLevel[{value!r}])"
    raise MethodError(f"method {describe(method)}: decide returned {type(value).__name__} "
                      f"{text} at t = {t:g} s{hint}; it must return {ALLOWED_RETURNS}")


def as_log(method: WarningMethod, value: Any, t: float) -> dict[str, Any] | None:
    """What ``last_decision`` returned at ``t``, checked: ``None`` or a mapping of column
    names (strings other than ``t`` and ``chosen``, which warnsim writes) to values; anything
    else is a :class:`MethodError` (a ``t`` key would replace the decision's time)."""
    if value is None:
        return None
    if not isinstance(value, Mapping):
        raise MethodError(f"method {describe(method)}: last_decision returned "
                          f"{type(value).__name__} at t = {t:g} s; it must return a dict of "
                          "decisions.csv columns (name: value), or None")
    bad = [k for k in value if not isinstance(k, str) or k in ("t", "chosen")]
    if bad:
        raise MethodError(f"method {describe(method)}: last_decision returned the key "
                          f"{bad[0]!r} at t = {t:g} s; its keys name decisions.csv columns: "
                          "strings other than 't' and 'chosen' (warnsim writes those)")
    return dict(value)


def source_files(spec: str, base: Path | None = None) -> list[Path]:
    """The files of a plug-in's code, for a sweep's resume fingerprint: the file defining its
    class and those defining the classes it derives from (outside warnsim, whose code the
    fingerprint covers apart), and for a module of a package every ``.py`` file of that
    package's top-level directory (what it may import of its own). A built-in: none.

    Other code a plug-in imports (another installed package, a file beside it that it
    imports by ``sys.path``) is not covered."""
    if spec in METHODS:
        return []
    files: list[Path] = []
    for klass in inspect.getmro(resolve(spec, base)):  # type: ignore[arg-type]  # a plug-in is a class
        if klass in WarningMethod.__mro__ or klass.__module__.partition(".")[0] == "warnsim":
            continue
        files += _class_files(klass)[:1]
        top = sys.modules.get(klass.__module__.partition(".")[0])
        top_file = getattr(top, "__file__", None)
        if "." in klass.__module__ and top_file and Path(top_file).name == "__init__.py":
            package = Path(top_file).resolve().parent
            files += [f for f in sorted(package.rglob("*.py")) if "__pycache__" not in f.parts]
    return list(dict.fromkeys(files))


__all__ = ["ENTRY_POINT_GROUP", "METHODS", "EpisodeContext", "MethodError", "Observation",
           "UnknownMethodError", "WarningMethod", "as_log", "as_warning", "available", "call_hook",
           "check_method", "describe", "make_method", "method_name", "plugin_names", "resolve",
           "source_files"]
