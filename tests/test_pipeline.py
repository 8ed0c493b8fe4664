"""The kernels' compiler pipeline (mfcbench._pipeline): numba's, with an IR inliner that builds
each inlined callee once per process and gives the same code as numba's own, and a
lowering that lets LLVM inline marked kernels."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path
from typing import Any

import numba
import numpy as np
from numba.core import event

from mfcbench._jit import OPTIONS, inline_leaf, inlined_kernel, leaf_kernel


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


def _calls_of(dispatcher: Any, callee: str) -> int:
    """How many call instructions of ``callee`` (a name part) the optimised LLVM IR of the
    compiled ``dispatcher`` (its one signature) holds."""
    (llvm,) = dispatcher.inspect_llvm().values()
    return sum(1 for line in llvm.splitlines() if " call " in line and callee in line)


_BODY = """
import math


def {name}(x, v):  # large enough that LLVM's heuristics do not inline it of themselves
    acc = 0.0
    for i in range(v.shape[0]):
        a = x * v[i]
        for k in range(8):
            a = math.sin(a + k + 0.5) * (1.25 + k % 3) if a > k % 5 - 2.0 else math.cos(a) - k
        acc += a / (1.0 + i)
        v[i] = acc
    return acc
"""


def test_a_marked_kernel_is_inlined_by_llvm_and_computes_the_same(tmp_path: Path) -> None:
    # two copies of one stage in a fresh module (its cache too: numba's cache key of a kernel
    # does not hold the mark, an edit of its source file does)
    (tmp_path / "stages_for_inlining.py").write_text(
        _BODY.format(name="plain_stage") + _BODY.format(name="marked_stage")
    )
    spec = importlib.util.spec_from_file_location(
        "stages_for_inlining", tmp_path / "stages_for_inlining.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)

    def make(stage: Any) -> Any:
        def caller(x, v):
            return stage(x, v) - 0.5 * stage(2.0 * x, v)

        return numba.njit(**OPTIONS)(caller)

    called = make(leaf_kernel(module.plain_stage))
    inlined = make(inlined_kernel(module.marked_stage))
    for x in (0.3, -2.0, 7.5):
        v = [np.linspace(-1.0, 3.0, 9) for _ in range(3)]
        expected = module.plain_stage(x, v[2]) - 0.5 * module.plain_stage(2.0 * x, v[2])
        assert inlined(x, v[0]) == called(x, v[1]) == expected
        assert np.array_equal(v[0], v[1]) and np.array_equal(v[0], v[2])
    # the plain kernel is called at both sites; the marked one has no call left
    assert _calls_of(called, "plain_stage") == 2
    assert _calls_of(inlined, "marked_stage") == 0
