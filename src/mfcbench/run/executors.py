"""Where batches run: in this process (serially or on threads), in local processes, or on a
Dask cluster.

Every executor runs the same pure function :func:`simulate_batch` on the same batches; results
depend only on the run tasks (seeds come from the run identity), never on the executor, the
number of workers or the completion order.

``threads`` runs the batches on a pool of Python threads inside this process: the closed-loop
kernel releases the GIL (``nogil=True``), so the simulations of two batches run on two cores at
once, while the Python-side set-up of each run (scenario to arrays, wind sampling, writing
results) takes turns on the GIL. No process starts, nothing is compiled or loaded twice.
``auto`` (the default) picks threads unless :func:`choose_executor` judges that worker
processes pay off (the rule is in its docstring).

Local worker processes never outlive the run: they ignore SIGINT (the parent handles Ctrl-C
and terminates them, so no worker prints a traceback), ask Linux to kill them when the parent
dies (``prctl(PR_SET_PDEATHSIG, SIGKILL)``) and, elsewhere, watch ``os.getppid()``. A pool
whose worker was killed (BrokenProcessPool) is replaced and the unfinished batches resubmitted,
at most MAX_POOL_RESTARTS times.
"""

from __future__ import annotations

import logging
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

if TYPE_CHECKING:  # imported where used: the in-process executors need no multiprocessing
    from concurrent.futures import ProcessPoolExecutor

from ..sim.layout import LAYOUTS, Layout

ExecutorName = Literal["auto", "serial", "threads", "process", "dask"]
EXECUTORS: tuple[str, ...] = ("auto", "serial", "threads", "process", "dask")
#: The figures auto weighs (measured on this project's 2-core machine, Monte Carlo study):
#: Python-side work per run that holds the GIL (its spec, packing, result files) [s]: the
#: study's CPU outside the compiled loop grows by 1.0 ms per run from 20 to 100 samples,
PY_SETUP_S = 0.001
#: closed-loop kernel speed per core [simulation steps / s]: the vectorised loop's blocks of 4
#: at 360-450 ns per vehicle-step with ideal sensing (benchmarks/bench_layout.py), about 0.9 us
#: with IMU, motion capture and EKF; a middle figure,
KERNEL_STEPS_PER_S = 1_500_000.0
#: start of one worker process (interpreter, imports, kernels loaded from the cache) [s].
PROCESS_START_S = 2.5
MAX_POOL_RESTARTS = 3
#: How long to wait for a Dask scheduler given by --address [s].
CONNECT_TIMEOUT_S = float(os.environ.get("MFCBENCH_CONNECT_TIMEOUT_S", "5") or 5)
_PR_SET_PDEATHSIG = 1
#: The environment variable that forces the closed loop of every batch (:func:`batch_layout`).
LAYOUT_ENV = "MFCBENCH_LAYOUT"

__all__ = [
    "EXECUTORS",
    "BatchOutput",
    "ExecutorError",
    "ExecutorName",
    "batch_layout",
    "choose_executor",
    "run_batches",
    "simulate_batch",
]


class ExecutorError(RuntimeError):
    """The executor cannot run the batches (scheduler unreachable, workers keep dying)."""


def _worker_init(parent: int) -> None:
    """Runs first in every local worker process: no SIGINT, die with the parent; and at exit
    the interpreter's final garbage collections skip what the worker imported and loaded
    (``gc.freeze``: numba's and scipy's objects, no garbage among them; about 0.3 s per
    worker, which the parent waits for when it shuts the pool down)."""
    import atexit
    import gc

    atexit.register(gc.freeze)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        import ctypes

        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl
            pass
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)

    def watch() -> None:  # other platforms, and a second line of defence
        while True:
            time.sleep(0.5)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="mfcbench-parent-watch", daemon=True).start()


@dataclass
class BatchOutput:
    """Results of one batch: per task, the metric vector, the history (or None) and why the
    run failed (a controller plug-in's error, or None)."""

    batch_index: int
    run_ids: list[str]
    metrics: list[list[float]]
    histories: list[np.ndarray | None]
    seconds: float
    failures: list[str | None] | None = None


_SCENARIOS: dict[tuple[str, str], Any] = {}


def remember_scenario(text: str, filename: str, scenario: Any) -> None:
    """Give this process's :func:`simulate_batch` the scenario that ``text`` parses to (the
    runner read it already: in-process executors then do not parse it again)."""
    while len(_SCENARIOS) >= 4:
        _SCENARIOS.pop(next(iter(_SCENARIOS)))
    _SCENARIOS[text, filename] = scenario


