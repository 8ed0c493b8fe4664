"""Compile the closed-loop kernels once, in this process, before any worker starts.

numba compiles a kernel on its first call and stores the machine code in its on-disk cache
(``cache=True``); every later process loads it from there. Worker processes started on a
machine whose cache is empty would each compile everything again, at the same time: the
runner calls :func:`warm_up` first, so that the workers find the cache filled.
"""

from __future__ import annotations

import dataclasses
import warnings
from typing import Any

from .._jit import closure_digest
from .batch import RunSpec, simulate_runs
from .layout import VECTOR_BLOCK
from .vector_loop import vector_support

__all__ = ["COMPILING_MESSAGE", "kernels_cached", "warm_up"]

#: What a progress display says while the kernels compile.
COMPILING_MESSAGE = "compiling kernels (first run on this machine, cached afterwards)"


def _indexed(dispatcher: Any, closure: bool = False) -> bool:
    """True when numba's cache index of ``dispatcher`` has an entry (a closure kernel: an entry
    of this very closure, :func:`mfcbench._jit.closure_digest`)."""
    index = dispatcher._cache._cache_file._load_index()
    if not closure:
        return bool(index)
    digest = closure_digest(dispatcher.py_func)
    return any(key[2] == digest for key in index)


def kernels_cached(spec: RunSpec | None = None) -> bool:
    """True when numba's cache holds the closed-loop kernels for their current source (then the
    first call loads them, in about a second, instead of compiling): the staged loop's and,
    when the vectorised loop takes ``spec`` (None: an X4 run with ideal sensing), that loop's
    kernel of a block of :data:`~mfcbench.sim.layout.VECTOR_BLOCK` lanes for its rotor count
    and stages (:func:`mfcbench.sim.vector_loop.spec_variant`: what ``layout="auto"`` flies).
    The cache does not notice edits in the kernels' callees (``make clean-cache``), so this is a
    hint for messages and for the decision to warm up, never a guarantee."""
    from .loop import fly_run
    from .vector_loop import _kernel, spec_variant

    try:
        if not _indexed(fly_run):
            return False
        if spec is None:
            return _indexed(_kernel(4, VECTOR_BLOCK), closure=True)
        if vector_support(spec) is not None:
            return True
        kernel = _kernel(spec.plant.airframe.n_rotors, VECTOR_BLOCK, *spec_variant(spec))
        return _indexed(kernel, closure=True)
    except Exception:  # numba internals moved: assume nothing is cached
        return False


def warm_up(spec: RunSpec) -> None:
    """Compile (or load) every kernel a run of ``spec``'s kind calls, by flying it for twenty
    controller periods: the kernel's argument types do not depend on the run's length. Both
    loops when the vectorised loop takes the run (simulate_runs routes a scenario's runs to
    either, :mod:`mfcbench.sim.layout`)."""
    short = dataclasses.replace(
        spec, duration_s=min(spec.duration_s, 20 * spec.controller.dt_s), steady_state_from_s=None
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        simulate_runs([short], layout="staged")
        if vector_support(short) is None:
            # a block: the vectorised loop's kernel of layout="auto"
            simulate_runs([short] * VECTOR_BLOCK, layout="vector")
