"""Which closed loop flies which run: the staged loop (:func:`mfcbench.sim.loop.run_batch`, one
run after another) or the vectorised loop (:mod:`mfcbench.sim.vector_loop`, blocks of runs in
lock-step with the plant's RK4 step computed for every lane at once). Both give every run's
metrics and history bit for bit the same (tests/test_vector_loop.py), so the choice is a matter
of speed only.

The rule of ``layout="auto"``: the runs the vectorised loop takes
(:func:`mfcbench.sim.vector_loop.vector_support`) are grouped by step count, dt and rotor
count; a group of at least :data:`VECTOR_MIN_RUNS` runs goes to the vectorised loop in blocks of
:data:`VECTOR_BLOCK` lanes, every other run to the staged loop. Measured with
benchmarks/bench_layout.py (the six controllers of bench_study.py in turn, X4, full model, wind,
1 kHz; ns of CPU per vehicle-step, one thread, best of 3 alternating rounds on the shared 2-core
AVX-512 machine)::

    runs  staged  vb1  vb2  vb4  vb8  vb16
       1     892  659  981  701  1203  1875
       2     868  671  639  498   799  1044
       3     879  661  741  408   593   776
       4     837  660  618  363   497   695
       8    1270  920  910  374   367   527
      16     964  778  816  413   408   405
      32    1159  790  702  426   405   528

The vectorised loop is the faster from one run on (one lane: its stages called on fixed-size
lane arrays cost less than the staged loop's general path), and blocks of 4 lanes are the best
or within noise of it at every group size from 2 runs (8 and 16 lanes only match them from 8
and 16 runs, and waste their empty lanes below). One block size for every group: each (rotor
count, block size) is a compiled kernel of its own (about 25 s of CPU, cached on disk), so one
size keeps that to one kernel per rotor count; a block of 1 would gain 6 % on lone runs only.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

if TYPE_CHECKING:
    from .batch import RunSpec

__all__ = ["LAYOUTS", "VECTOR_BLOCK", "VECTOR_MIN_RUNS", "Layout", "route_runs", "vector_block"]

Layout = Literal["auto", "vector", "staged"]
#: The layouts :func:`mfcbench.sim.batch.simulate_runs` takes.
LAYOUTS: tuple[str, ...] = ("auto", "vector", "staged")

#: Lanes per block of the vectorised loop chosen by simulate_runs.
VECTOR_BLOCK = 4
#: Fewest runs of one group that ``layout="auto"`` sends to the vectorised loop.
VECTOR_MIN_RUNS = 1


def vector_block(n_runs: int) -> int:
    """The block size for a group of ``n_runs`` runs: :data:`VECTOR_BLOCK` for any n (one size,
    one compiled kernel per rotor count)."""
    return VECTOR_BLOCK


def route_runs(specs: Sequence[RunSpec], layout: Layout) -> list[tuple[list[int], int]]:
    """Groups of run indices with the block size of the vectorised loop that flies them, 0 for
    the staged loop (one group of every run it flies, last). ``"staged"``: every run to the
    staged loop; ``"vector"``: every run the vectorised loop takes to it, whatever the group's
    size; ``"auto"``: only groups of at least :data:`VECTOR_MIN_RUNS` runs."""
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
            out.append((idx, vector_block(len(idx))))
        else:
            staged.extend(idx)
    if staged:
        out.append((sorted(staged), 0))
    return out