def _scenario(text: str, filename: str) -> Any:
    found = _SCENARIOS.get((text, filename))
    if found is None:
        from ..scenario import loads_scenario

        found = loads_scenario(text, filename)
        remember_scenario(text, filename, found)
    return found


def batch_layout() -> Layout:
    """The closed loop every batch flies (:func:`mfcbench.sim.batch.simulate_runs`' layout):
    the environment variable MFCBENCH_LAYOUT, ``auto`` (unset or empty: the vectorised loop
    where it pays off), ``vector`` or ``staged``. The results are the same bit for bit, so it
    is a switch for measurements and checks; a worker process reads its own environment."""
    value = os.environ.get(LAYOUT_ENV, "") or "auto"
    if value not in LAYOUTS:
        raise ValueError(f"{LAYOUT_ENV}={value!r}: must be one of {', '.join(LAYOUTS)}")
    return value  # type: ignore[return-value]


def simulate_batch(
    text: str, filename: str, batch_index: int, tasks: Sequence[Any], keep_history: Sequence[bool]
) -> BatchOutput:
    """Worker entry point: rebuild the scenario from its text, build the specs, simulate."""
    import time

    from ..scenario import build_spec
    from ..sim.batch import simulate_runs

    t0 = time.perf_counter()
    scenario = _scenario(text, filename)
    specs = [build_spec(scenario, t) for t in tasks]
    # one thread per batch: the executor runs batches side by side (threads or processes)
    results = simulate_runs(specs, threads=1, layout=batch_layout())
    # a result's history is a view of the batch's array: a few kept ones are copied so that
    # they do not hold all of it
    every = all(keep_history)
    return BatchOutput(
        batch_index=batch_index,
        run_ids=[t.run_id for t in tasks],
        metrics=[r.metrics.tolist() for r in results],
        histories=[
            (r.history if every else r.history.copy()) if keep else None
            for r, keep in zip(results, keep_history, strict=True)
        ],
        seconds=time.perf_counter() - t0,
        failures=[r.failure for r in results],
    )


Job = tuple[int, Sequence[Any], Sequence[bool]]


def choose_executor(n_runs: int, workers: int | None = None, n_steps: int = 0) -> ExecutorName:
    """The executor ``auto`` stands for: ``n_runs`` runs of ``n_steps`` simulation steps in
    all, on ``workers`` workers (default: the CPU count).

    One worker, or one run: ``serial``. Otherwise the estimated wall times decide, with the
    kernel's work K = n_steps / KERNEL_STEPS_PER_S and the Python work P = n_runs x PY_SETUP_S:
    threads take max(K / W, P) (kernels in parallel, the Python parts one at a time on the
    GIL), processes PROCESS_START_S x W / 2 + (K + P) / W (everything in parallel, after the
    workers started two at a time). ``process`` only when it is the faster, i.e. for very many
    short runs: on 2 cores the 600 runs of 20 s of the Monte Carlo study stay on threads
    (4.0 s against 6.8 s), 10,000 runs of 0.1 s go to processes. Dask is never chosen
    automatically (``--executor dask``)."""
    w = workers or os.cpu_count() or 1
    if w <= 1 or n_runs <= 1:
        return "serial"
    kernel = n_steps / KERNEL_STEPS_PER_S
    python = n_runs * PY_SETUP_S
    threads = max(kernel / w, python)
    processes = PROCESS_START_S * w / 2.0 + (kernel + python) / w
    return "process" if processes < threads else "threads"


def run_batches(
    text: str,
    filename: str,
    jobs: Sequence[Job],
    *,
    executor: ExecutorName = "auto",
    workers: int | None = None,
    address: str | None = None,
    on_result: Callable[[BatchOutput], None],
) -> None:
    """Run every job and call ``on_result`` in the main thread as each one finishes."""
    if not jobs:
        return
    if executor == "auto":
        n_runs = sum(len(t) for _, t, _ in jobs)
        steps = _scenario(text, filename).simulation.n_steps * n_runs
        executor = choose_executor(n_runs, workers, steps)
    if executor == "serial":
        for index, tasks, keep in jobs:
            on_result(simulate_batch(text, filename, index, tasks, keep))
        return
    if executor == "threads":
        _thread_pool(text, filename, jobs, workers or os.cpu_count() or 1, on_result)
        return
    if executor == "process":
        _process_pool(text, filename, jobs, workers or os.cpu_count() or 1, on_result)
        return
    if executor == "dask":
        for out in _dask(text, filename, jobs, workers, address):
            on_result(out)
        return
    raise ValueError(f"unknown executor {executor!r} ({', '.join(EXECUTORS)})")


