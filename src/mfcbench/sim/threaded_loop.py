"""Calling a closed-loop kernel over a packed batch from a pool of threads: the batch cut into
contiguous chunks of whole blocks of runs (the compiled loops release the GIL), and the
exceptions raised inside plug-in steps, which numba reports as unraisable, collected in run
order. A run's numbers do not depend on its chunk."""

from __future__ import annotations

import sys
import threading
import warnings
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from typing import Any

from numba import NumbaExperimentalFeatureWarning

from .batch_arrays import SHARED_ARGS


def _chunks(nb: int, threads: int, block: int = 1) -> list[tuple[int, int]]:
    """Contiguous chunks of runs [i0, i1): one for one thread, else about four per thread
    (threads take the next chunk when done, which balances runs that stop early), each a whole
    number of blocks of ``block`` runs but the last (the vectorised loop's blocks stay full)."""
    if threads <= 1 or nb <= block:
        return [(0, nb)]
    size = max(1, -(-nb // (4 * threads)))
    size = -(-size // block) * block
    return [(i, min(i + size, nb)) for i in range(0, nb, size)]


def call_loop(
    threads: int, loop: Callable[..., None], args: tuple[Any, ...], block: int = 1
) -> list[str]:
    """The loop over the batch, in chunks of whole blocks of runs on ``threads`` threads (a
    run's numbers do not depend on its chunk: each run seeds its own generator state and
    resets its scratch). Returns the messages of the exceptions raised inside plug-in steps, in
    run order (numba reports them as unraisable, in the thread that ran the run)."""
    nb = int(args[0].shape[0])
    chunks = _chunks(nb, threads, block)
    caught: list[list[str]] = [[] for _ in range(len(chunks) + 1)]  # per chunk, then others
    local = threading.local()

    def one(c: int) -> None:
        i0, i1 = chunks[c]
        part = tuple(a if k in SHARED_ARGS else a[i0:i1] for k, a in enumerate(args))
        local.chunk = c
        try:
            loop(*part)
        finally:
            local.chunk = None

    def hook(info: Any) -> None:
        exc = info.exc_value
        c = getattr(local, "chunk", None)
        caught[c if c is not None else len(chunks)].append(
            f"{type(exc).__name__}: {exc}" if exc is not None else "exception"
        )

    with _unraisable_hook(hook), warnings.catch_warnings():
        # first-class function arguments are an experimental numba feature: its warning is
        # not for our users
        warnings.simplefilter("ignore", NumbaExperimentalFeatureWarning)
        if len(chunks) == 1:
            one(0)
        else:
            pool = ThreadPoolExecutor(max_workers=min(threads, len(chunks)))
            try:
                for f in [pool.submit(one, c) for c in range(len(chunks))]:
                    f.result()
            except BaseException:
                # an error or Ctrl-C: the chunks not started are dropped (those running end
                # with their chunk: a compiled loop cannot be interrupted)
                pool.shutdown(wait=False, cancel_futures=True)
                raise
            pool.shutdown()
    return [m for part in caught for m in part]


@contextmanager
def _unraisable_hook(hook: Callable[[Any], None]) -> Iterator[None]:
    """``sys.unraisablehook`` set to ``hook`` for the duration of the block."""
    previous = sys.unraisablehook
    sys.unraisablehook = hook
    try:
        yield
    finally:
        sys.unraisablehook = previous
