"""Vectorised open-loop integration of a batch of vehicles: the full model (eqs. 1-10) with RK4.

The open-loop batch kernel: :func:`batch_kernel` integrates B vehicles held as structure of
arrays, vehicles innermost: parameters ``pb`` (NBP, B), rotor table ``rb`` (nmax, NBR, B), state
``x`` (NX, B) with NX = 13 + nmax, commands ``cmd`` (K, nmax, B), disturbances ``dist``
(K, ND, B), recorded states ``out`` (rows, NX, B).

- the batch is cut into blocks of :data:`BLOCK` vehicles; each block is copied into one
  scratch array of fixed shape (rows, BLOCK) (:mod:`mfcbench.dynamics.block_layout`) that stays
  in the L1/L2 cache for every step, and stepped by the block RK4 step
  (:mod:`mfcbench.dynamics.block_rk4`), 8 vehicles per instruction (AVX-512);
- the rotor count is a compile-time constant (one compiled kernel per nmax, a closure over
  plain ints, cached on disk); the kernel runs without numba's reference counting (its scratch
  comes from the caller);
- runs of blocks go to threads of this process (the kernel releases the GIL); a vehicle's
  numbers do not depend on its block, its lane, the batch size or the thread count (no
  reduction across vehicles).

The results equal :func:`mfcbench.dynamics.model.rk4_step` bit for bit (up to the sign of
zeros). This module also re-exports the block layout and the block RK4 step, which the
vectorised closed loop (:mod:`mfcbench.sim.vector_loop`) reads from here.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from .._jit import LEAF_OPTIONS, cache_closure
from .block_layout import *  # noqa: F403 (every row name, read as batch.* by the closed loop)
from .block_layout import BLOCK, NBP, NBR, scratch_layout, scratch_rows
from .block_rk4 import MAX_ROTORS, make_rk4_block, make_rk4_parts
from .indices import ND, NX_BODY

# the block layout and the block RK4 step are re-exported here: the vectorised closed loop
# (mfcbench.sim.vector_loop, vector_stages) reads them as batch.*

__all__ = [
    "BLOCK",
    "MAX_ROTORS",
    "NBP",
    "NBR",
    "BatchKernel",
    "batch_kernel",
    "make_rk4_block",
    "make_rk4_parts",
    "scratch_layout",
    "scratch_rows",
]


# the kernels compile with LEAF_OPTIONS, without reference counting (numba's NRT): nothing here
# allocates, and NRT's calls inside the vehicle loop would stop LLVM from vectorising it (as in
# mfcbench._jit.leaf_kernel)
def _make(nr: int) -> Any:
    """The batch kernel for vehicles with at most ``nr`` rotors (nr a compile-time constant)."""
    vb = BLOCK
    nx = NX_BODY + nr
    s_x, s_xs, _, s_p, s_r, s_c, s_d = scratch_layout(nr)
    rk4_block = make_rk4_block(nr, vb)

    @numba.njit(**LEAF_OPTIONS)
    def blocks(pb, rb, x, cmd, dist, dt, substeps, stride, out, first, last, s):
        """Integrate the vehicles of blocks first .. last - 1 (block c: vehicles c BLOCK ..
        c BLOCK + BLOCK - 1; lanes past the batch repeat its last vehicle, not written back)."""
        nb = x.shape[1]
        # s (ns vb,): the block's scratch, row r of vehicle j at r vb + j
        for blk in range(first, last):
            j0 = blk * vb
            nj = min(vb, nb - j0)
            for j in range(vb):
                b = min(j0 + j, nb - 1)
                for k in range(nx):
                    s[(s_x + k) * vb + j] = x[k, b]
                    s[(s_xs + k) * vb + j] = x[k, b]
                for k in range(NBP):
                    s[(s_p + k) * vb + j] = pb[k, b]
                for i in range(nr):
                    for k in range(NBR):
                        s[(s_r + i * NBR + k) * vb + j] = rb[i, k, b]
            for j in range(nj):
                for k in range(nx):
                    out[0, k, j0 + j] = s[(s_x + k) * vb + j]
            n = 0
            row = 1
            for kk in range(cmd.shape[0]):
                for j in range(vb):
                    b = min(j0 + j, nb - 1)
                    for i in range(nr):
                        s[(s_c + i) * vb + j] = cmd[kk, i, b]
                    for k in range(ND):
                        s[(s_d + k) * vb + j] = dist[kk, k, b]
                for _ in range(substeps):
                    rk4_block(s, dt)
                    n += 1
                    if n % stride == 0:
                        for j in range(nj):
                            for k in range(nx):
                                out[row, k, j0 + j] = s[(s_x + k) * vb + j]
                        row += 1
            for j in range(nj):
                for k in range(nx):
                    x[k, j0 + j] = s[(s_x + k) * vb + j]

    return blocks


class BatchKernel:
    """The compiled batch integrator for rotor tables of ``nr`` slots (see :func:`batch_kernel`)."""

    def __init__(self, nr: int) -> None:
        self.nr = nr
        # keyed on the closure's code, not on numba's per-process pickle of it
        self.blocks = cache_closure(_make(nr))
        self.scratch_rows = scratch_rows(nr)

    def __call__(
        self,
        pb: NDArray[np.float64],
        rb: NDArray[np.float64],
        x: NDArray[np.float64],
        cmd: NDArray[np.float64],
        dist: NDArray[np.float64],
        dt: float,
        substeps: int,
        stride: int,
        out: NDArray[np.float64],
        threads: int | None = None,
    ) -> None:
        """Integrate x (13 + nr, B) in place over K = cmd.shape[0] command rows, each held
        ``substeps`` RK4 steps of dt [s]; x0 and every ``stride``-th state go to out
        (1 + K substeps / stride, 13 + nr, B). The blocks are shared out in contiguous runs
        among ``threads`` threads (default: numba.get_num_threads()); the kernel releases the
        GIL, so they run in parallel in this process."""
        nblocks = (x.shape[1] + BLOCK - 1) // BLOCK
        nt = max(1, min(threads or numba.get_num_threads(), nblocks))
        args = (pb, rb, x, cmd, dist, float(dt), int(substeps), int(stride), out)
        cuts = [nblocks * t // nt for t in range(nt + 1)]

        def work(t: int) -> None:
            scratch = np.empty(self.scratch_rows * BLOCK)
            self.blocks(*args, cuts[t], cuts[t + 1], scratch)

        if nt == 1:
            work(0)
            return
        with ThreadPoolExecutor(nt) as pool:
            list(pool.map(work, range(nt)))


_CACHE: dict[int, BatchKernel] = {}


def batch_kernel(nr: int) -> BatchKernel:
    """The batch integrator for rotor tables of ``nr`` slots (compiled once per nr and cached
    on disk): ``kernel(pb, rb, x, cmd, dist, dt, substeps, stride, out, threads=None)``."""
    if not 1 <= nr <= MAX_ROTORS:
        raise ValueError(f"the batch kernel takes 1 to {MAX_ROTORS} rotors (got {nr})")
    if nr not in _CACHE:
        _CACHE[nr] = BatchKernel(nr)
    return _CACHE[nr]