def _thread_pool(
    text: str,
    filename: str,
    jobs: Sequence[Job],
    n: int,
    on_result: Callable[[BatchOutput], None],
) -> None:
    """Batches on ``n`` threads of this process; ``on_result`` runs in the calling thread.
    Ctrl-C or an error cancels the batches not started (a batch already in the kernel ends
    first: compiled code cannot be interrupted)."""
    pool = ThreadPoolExecutor(max_workers=min(n, len(jobs)), thread_name_prefix="mfcbench")
    try:
        pending = {pool.submit(simulate_batch, text, filename, i, t, k) for i, t, k in jobs}
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                on_result(fut.result())
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and terminate the workers now (no waiting for batches).

    A worker killed while it wrote a result leaves half a message in the result pipe; the
    pool's manager thread then waits for the rest, and the interpreter, which joins that thread
    at exit, would never exit (CPython 3.11's concurrent.futures.process). This process holds
    the pipe's last write end once the workers are dead: closing it gives the thread an end of
    file, which it takes for a broken pool, and it ends."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    writer = getattr(getattr(pool, "_result_queue", None), "_writer", None)  # shutdown drops it
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(timeout=2)
        if p.is_alive():  # pragma: no cover - SIGTERM ignored
            p.kill()
            p.join(timeout=2)
    if writer is not None and not any(p.is_alive() for p in procs):
        writer.close()


def _process_pool(
    text: str,
    filename: str,
    jobs: Sequence[Job],
    n: int,
    on_result: Callable[[BatchOutput], None],
) -> None:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    ctx = multiprocessing.get_context("spawn")
    remaining = {i: (i, t, k) for i, t, k in jobs}
    restarts = 0
    while remaining:
        pool = ProcessPoolExecutor(
            max_workers=min(n, len(remaining)),
            mp_context=ctx,
            initializer=_worker_init,
            initargs=(os.getpid(),),
        )
        try:
            pending: dict[Future[BatchOutput], int] = {
                pool.submit(simulate_batch, text, filename, i, t, k): i
                for i, t, k in remaining.values()
            }
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    index = pending.pop(fut)
                    out = fut.result()  # BrokenProcessPool when a worker was killed
                    on_result(out)
                    del remaining[index]
        except BrokenProcessPool as exc:
            _stop_pool(pool)
            restarts += 1
            if restarts > MAX_POOL_RESTARTS:
                raise ExecutorError(
                    f"worker processes died {restarts} times ({exc}); "
                    f"{len(remaining)} batch(es) not run"
                ) from None
            continue
        except BaseException:
            _stop_pool(pool)  # Ctrl-C, an error in on_result: stop now
            raise
        pool.shutdown(wait=True)


def _dask(
    text: str, filename: str, jobs: Sequence[Job], workers: int | None, address: str | None
) -> Iterator[BatchOutput]:
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise RuntimeError(
            "the dask executor needs the optional extra: pip install 'mfcbench[dask]'"
        ) from exc
    cluster = None
    if address is None:
        # workers started while SIGINT is ignored inherit it: Ctrl-C reaches this process only
        main = threading.current_thread() is threading.main_thread()
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
        try:
            cluster = LocalCluster(
                n_workers=workers or os.cpu_count() or 1,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",  # any free port: never collides with another cluster
            )
        finally:
            if main:
                signal.signal(signal.SIGINT, previous)
        client = Client(cluster)
    else:
        try:
            client = Client(address, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError) as exc:
            why = " ".join(str(exc).split())[:160] or type(exc).__name__
            raise ExecutorError(
                f"--address {address}: cannot reach the Dask scheduler within "
                f"{CONNECT_TIMEOUT_S:g} s ({why})"
            ) from None
    futures: list[Any] = []
    try:
        futures = [
            client.submit(simulate_batch, text, filename, i, t, k, pure=False) for i, t, k in jobs
        ]
        for fut in as_completed(futures):
            yield fut.result()
    except BaseException:
        # Ctrl-C or an error: cancel the rest; the workers' shutdown chatter is not news
        logging.getLogger("distributed").setLevel(logging.ERROR)
        client.cancel(futures)
        raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
