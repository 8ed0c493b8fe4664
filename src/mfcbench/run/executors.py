"""Where batches run: in this process, in local processes, or on a Dask cluster.

Every executor runs the same pure function :func:`simulate_batch` on the same batches; results
depend only on the run tasks (seeds come from the run identity), never on the executor, the
number of workers or the completion order.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Literal

import numpy as np

ExecutorName = Literal["serial", "process", "dask"]

__all__ = ["BatchOutput", "ExecutorName", "run_batches", "simulate_batch"]


@dataclass
class BatchOutput:
    """Results of one batch: per task, the metric vector and the history (or None)."""

    batch_index: int
    run_ids: list[str]
    metrics: list[list[float]]
    histories: list[np.ndarray | None]
    seconds: float


@lru_cache(maxsize=4)
def _scenario(text: str, filename: str) -> Any:
    from ..scenario import loads_scenario

    return loads_scenario(text, filename)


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
    results = simulate_runs(specs)
    return BatchOutput(
        batch_index=batch_index,
        run_ids=[t.run_id for t in tasks],
        metrics=[r.metrics.tolist() for r in results],
        histories=[
            r.history if keep else None for r, keep in zip(results, keep_history, strict=True)
        ],
        seconds=time.perf_counter() - t0,
    )


Job = tuple[int, Sequence[Any], Sequence[bool]]


def run_batches(
    text: str,
    filename: str,
    jobs: Sequence[Job],
    *,
    executor: ExecutorName = "process",
    workers: int | None = None,
    address: str | None = None,
    on_result: Callable[[BatchOutput], None],
) -> None:
    """Run every job and call ``on_result`` in the main process as each one finishes."""
    if not jobs:
        return
    if executor == "serial":
        for index, tasks, keep in jobs:
            on_result(simulate_batch(text, filename, index, tasks, keep))
        return
    if executor == "process":
        n = workers or os.cpu_count() or 1
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(n, len(jobs)), mp_context=ctx) as pool:
            pending = {pool.submit(simulate_batch, text, filename, i, t, k) for i, t, k in jobs}
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    on_result(fut.result())
        return
    if executor == "dask":
        for out in _dask(text, filename, jobs, workers, address):
            on_result(out)
        return
    raise ValueError(f"unknown executor {executor!r} (serial, process, dask)")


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
        cluster = LocalCluster(
            n_workers=workers or os.cpu_count() or 1,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
        )
        client = Client(cluster)
    else:
        client = Client(address)
    try:
        futures = [
            client.submit(simulate_batch, text, filename, i, t, k, pure=False) for i, t, k in jobs
        ]
        for fut in as_completed(futures):
            yield fut.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
