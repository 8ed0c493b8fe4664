"""Compile the closed-loop kernels once, before any worker starts.

numba compiles a kernel on its first call and stores the machine code in its on-disk cache
(``cache=True``); every later process loads it from there. Worker processes started on a
machine whose cache is empty would each compile everything again, at the same time: the
runner calls :func:`warm_up` first, so that the workers find the cache filled.

Both loops' kernels are built in variants that leave out the stages no run of a batch has
(:func:`mfcbench.sim.loop.fly_variant`, :func:`mfcbench.sim.vector_loop.spec_variant`): a
warm-up compiles the variants of the runs it is given.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Sequence
from typing import Any

from .._jit import closure_digest
from ..control.plugin_config import PluginControllerConfig
from .batch import RunSpec, simulate_runs
from .layout import VECTOR_BLOCK
from .vector_loop import vector_support

__all__ = ["COMPILING_MESSAGE", "kernel_names", "kernels_cached", "warm_up"]

#: What a progress display says while the kernels compile.
COMPILING_MESSAGE = "compiling kernels (first run on this machine, cached afterwards)"


def _indexed(dispatcher: Any) -> bool:
    """True when numba's cache index of the closure kernel ``dispatcher`` has an entry of this
    very closure (:func:`mfcbench._jit.closure_digest`)."""
    index = dispatcher._cache._cache_file._load_index()
    digest = closure_digest(dispatcher.py_func)
    return any(key[2] == digest for key in index)


def _as_list(specs: RunSpec | Sequence[RunSpec] | None) -> list[RunSpec] | None:
    if specs is None or isinstance(specs, RunSpec):
        return None if specs is None else [specs]
    return list(specs)


def _variants(
    specs: list[RunSpec],
) -> tuple[list[tuple[bool, bool, bool]], tuple[int, bool, bool] | None]:
    """For ``specs`` flown as one batch: the staged loop's variants
    (:func:`mfcbench.sim.loop.fly_kernel`; one per kernel call: the loop flies built-in laws
    and each plug-in apart) and, when the vectorised loop takes some of the runs, its (rotor
    slots, sensing, oracle). A stage is in when any run of the call has it."""
    from .vector_loop import spec_variant

    def stages(group: list[RunSpec]) -> tuple[bool, bool]:
        variants = [spec_variant(s) for s in group]
        return any(v[0] for v in variants), any(v[1] for v in variants)

    calls: dict[str, list[RunSpec]] = {}
    for s in specs:
        c = s.controller
        calls.setdefault(c.entry if isinstance(c, PluginControllerConfig) else "", []).append(s)
    fly = [(*stages(group), bool(entry)) for entry, group in calls.items()]
    vec = [s for s in specs if vector_support(s) is None]
    if not vec:
        return fly, None
    return fly, (max(s.plant.airframe.n_rotors for s in vec), *stages(vec))


def _stages(sensing: bool, oracle: bool) -> str:
    parts = ["sensors + filter" if sensing else "ideal sensing"] + (["oracle"] if oracle else [])
    return ", ".join(parts)


def kernel_names(specs: RunSpec | Sequence[RunSpec]) -> list[str]:
    """What :func:`warm_up` of ``specs`` compiles (or loads), one name per kernel."""
    fly, vec = _variants(_as_list(specs) or [])
    names = [f"staged loop ({_stages(*f[:2])}{', plug-in' if f[2] else ''})" for f in fly]
    if vec is not None:
        names.append(f"vectorised loop ({vec[0]} rotors, {_stages(*vec[1:])})")
    return names


def kernels_cached(spec: RunSpec | Sequence[RunSpec] | None = None) -> bool:
    """True when numba's cache holds the closed-loop kernels that runs like ``spec`` need (a
    spec or a batch of them; None: an X4 run with ideal sensing), for their current source
    (then the first call loads them, in about a second, instead of compiling): the staged
    loop's variant (:func:`mfcbench.sim.loop.fly_variant`) and, when the vectorised loop takes
    the runs, its kernel of a block of :data:`~mfcbench.sim.layout.VECTOR_BLOCK` lanes for their
    rotor count and stages (:func:`mfcbench.sim.vector_loop.spec_variant`: what ``layout="auto"``
    flies). The cache does not notice edits in the kernels' callees (``make clean-cache``), so
    this is a hint for messages and for the decision to warm up, never a guarantee."""
    from .loop import fly_kernel
    from .vector_loop import _kernel

    specs = _as_list(spec)
    fly: list[tuple[bool, bool, bool]] = [(False, False, False)]
    vec: tuple[int, bool, bool] | None = (4, False, False)
    try:
        if specs is not None:
            fly, vec = _variants(specs)
        if not all(_indexed(fly_kernel(*f)) for f in fly):
            return False
        return vec is None or _indexed(_kernel(vec[0], VECTOR_BLOCK, *vec[1:]))
    except Exception:  # numba internals moved: assume nothing is cached
        return False


def _short(specs: list[RunSpec]) -> list[RunSpec]:
    """The runs cut to twenty controller periods of the slowest controller (one length for
    all, so that they fly as one batch): a kernel's argument types do not depend on it."""
    duration = min(min(s.duration_s for s in specs), max(20 * s.controller.dt_s for s in specs))
    return [dataclasses.replace(s, duration_s=duration, steady_state_from_s=None) for s in specs]


def _fly(specs: list[RunSpec]) -> None:
    """Fly ``specs`` (short) as one batch in the staged loop and, those that it takes, in the
    vectorised loop's blocks of VECTOR_BLOCK lanes (one thread: one kernel call, one variant)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        simulate_runs(specs, layout="staged", threads=1)
        vec = [s for s in specs if vector_support(s) is None]
        if vec:
            block = (vec * VECTOR_BLOCK)[: max(len(vec), VECTOR_BLOCK)]
            simulate_runs(block, layout="vector", threads=1)


def warm_up(spec: RunSpec | Sequence[RunSpec]) -> None:
    """Compile (or load) every kernel that runs like ``spec`` (a spec, or runs that fly as one
    batch: each stage is in when any run has it) call, by flying them for twenty controller
    periods: both loops when the vectorised loop takes the runs (simulate_runs routes a
    scenario's runs to either, :mod:`mfcbench.sim.layout`). In this process, one loop after
    the other: compiling the two loops in two worker processes at once saved 4-6 s of a
    33-36 s first run on two free cores, cost 15-19 s more CPU (each worker starts an
    interpreter and compiles the stage kernels that both loops call) and was slower when the
    cores were shared (37 s against 34 s)."""
    _fly(_short(_as_list(spec) or []))
