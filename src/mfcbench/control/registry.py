"""Finding, checking and compiling controller plug-ins (see :mod:`mfcbench.control.plugin`).

A plug-in is named either by an entry point of the group ``mfcbench.controllers`` (its name,
e.g. ``se3``) or by ``"package.module:NAME"``. :func:`load_plugin` imports it and checks its
definition; :func:`compile_plugin` compiles its ``step`` into a numba C callback of the fixed
signature (a first-class function the compiled loop calls through a pointer: one loop,
compiled and cached once, flies every plug-in), and its ``init`` with ``njit``. Every problem
is a :class:`PluginError` with a one-line message naming the plug-in, never a numba traceback.

How the loop reaches user code at compiled speed (measured, numba 0.68, see
benchmarks/bench_plugin.py): a dispatcher passed as an argument specialises the whole loop per
plug-in and is never cached (the 14 s cold compile in every process); a generated loop module
per plug-in is cached but compiles the whole loop once per plug-in; a ``cfunc`` is typed as a
first-class ``FunctionType`` of one signature, so one cached loop serves every plug-in and the
call costs an indirect jump. An exception inside a ``cfunc`` cannot unwind through the loop:
numba reports it as "unraisable" and the call returns; the loop sees the NaN-filled ``cmd``
and marks the run failed, and :func:`capture_unraisable` turns the report into a message.
"""

from __future__ import annotations

import importlib
import inspect
import math
import re
import sys
import threading
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from importlib.metadata import EntryPoint, entry_points
from typing import Any

import numba
from numba import types

from .layout import KIND_NAMES
from .plugin import LEVELS, ControllerPlugin, Tunable

__all__ = [
    "BUILTIN_DESCRIPTIONS",
    "ENTRY_POINT_GROUP",
    "INIT_ARGS",
    "STEP_ARGS",
    "STEP_SIGNATURE",
    "CompiledPlugin",
    "PluginError",
    "capture_unraisable",
    "compile_plugin",
    "installed_plugins",
    "load_plugin",
    "plugin_distribution",
]

ENTRY_POINT_GROUP = "mfcbench.controllers"

_A = types.float64[::1]
#: ``step(t, xhat, ref_row, nominal, params, state, u_applied_prev, cmd) -> int64``
STEP_SIGNATURE = types.int64(types.float64, _A, _A, _A, _A, _A, _A, _A)
STEP_ARGS = ("t", "xhat", "ref_row", "nominal", "params", "state", "u_applied_prev", "cmd")
INIT_ARGS = ("params", "state", "nominal")

#: The built-in laws (the Fig. 6 cascade, level u), one line each.
BUILTIN_DESCRIPTIONS: dict[str, str] = {
    "pid": "PID with gravity and reference-acceleration feed-forward (baseline)",
    "ipid": "intelligent PID, classical model-free control, eqs. (23)-(27)",
    "rmfc": "revisited model-free control, eqs. (29)-(33)",
    "smc": "sliding-mode control on the nominal model, boundary layer",
    "smc_mfc": "revisited MFC with a sliding-mode auxiliary term (the paper's SMC-MFC)",
    "adrc": "linear ESO-based active disturbance rejection control (Gao 2003)",
}
assert set(BUILTIN_DESCRIPTIONS) == set(KIND_NAMES)


class PluginError(ValueError):
    """A plug-in that cannot be used; the message is one line and names the plug-in."""


@dataclass(frozen=True)
class CompiledPlugin:
    """A checked plug-in: the definition, its entry, the compiled ``step`` (a numba cfunc,
    first-class function of :data:`STEP_SIGNATURE`) and ``init`` (njit dispatcher)."""

    entry: str
    plugin: ControllerPlugin
    step: Any
    init: Any

    @property
    def name(self) -> str:
        return self.plugin.name

    @property
    def level_code(self) -> int:
        return self.plugin.level_code


def installed_plugins() -> dict[str, EntryPoint]:
    """Entry points of the group ``mfcbench.controllers``, by name."""
    return {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}


def plugin_distribution(entry: str) -> str | None:
    """``"name version"`` of the installed distribution that provides the plug-in ``entry``
    (an entry-point name or the ``package.module:NAME`` of one), or None."""
    for name, ep in installed_plugins().items():
        if entry in (name, ep.value) and ep.dist is not None:
            return f"{ep.dist.name} {ep.dist.version}"
    return None


