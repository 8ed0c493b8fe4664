"""The measurement behind simulate_runs' choice of closed loop (mfcbench.sim.layout): CPU time
per vehicle-step of the staged loop and of the vectorised loop with blocks of 1, 2, 4, 8 and
16 lanes, and of the split simulate_runs makes (mfcbench.sim.layout.vector_blocks), for groups
of n runs (the six controllers of bench_study.py in turn, X4, full model, wind, 1 kHz, 30 s by
default: unparked, the empty lanes of a part-filled block slowed it down only once their rotor
speeds had decayed into subnormal numbers), one thread, the kernels alone on arrays
packed once, each variant in turn per round (A/B alternating: the machine is shared), best of
the rounds.

    python benchmarks/bench_layout.py [duration_s] [n,n,...]
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bench_study

from mfcbench.sim.batch import RunSpec, simulate_runs
from mfcbench.sim.batch_arrays import SHARED_ARGS
from mfcbench.sim.layout import vector_blocks
from mfcbench.sim.loop import run_batch
from mfcbench.sim.vector_loop import vector_loop

BLOCKS = (1, 2, 4, 8, 16)
OUTPUTS = (23, 24, 29)  # out_metrics, out_hist, out_status: fresh for every call


def _packed(specs: list[RunSpec]) -> tuple[Any, ...]:
    captured: list[tuple[Any, ...]] = []
    simulate_runs(specs, threads=1, loop=lambda *a: captured.append(a))
    return captured[0]


def _fresh(args: tuple[Any, ...]) -> tuple[Any, ...]:
    return tuple(np.zeros_like(a) if k in OUTPUTS else a for k, a in enumerate(args))


def _split(args: tuple[Any, ...]) -> None:
    """The vectorised loop on the parts simulate_runs makes of one group (vector_blocks)."""
    start = 0
    for n, block in vector_blocks(int(args[0].shape[0])):
        part = tuple(a if k in SHARED_ARGS else a[start : start + n] for k, a in enumerate(args))
        vector_loop(*part, threads=1, block=block)
        start += n


def run(duration: float = 30.0, sizes: tuple[int, ...] = (1, 2, 3, 4, 6, 8, 16),
        rounds: int = 2) -> dict[int, dict[str, float]]:  # fmt: skip
    base = bench_study.specs(duration)
    warm = _packed(bench_study.specs(0.05))
    run_batch(*_fresh(warm))  # compile or load every kernel first
    for vb in BLOCKS:
        vector_loop(*_fresh(warm), threads=1, block=vb)
    variants: dict[str, Callable[[tuple[Any, ...]], None]] = {"staged": lambda a: run_batch(*a)}
    for vb in BLOCKS:
        variants[f"vb{vb}"] = lambda a, vb=vb: vector_loop(*a, threads=1, block=vb)
    variants["split"] = _split
    out: dict[int, dict[str, float]] = {}
    for n in sizes:
        specs = [base[i % len(base)] for i in range(n)]
        args = _packed(specs)
        steps = n * specs[0].n_steps
        best = dict.fromkeys(variants, np.inf)
        for _ in range(rounds):
            for name, fn in variants.items():
                a = _fresh(args)
                c0 = time.process_time()
                fn(a)
                best[name] = min(best[name], time.process_time() - c0)
        out[n] = {k: v / steps * 1e9 for k, v in best.items()}
    return out


if __name__ == "__main__":
    duration = float(sys.argv[1]) if len(sys.argv) > 1 else 30.0
    sizes = tuple(int(x) for x in sys.argv[2].split(",")) if len(sys.argv) > 2 else None
    res = run(duration, sizes) if sizes else run(duration)
    print("ns of CPU per vehicle-step (one thread)")
    print("runs  " + "  ".join(f"{k:>6}" for k in next(iter(res.values()))))
    for n, row in res.items():
        print(f"{n:>4}  " + "  ".join(f"{v:6.0f}" for v in row.values()))
