"""Compile the closed-loop kernels that a scenario's runs need, once per machine, before a job.

``mfcbench warm-up [SCENARIO]``: on a cluster node or in a CI image, the first run of a study
would otherwise spend its first half-minute compiling (numba, :mod:`mfcbench.sim.warmup`) in
every worker; afterwards each process loads the kernels from numba's cache.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

__all__ = ["DEFAULT_WARM_UP", "WarmedUp", "warm_up_scenario"]

#: Without a scenario: an X4 with ideal sensing and one with realistic sensors and an EKF.
DEFAULT_WARM_UP = """\
name: warm-up
seed: 1
airframe: {preset: X4, params: os4}
simulation: {dt_s: 0.001, duration_s: 1.0}
reference:
  position: {kind: hover, point_m: [0, 0, 1]}
controllers:
  - {name: PID, kind: pid, dt_s: 0.005}
cases:
  - name: ideal sensing
  - name: EKF
    sensors: {imu: {preset: icm42688}, position: {preset: vicon}, heading: {preset: mocap-yaw}}
    estimation: {kind: ekf}
"""


@dataclass(frozen=True)
class WarmedUp:
    """One warm-up: the kernels (their names), whether they were in the cache already, and
    the seconds it took."""

    kernels: list[str]
    cached: bool
    seconds: float


def warm_up_scenario(
    scenario: Any | None = None,
    progress: Callable[[WarmedUp], None] | None = None,
    missing_only: bool = False,
) -> list[WarmedUp]:
    """Compile (or load) the kernels that ``scenario``'s runs call (None: the
    :data:`DEFAULT_WARM_UP` scenario's). The runner flies a case's runs in batches, and a
    batch's kernel holds the stages any of its runs has: the kernels of each single run and of
    each whole case, one warm-up (:func:`mfcbench.sim.warmup.warm_up`) per set of them that
    holds a kernel no earlier one did. ``missing_only``: only the sets not in the cache
    already (the runner, before local workers start: none of them then compiles)."""
    from .._jit import compile_lock
    from ..scenario import build_spec, loads_scenario, plan_tasks
    from ..sim.warmup import kernel_names, kernels_cached, warm_up

    if scenario is None:
        scenario = loads_scenario(DEFAULT_WARM_UP, "<warm-up>")
    cases: dict[str, list[Any]] = {}
    for task in plan_tasks(scenario):
        if task.sample == 0:  # the samples of a (case, controller) fly the same kernels
            cases.setdefault(task.case, []).append(build_spec(scenario, task))
    batches: dict[tuple[str, ...], list[Any]] = {}
    named: set[str] = set()
    for specs in cases.values():
        for batch in [[s] for s in specs] + ([specs] if len(specs) > 1 else []):
            names = kernel_names(batch)
            if not named.issuperset(names):  # a kernel no earlier warm-up compiles
                batches[tuple(names)] = batch
                named.update(names)
    done: list[WarmedUp] = []
    with compile_lock():  # another process warming up at once waits, then finds them cached
        for kernels, batch in batches.items():
            t0 = time.perf_counter()
            cached = kernels_cached(batch)
            if cached and missing_only:
                continue
            warm_up(batch)
            done.append(WarmedUp(list(kernels), cached, time.perf_counter() - t0))
            if progress is not None:
                progress(done[-1])
    return done