def _import_target(entry: str) -> Any:
    module_name, _, attr = entry.partition(":")
    if not module_name or not attr or not re.fullmatch(r"[\w.]+", module_name + "." + attr):
        raise PluginError(f"plug-in entry {entry!r}: expected 'package.module:NAME'")
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        raise PluginError(
            f"plug-in {entry!r}: cannot import module {module_name!r} ({exc}); is its package "
            "installed in this environment?"
        ) from None
    except Exception as exc:
        raise PluginError(
            f"plug-in {entry!r}: importing {module_name!r} raised {type(exc).__name__}: {exc}"
        ) from None
    target: Any = module
    for part in attr.split("."):
        if not hasattr(target, part):
            raise PluginError(f"plug-in {entry!r}: module {module_name!r} has no {attr!r}")
        target = getattr(target, part)
    return target


def load_plugin(entry: str) -> ControllerPlugin:
    """The plug-in named ``entry`` (entry-point name or ``package.module:NAME``), checked."""
    if ":" in entry:
        target = _import_target(entry)
    else:
        found = installed_plugins()
        if entry not in found:
            known = ", ".join(sorted(found)) or "none installed"
            raise PluginError(
                f"no controller plug-in named {entry!r} in the entry-point group "
                f"{ENTRY_POINT_GROUP!r} (installed: {known}); or give 'package.module:NAME'"
            )
        target = _import_target(found[entry].value)
    if callable(target) and not isinstance(target, ControllerPlugin):
        try:
            target = target()
        except Exception as exc:
            raise PluginError(
                f"plug-in {entry!r}: calling {target!r} raised {type(exc).__name__}: {exc}"
            ) from None
    if not isinstance(target, ControllerPlugin):
        raise PluginError(
            f"plug-in {entry!r} is a {type(target).__name__}, not a "
            "mfcbench.control.plugin.ControllerPlugin"
        )
    _check_definition(entry, target)
    return target


def _python_function(fn: Any) -> Any:
    return getattr(fn, "py_func", fn)


