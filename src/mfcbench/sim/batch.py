"""From run descriptions (plain Python objects) to the closed-loop kernel's arrays and back.

A :class:`RunSpec` is one closed-loop simulation: plant, the nominal airframe the controller
believes, the controller, the reference, and the disturbance arrays. :func:`simulate_runs`
packs a list of them into batches (rotor tables padded to the largest airframe), calls a
closed loop (numba, nogil) on chunks of runs from a pool of threads, and returns one
:class:`RunResult` per spec. The loop is chosen per group of runs (:mod:`mfcbench.sim.layout`):
the vectorised loop :mod:`mfcbench.sim.vector_loop` for the runs it takes, else the staged loop
:func:`mfcbench.sim.loop.run_batch`; both give the same numbers bit for bit.

Threads: every run is simulated from its own seed with its own scratch, whatever else is in its
chunk, so the results are bit for bit the same for any thread count, chunking and batch
composition (tested).

The parts: the run's description (:mod:`mfcbench.sim.run_spec`), the packing
(:mod:`mfcbench.sim.batch_arrays`), the thread pool (:mod:`mfcbench.sim.threaded_loop`) and the
plug-in runs (:mod:`mfcbench.sim.plugin_runs`); this module groups the runs and dispatches them.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import Any

import numba

from ..control.plugin_config import PackedPlugin
from ..control.registry import PluginError
from . import contracts as C
from .batch_arrays import pack_batch
from .layout import LAYOUTS, Layout
from .loop import run_batch
from .plugin_runs import failed_run, failure_reasons, pack_plugin, plugin_entry
from .run_spec import RunResult, RunSpec, history_columns
from .threaded_loop import call_loop

# RunSpec, RunResult and history_columns are defined in mfcbench.sim.run_spec; this module is
# their documented place (README, docs/architecture.md) beside simulate_runs
__all__ = ["RunResult", "RunSpec", "default_threads", "history_columns", "simulate_runs"]


def default_threads() -> int:
    """The thread count of ``simulate_runs(..., threads=None)``: every core numba may use,
    ``numba.config.NUMBA_NUM_THREADS`` (the environment variable NUMBA_NUM_THREADS, else the
    number of CPUs), at least 1."""
    n = int(getattr(numba.config, "NUMBA_NUM_THREADS", 0) or os.cpu_count() or 1)
    return max(n, 1)


def simulate_runs(
    specs: Sequence[RunSpec],
    *,
    threads: int | None = None,
    loop: Callable[..., None] | None = None,
    layout: Layout = "auto",
) -> list[RunResult]:
    """Simulate every run, one kernel call per chunk of runs; runs may differ in everything but
    the step count per history row (the history array is padded to the longest run).

    layout: which closed loop flies the runs (:mod:`mfcbench.sim.layout`), with the same
    results bit for bit whatever the choice: ``"auto"`` the vectorised loop
    (:mod:`mfcbench.sim.vector_loop`) for the runs it takes, in groups of one step count, dt
    and rotor count, when the group is large enough to pay off, the staged loop
    (:func:`mfcbench.sim.loop.run_batch`) for the others; ``"vector"`` the vectorised loop for
    every run it takes, whatever the group's size; ``"staged"`` the staged loop for all.

    loop: the kernel called with run_batch's arguments for each chunk instead (every run, as
    ``layout="staged"`` packs them; :func:`mfcbench.sim.vector_loop.vector_loop` takes the
    same).

    threads: how many threads simulate the batch in this process (the compiled loop releases
    the GIL); None: :func:`default_threads` (every core). 1 runs the whole batch in one call on
    the calling thread. The results do not depend on it (nor on the batch's size or order)."""
    if threads is None:
        threads = default_threads()
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ValueError(f"threads must be a whole number >= 1 or None (got {threads!r})")
    if layout not in LAYOUTS:
        raise ValueError(f"layout must be one of {', '.join(LAYOUTS)} (got {layout!r})")
    if not specs:
        return []
    if loop is not None or layout == "staged":
        return _simulate(specs, threads, loop or run_batch, 1)
    from .layout import route_runs  # the vectorised loop imports this module

    out: list[RunResult | None] = [None] * len(specs)
    for idx, block in route_runs(specs, layout):
        group = [specs[i] for i in idx]
        loop_b = run_batch if block == 0 else _vector(block)
        done = _simulate(group, threads, loop_b, max(block, 1))
        for i, r in zip(idx, done, strict=True):
            out[i] = r
    return [r for r in out if r is not None]


def _vector(block: int) -> Callable[..., None]:
    from .vector_loop import vector_loop

    def loop(*args: Any) -> None:
        # call_loop shares whole blocks of runs among its threads: one thread per chunk here
        vector_loop(*args, threads=1, block=block)

    return loop


def _simulate(
    specs: Sequence[RunSpec], threads: int, loop: Callable[..., None], block: int
) -> list[RunResult]:
    """:func:`simulate_runs` of ``specs`` through ``loop``, called on chunks of whole blocks
    of ``block`` runs (1: any chunk)."""
    if not specs:
        return []
    nb = len(specs)
    keys = [(s.n_steps, s.dt_s, plugin_entry(s)) for s in specs]
    if len(set(keys)) != 1:
        # one kernel call per (duration, step, plug-in) group, results back in the order given
        out: list[RunResult | None] = [None] * len(specs)
        for group in dict.fromkeys(keys):
            idx = [i for i, k in enumerate(keys) if k == group]
            group_specs = [specs[i] for i in idx]
            done = _simulate(group_specs, threads, loop, block)
            for i, r in zip(idx, done, strict=True):
                out[i] = r
        return [r for r in out if r is not None]
    n_steps = keys[0][0]
    entry = keys[0][2]
    plugs: list[PackedPlugin | None] = [None] * nb
    if entry:
        # a plug-in group: load, compile and pack each run; a run that cannot be packed fails
        # alone (the reason names the plug-in), the others fly
        failures: dict[int, str] = {}
        for b, s in enumerate(specs):
            try:
                plugs[b] = pack_plugin(s)
            except PluginError as exc:
                failures[b] = str(exc)
        if failures:
            ok = [b for b in range(nb) if b not in failures]
            flown_specs = [specs[b] for b in ok]
            done = _simulate(flown_specs, threads, loop, block)
            flown = dict(zip(ok, done, strict=True))
            return [
                flown[b] if b in flown else failed_run(specs[b], failures[b]) for b in range(nb)
            ]
    packed = pack_batch(specs, plugs)
    caught = call_loop(threads, loop, packed.args, block)
    out_metrics, out_hist = packed.metrics, packed.history
    reasons = failure_reasons(specs, plugs, packed.status, out_metrics, caught)
    # each result holds views of its own rows of the batch's arrays (disjoint runs, no copy:
    # copying every history cost about 15 ns per vehicle-step of a 1 kHz batch)
    results = []
    for b, s in enumerate(specs):
        n = s.plant.airframe.n_rotors
        h = out_hist[b, : n_steps // s.history_stride + 1, : C.NH_FIXED + n]
        results.append(RunResult(spec=s, metrics=out_metrics[b], history=h, failure=reasons[b]))
    return results
