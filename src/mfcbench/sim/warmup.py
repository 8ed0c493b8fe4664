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

from .batch import RunSpec, simulate_runs
from .layout import VECTOR_BLOCK
from .vector_loop import vector_support

__all__ = ["COMPILING_MESSAGE", "kernels_cached", "warm_up"]

#: What a progress display says while the kernels compile.
COMPILING_MESSAGE = "compiling kernels (first run on this machine, cached afterwards)"


def kernels_cached() -> bool:
    """True when numba's cache holds the closed-loop kernel for its current source (then the
    first call loads it, in about a second, instead of compiling). The cache does not notice
    edits in the kernel's callees (``make clean-cache``), so this is a hint for messages and
    for the decision to warm up, never a guarantee."""
    from .loop import fly_run

    dispatcher: Any = fly_run
    try:
        return bool(dispatcher._cache._cache_file._load_index())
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
            # a whole block and a lone run: both of the vectorised loop's kernels
            simulate_runs([short] * (VECTOR_BLOCK + 1), layout="vector")
