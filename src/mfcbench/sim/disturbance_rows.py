"""Each run's disturbance rows, read by the closed-loop kernels where they lie.

A run brings its disturbances as a (K, ND) array, one row per controller sample
(:class:`mfcbench.sim.run_spec.RunSpec`'s ``dist``: wind [m/s, R_E], force [N, R_E], torque
[N m, R_B]). Packing a batch's arrays into one (B, K, ND) array copied every row before each
batch: 144 MB and about 55 ms for the 1,000 runs of 4 s at 500 Hz of benchmarks/
bench_vector_loop.py, 5 % of that batch's time, spent on memory traffic and the new array's
page faults. The kernels read each run's own array instead, through a table of addresses:

    at (B, 2) int64: at[b, AT_ADDRESS] the address of run b's rows (C order, float64),
                     at[b, AT_ROWS] how many rows it has (0: no disturbances)

and a row past a run's last is zeros, as the packed array's padding was: the same numbers.
The table keeps the arrays it points into alive (its base holds them), and so does every
slice of it (the threaded loop's chunks). Compiled, an entry is one load from its address (an
LLVM intrinsic); as pure Python (``NUMBA_DISABLE_JIT=1``) a ctypes read of the same address.
The table is for the process that made it: addresses mean nothing in another.
"""

from __future__ import annotations

import ctypes
from collections.abc import Sequence
from typing import Any

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic
from numpy.typing import NDArray

from .._jit import inlined_kernel
from ..dynamics import indices as ix

__all__ = ["AT_ADDRESS", "AT_ROWS", "disturbance_row", "disturbance_rows"]

AT_ADDRESS, AT_ROWS = 0, 1
_ND = ix.ND
_ITEM = 8  # bytes of a float64


if numba.config.DISABLE_JIT:  # type: ignore[attr-defined]  # pure Python (mfcbench._jit)

    def _load_f64(address):
        """The float64 stored at byte ``address`` (an integer)."""
        return ctypes.c_double.from_address(int(address)).value

else:

    @intrinsic
    def _load_f64(typingctx, address):
        """The float64 stored at byte ``address`` (an integer)."""
        if not isinstance(address, types.Integer):
            return None

        def codegen(context, builder, signature, args):
            pointer = builder.inttoptr(args[0], ir.DoubleType().as_pointer())
            return builder.load(pointer)

        return types.float64(address), codegen


@inlined_kernel
def disturbance_row(at, b, j, out, first, stride):
    """Run b's disturbance row j (RunSpec.dist's units) into out[first + k stride], k < ND;
    zeros past the run's rows."""
    if j < at[b, AT_ROWS]:
        address = at[b, AT_ADDRESS] + _ITEM * _ND * j
        for k in range(_ND):
            out[first + k * stride] = _load_f64(address + _ITEM * k)
    else:
        for k in range(_ND):
            out[first + k * stride] = 0.0


class _Owner(np.ndarray):
    """The table's storage, which holds the arrays it points into (``arrays``): the base of
    the plain array the kernels get. It owns its memory, so that numpy's views of views keep
    it as their base (numpy skips a base that owns no memory and is of another type)."""

    arrays: list[NDArray[np.float64]]


def disturbance_rows(dists: Sequence[Any], samples: int) -> NDArray[np.int64]:
    """The table ``at`` (B, 2) of ``dists`` (each run's (K, ND) rows or None), of which the
    kernels read at most ``samples`` rows. An array that is not C-ordered float64 is converted
    (a copy of that run's rows only)."""
    owner = _Owner((len(dists), 2), dtype=np.int64)
    owner[:] = 0
    owner.arrays = []
    for b, d in enumerate(dists):
        if d is None:
            continue
        rows = np.ascontiguousarray(d, dtype=np.float64)
        if rows.ndim != 2 or rows.shape[1] != _ND:
            raise ValueError(
                f"dist must be a (K, {_ND}) array of disturbance rows, got shape {rows.shape}"
            )
        owner.arrays.append(rows)
        owner[b, AT_ADDRESS] = rows.ctypes.data
        owner[b, AT_ROWS] = min(rows.shape[0], samples)
    at: NDArray[np.int64] = owner.view(np.ndarray)
    return at
