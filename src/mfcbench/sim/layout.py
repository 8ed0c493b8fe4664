"""Which closed loop flies which run: the staged loop (:func:`mfcbench.sim.loop.run_batch`, one
run after another) or the vectorised loop (:mod:`mfcbench.sim.vector_loop`, blocks of runs in
lock-step with the plant's RK4 step computed for every lane at once). Both give every run's
metrics and history bit for bit the same (tests/test_vector_loop.py), so the choice is a matter
of speed only.

The rule of ``layout="auto"``: the runs the vectorised loop takes
(:func:`mfcbench.sim.vector_loop.vector_support`) are grouped by step count, dt and rotor
count; a group of at least :data:`VECTOR_MIN_RUNS` runs goes to the vectorised loop in blocks
of :data:`VECTOR_BLOCK` lanes, the last one part-filled when the group is not a multiple of it
(:func:`vector_blocks`); every other run, a lone run of its group included, goes to the staged
loop. A lone run would be about 20 % faster in a block of one lane (below; ``layout="vector"``
flies it there), but that is one more kernel per rotor count to compile on a machine's first
run (about 25-50 s of CPU each), and the staged loop's kernel is compiled anyway (it flies
every run the vectorised loop does not take). Measured with benchmarks/bench_layout.py (the
six controllers of bench_study.py in turn, X4, full model, wind, 1 kHz, 30 s; ns of CPU per
vehicle-step, one thread, best of 2 alternating rounds on the shared 2-core AVX-512 machine;
"split" was the earlier rule: whole blocks of 4 and the rest in blocks of one lane), before
the vectorised loop parked its empty lanes::

    runs  staged   vb1   vb2   vb4    vb8   vb16  split
       1     762   603  5189  5203  10010  19955    624
       2     841   787   755  3033   5298  10033    695
       3     806   728   842  2049   3657   6906    591
       4     758   576   563   358   1551   3859    349
       6     750   625   585   390   1090   2718    439
       8     824   615   584   369    366   1513    356
      16     767   642   629   357    360    364    360

and after (lanes past the batch or diverged restart from their run's start state at every
step; same benchmark, load 2)::

    runs  staged   vb1   vb2   vb4    vb8   vb16  split
       1     900   775  1216  1124   1595   2200    636
       3     718   609   715   418    549    964    666
       6     728   632   627   442    402    562    449

The vectorised loop is the faster from one run on (one lane: about 20 % less CPU than the
staged loop), full blocks of 4 lanes halve the staged loop's time and match blocks of 8 and 16
(AVX-512 gains nothing over 4 lanes here). Before parking, a part-filled block was a trap on
long runs: its empty lanes were integrated with no rotor command, and after some seconds of
flight their decaying numbers became subnormal (every vector instruction on them then takes a
microcode assist): the whole block cost about 5 us per step against 1.4 us when full. Parked,
an empty lane costs only its share of the block's arithmetic, so a part-filled last block beats
blocks of one lane (3 runs: 418 against 666 ns). One compiled kernel per rotor count under
``auto`` (each (rotor count, block size) is a kernel of its own, cached on disk).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

if TYPE_CHECKING:
    from .run_spec import RunSpec

__all__ = ["LAYOUTS", "VECTOR_BLOCK", "VECTOR_MIN_RUNS", "Layout", "route_runs", "vector_blocks"]

Layout = Literal["auto", "vector", "staged"]
#: The layouts :func:`mfcbench.sim.batch.simulate_runs` takes.
LAYOUTS: tuple[str, ...] = ("auto", "vector", "staged")

#: Lanes per block of the vectorised loop chosen by simulate_runs.
VECTOR_BLOCK = 4
#: Fewest runs of one group that ``layout="auto"`` sends to the vectorised loop.
VECTOR_MIN_RUNS = 2


def vector_blocks(n_runs: int) -> list[tuple[int, int]]:
    """How a group of ``n_runs`` runs is split for the vectorised loop: (runs, block size)
    parts: one run in a block of one lane, more in blocks of :data:`VECTOR_BLOCK` lanes, the
    last part-filled (its empty lanes parked: above)."""
    if n_runs <= 0:
        return []
    return [(n_runs, 1 if n_runs == 1 else VECTOR_BLOCK)]


def route_runs(specs: Sequence[RunSpec], layout: Layout) -> list[tuple[list[int], int]]:
    """Groups of run indices with the block size of the vectorised loop that flies them, 0 for
    the staged loop (one group of every run it flies, last). ``"staged"``: every run to the
    staged loop; ``"vector"``: every run the vectorised loop takes to it, whatever the group's
    size; ``"auto"``: only groups of at least :data:`VECTOR_MIN_RUNS` runs. A group is split
    into whole blocks (:func:`vector_blocks`)."""
    if layout == "staged":
        return [(list(range(len(specs))), 0)]
    from .vector_loop import vector_support  # it imports simulate_runs' module

    groups: dict[tuple[int, float, int], list[int]] = {}
    staged: list[int] = []
    for i, s in enumerate(specs):
        if vector_support(s) is None:
            groups.setdefault((s.n_steps, s.dt_s, s.plant.airframe.n_rotors), []).append(i)
        else:
            staged.append(i)
    out: list[tuple[list[int], int]] = []
    for idx in groups.values():
        if layout == "vector" or len(idx) >= VECTOR_MIN_RUNS:
            start = 0
            for n, block in vector_blocks(len(idx)):
                out.append((idx[start : start + n], block))
                start += n
        else:
            staged.extend(idx)
    if staged:
        out.append((sorted(staged), 0))
    return out