def _check_arity(entry: str, plugin: ControllerPlugin, what: str, names: tuple[str, ...]) -> None:
    fn = _python_function(getattr(plugin, what))
    who = f"plug-in {plugin.name!r} ({entry})"
    if not inspect.isfunction(fn):
        raise PluginError(f"{who}: {what} must be a Python function or an njit function")
    every = list(inspect.signature(fn).parameters.values())
    params = [p for p in every if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    if len(params) != len(names) or len(every) != len(params):
        got = ", ".join(p.name for p in params)
        raise PluginError(
            f"{who}: {what} must take {len(names)} arguments ({', '.join(names)}), got ({got})"
        )


def _check_definition(entry: str, plugin: ControllerPlugin) -> None:
    from pydantic import BaseModel

    who = f"plug-in {plugin.name!r} ({entry})"
    if not isinstance(plugin.name, str) or not re.fullmatch(r"[A-Za-z_][\w-]*", plugin.name):
        raise PluginError(f"plug-in {entry!r}: name must be an identifier (got {plugin.name!r})")
    if plugin.level not in LEVELS:
        raise PluginError(f"{who}: level must be one of {', '.join(LEVELS)} (got {plugin.level!r})")
    if not (isinstance(plugin.params, type) and issubclass(plugin.params, BaseModel)):
        raise PluginError(f"{who}: params must be a pydantic model class")
    if not callable(plugin.pack):
        raise PluginError(f"{who}: pack must be callable (params, context) -> (array, state_size)")
    _check_arity(entry, plugin, "init", INIT_ARGS)
    _check_arity(entry, plugin, "step", STEP_ARGS)
    _check_tunable(who, plugin)


def tunable_problem(t: Tunable) -> str | None:
    """Why a declared tunable parameter's bounds or axis are refused (None: accepted)."""
    if t.scale not in ("log", "linear"):
        return f"scale must be 'log' or 'linear' (got {t.scale!r})"
    ok = all(isinstance(v, int | float) and not isinstance(v, bool) for v in (t.lo, t.hi))
    if not ok or not (math.isfinite(t.lo) and math.isfinite(t.hi) and t.lo < t.hi):
        return f"bounds must be finite numbers lo < hi (got [{t.lo!r}, {t.hi!r}])"
    if t.scale == "log" and not t.lo > 0:
        return f"bounds of a log axis must be > 0 (got [{t.lo!r}, {t.hi!r}])"
    return None


def _check_tunable(who: str, plugin: ControllerPlugin) -> None:
    """The declared search space: Tunable items, distinct paths into fields of ``params``,
    valid bounds (mfcbench tune, docs/tuning.md)."""
    if not isinstance(plugin.tunable, tuple | list):
        raise PluginError(f"{who}: tunable must be a tuple of mfcbench.control.plugin.Tunable")
    seen: set[str] = set()
    for i, t in enumerate(plugin.tunable):
        if not isinstance(t, Tunable):
            raise PluginError(f"{who}: tunable[{i}] is a {type(t).__name__}, not a Tunable")
        where = f"{who}: tunable[{i}] {t.path!r}"
        head = t.path.split(".")[0] if isinstance(t.path, str) else None
        if head not in plugin.params.model_fields:
            fields = ", ".join(plugin.params.model_fields)
            raise PluginError(f"{where}: not a parameter of {plugin.params.__name__} ({fields})")
        if t.path in seen:
            raise PluginError(f"{where}: declared twice")
        seen.add(t.path)
        problem = tunable_problem(t)
        if problem:
            raise PluginError(f"{where}: {problem}")


_ANSI = re.compile(r"\x1b\[[0-9;]*m")


def _numba_reason(exc: BaseException) -> str:
    """The first meaningful line of a numba compilation error (no numba internals)."""
    text = _ANSI.sub("", str(exc))
    for line in text.splitlines():
        line = line.strip()
        if line and not line.startswith(("During:", "File ", "^", "- ", "Failed in ")):
            return line.rstrip(":")
    return type(exc).__name__


_COMPILED: dict[str, CompiledPlugin] = {}


def compile_plugin(entry: str) -> CompiledPlugin:
    """Load, check and compile the plug-in ``entry`` (cached per process)."""
    if entry in _COMPILED:
        return _COMPILED[entry]
    plugin = load_plugin(entry)
    who = f"plug-in {plugin.name!r} ({entry})"
    step_py = _python_function(plugin.step)
    init_py = _python_function(plugin.init)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", numba.NumbaExperimentalFeatureWarning)
        try:
            step = numba.cfunc(STEP_SIGNATURE, cache=True, error_model="numpy")(step_py)
        except numba.core.errors.NumbaError as exc:
            reason = _numba_reason(exc)
            if "none" in reason.lower() and "int64" in reason:
                reason = "it must return an int status (0: ok)"
            raise PluginError(
                f"{who}: step does not compile as step({', '.join(STEP_ARGS)}) -> int with t a "
                f"float and float64 1-D arrays: {reason}"
            ) from None
    init = numba.njit(cache=True, error_model="numpy")(init_py)
    result = CompiledPlugin(entry=entry, plugin=plugin, step=step, init=init)
    _COMPILED[entry] = result
    return result


_CAPTURE = threading.local()
_CAPTURE_LOCK = threading.Lock()
_CAPTURE_USERS = 0
_PREVIOUS_HOOK: Any = None


def _dispatch_unraisable(info: Any) -> None:
    """The process-wide hook while any thread captures: a message for the capturing thread
    (numba reports from the thread that ran the compiled step), the previous hook otherwise."""
    caught = getattr(_CAPTURE, "caught", None)
    if caught is None:
        (_PREVIOUS_HOOK or sys.__unraisablehook__)(info)
        return
    exc = info.exc_value
    caught.append(f"{type(exc).__name__}: {exc}" if exc is not None else "exception")


@contextmanager
def capture_unraisable() -> Iterator[list[str]]:
    """Collect the exceptions numba reports as unraisable (raised inside a plug-in's compiled
    step) as one-line messages instead of printing them; per thread, so that batches running
    on several threads at once (the threads executor) each get their own messages."""
    global _CAPTURE_USERS, _PREVIOUS_HOOK
    caught: list[str] = []
    outer = getattr(_CAPTURE, "caught", None)
    _CAPTURE.caught = caught
    with _CAPTURE_LOCK:
        if _CAPTURE_USERS == 0:
            _PREVIOUS_HOOK = sys.unraisablehook
            sys.unraisablehook = _dispatch_unraisable
        _CAPTURE_USERS += 1
    try:
        yield caught
    finally:
        _CAPTURE.caught = outer
        with _CAPTURE_LOCK:
            _CAPTURE_USERS -= 1
            if _CAPTURE_USERS == 0:
                sys.unraisablehook = _PREVIOUS_HOOK
                _PREVIOUS_HOOK = None
