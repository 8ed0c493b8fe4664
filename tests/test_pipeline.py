"""The kernels' compiler pipeline (mfcbench._pipeline): numba's, with an IR inliner that builds
each inlined callee once per process and gives the same code as numba's own."""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np
from numba.core import event

from mfcbench._jit import OPTIONS, inline_leaf


def _make(scale: float) -> tuple[Any, Any]:
    @inline_leaf
    def inner(x):  # a closure with branches: free variable, several blocks
        return scale * x * x if x > 0.0 else -math.sqrt(-x) / scale

    @inline_leaf
    def middle(x, y):
        return inner(x) + inner(y) - inner(x * y)

    def outer(a, b):
        return middle(a, b) - 0.5 * middle(b, a) + inner(a)

    return inner, outer


def test_an_inlined_callee_is_built_once_and_computes_what_numba_default_computes() -> None:
    inner, outer = _make(1.5)
    built: list[str] = []

    class Count(event.Listener):
        def on_start(self, ev: event.Event) -> None:
            if ev.data["name"].startswith("translate_bytecode"):
                built.append(ev.data["qualname"])

        def on_end(self, ev: event.Event) -> None:
            pass

    with event.install_listener("numba:run_pass", Count()):
        ours = numba.njit(**OPTIONS)(outer)
        ours(1.0, 2.0)
    # inner has 8 call sites once middle is inlined (3 per middle, 2 middles, 1 direct): numba's
    # inliner translates it at each, this one once per process
    assert built.count(inner.py_func.__qualname__) == 1
    default = numba.njit(error_model="numpy")(outer)
    for a, b in [(1.0, 2.0), (-3.0, 0.25), (0.0, -0.0), (-1e-300, 7.0), (np.nan, 1.0)]:
        x, y = ours(a, b), default(a, b)
        assert x == y or (math.isnan(x) and math.isnan(y))
        py = outer(a, b)
        assert x == py or (math.isnan(x) and math.isnan(py))
