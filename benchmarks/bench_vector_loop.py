"""Closed-loop throughput of the vectorised loop (mfcbench.sim.vector_loop) against the staged loop.

(a) a batch of 1,000 runs of the SMC-MFC cascade (controller at 200 Hz, finite-difference
estimator), full model with every effect, X4 with OS4 parameters, 1 kHz RK4, 3 m/s wind, circle
reference: vehicle-steps per second of CPU time (per core); target 2 million.
(b) like for like with RotorPy (bench_rotorpy: Crazyflie, aerodynamics on, no gyroscopic moment,
500 Hz): the PID cascade at 500 Hz with the controller at every step, 1 m/s wind, a batch of
1,000 and one vehicle; target 2,000 x RotorPy's steps/s.
Best of a few repetitions, CPU time of this process (NUMBA_NUM_THREADS=1 from run.py): the
machine is shared, so wall-clock figures would measure the neighbours."""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))

from control_helpers import controller
from mfcbench import Effects, Plant, make_airframe
from mfcbench.control.config import ChannelGains, ControllerConfig
from mfcbench.metrics import M_DIVERGED
from mfcbench.references import Circle, Trajectory3D, YawRate
from mfcbench.sim.batch import RunResult, RunSpec, simulate_runs
from mfcbench.sim.vector_loop import simulate_runs_vector, vector_loop

TARGET_BATCH = 2_000_000
TARGET_RATIO = 2_000


def specs(case: str, n: int, duration: float) -> list[RunSpec]:
    """n copies (different wind) of the benchmark run of ``case`` ("smc_mfc" or "pid500")."""
    if case == "smc_mfc":
        plant = Plant(make_airframe("X4"), effects=Effects())
        cfg = controller("smc_mfc", dt_s=0.005)
        dt, wind0 = 1e-3, 3.0
    else:
        plant = Plant(make_airframe("X4", "crazyflie"), effects=Effects(gyroscopic=False))
        # the README's PID bandwidths (the control_helpers ones are too fast for its motors)
        bw = {"x": 1.5, "y": 1.5, "z": 1.5, "phi": 8.0, "theta": 8.0, "psi": 4.0}
        gains = {ch: ChannelGains.from_bandwidth(w) for ch, w in bw.items()}
        cfg = ControllerConfig(name="PID", kind="pid", gains=gains, dt_s=0.002)
        dt, wind0 = 2e-3, 1.0
    ref = Trajectory3D(Circle((0, 0, 1), 0.5, 8.0, ramp_time=2.0), YawRate(0.2))
    k = round(duration / cfg.dt_s) + 1
    out = []
    for b in range(n):
        dist = np.zeros((k, 9))
        dist[:, 0] = wind0 * (1.0 + 0.1 * (b % 7))
        out.append(
            RunSpec(plant, cfg, ref, duration_s=duration, dt_s=dt, dist=dist, history_stride=10)
        )
    return out


def _rate(fn, runs: list[RunSpec], repeats: int) -> tuple[float, int]:  # type: ignore[no-untyped-def]
    steps = sum(s.n_steps for s in runs)
    best = 0.0
    diverged = 0
    for _ in range(repeats):
        c0 = time.process_time()
        res = fn(runs)
        best = max(best, steps / (time.process_time() - c0))
        diverged = sum(int(r.metrics[M_DIVERGED] > 0.5) for r in res)
    return best, diverged


def _rate_paired(
    fn: Callable[[list[RunSpec]], list[RunResult]],
    runs: list[RunSpec],
    repeats: int,
    reference: Callable[[], float | None] | None,
) -> tuple[float, int, list[float]]:
    """``_rate`` with the reference (RotorPy's vehicle step) measured after each repetition:
    the same procedure for both (best of the rounds), on the same stretch of the machine's
    time. Returns (best rate, diverged runs, the reference's rate of each round)."""
    steps = sum(s.n_steps for s in runs)
    best, diverged, ref = 0.0, 0, []
    for _ in range(repeats):
        c0 = time.process_time()
        res = fn(runs)
        best = max(best, steps / (time.process_time() - c0))
        diverged = sum(int(r.metrics[M_DIVERGED] > 0.5) for r in res)
        rate = reference() if reference is not None else None
        if rate:
            ref.append(rate)
    return best, diverged, ref


def _kernel_rate(runs: list[RunSpec], repeats: int) -> float:
    """The vectorised kernel alone (the arrays packed once by simulate_runs)."""
    captured: list[tuple[object, ...]] = []
    simulate_runs(runs, threads=1, loop=lambda *a: captured.append(a))
    steps = sum(s.n_steps for s in runs)
    best = 0.0
    for _ in range(repeats):
        c0 = time.process_time()
        vector_loop(*captured[0])
        best = max(best, steps / (time.process_time() - c0))
    return best


def run(repeats: int = 3, reference: Callable[[], float | None] | None = None) -> dict[str, float]:
    """The figures; with ``reference`` (bench_rotorpy.steps_per_s), RotorPy's vehicle step is
    measured between the repetitions of the PID batch: ``rotorpy`` its best round."""
    for case in ("smc_mfc", "pid500"):
        simulate_runs_vector(specs(case, 2, 0.1))  # compile or load the cache
        simulate_runs_vector(specs(case, 1, 0.1))
        simulate_runs(specs(case, 1, 0.1))
    out: dict[str, float] = {}
    batch = specs("smc_mfc", 1000, 2.0)
    out["smc_mfc_batch"], out["smc_mfc_div"] = _rate(simulate_runs_vector, batch, repeats)
    out["smc_mfc_kernel"] = _kernel_rate(batch, repeats)
    out["smc_mfc_staged"], _ = _rate(simulate_runs, batch[:100], repeats)
    batch = specs("pid500", 1000, 4.0)
    out["pid_batch"], out["pid_div"], ref = _rate_paired(
        simulate_runs_vector, batch, repeats, reference
    )
    if ref:
        out["rotorpy"] = max(ref)
    out["pid_kernel"] = _kernel_rate(batch, repeats)
    one = specs("pid500", 1, 200.0)
    out["pid_one"], _ = _rate(simulate_runs_vector, one, repeats)
    out["pid_one_staged"], _ = _rate(simulate_runs, one, repeats)
    return out


def report(
    r: dict[str, float], rotorpy: float | None, rotorpy_closed: float | None = None
) -> list[str]:
    lines = [
        f"vectorised closed loop, batch of 1000, SMC-MFC cascade (200 Hz), full model, wind: "
        f"{r['smc_mfc_batch']:,.0f} vehicle-steps/s per core (target {TARGET_BATCH:,}; "
        f"kernel alone {r['smc_mfc_kernel']:,.0f}); staged loop {r['smc_mfc_staged']:,.0f}; "
        f"diverged runs: {r['smc_mfc_div']:.0f}",
        f"vectorised closed loop, Crazyflie PID at 500 Hz (controller every step), batch of "
        f"1000: {r['pid_batch']:,.0f} vehicle-steps/s per core (kernel alone "
        f"{r['pid_kernel']:,.0f}); one vehicle "
        f"{r['pid_one']:,.0f} steps/s (staged loop {r['pid_one_staged']:,.0f}); diverged "
        f"runs: {r['pid_div']:.0f}",
    ]
    rotorpy = r.get("rotorpy", rotorpy)
    if rotorpy:
        lines.append(
            f"  against RotorPy ({rotorpy:,.0f} steps/s, best of rounds measured between the "
            "batch's repetitions): batch "
            f"{r['pid_batch'] / rotorpy:,.0f}x (kernel alone {r['pid_kernel'] / rotorpy:,.0f}x), "
            f"one vehicle {r['pid_one'] / rotorpy:,.0f}x, "
            f"staged loop one vehicle {r['pid_one_staged'] / rotorpy:,.0f}x "
            f"(target {TARGET_RATIO:,}x)"
        )
    if rotorpy_closed:
        lines.append(
            f"  RotorPy's own closed loop (SE3Control + circle, every 500 Hz step, same run): "
            f"{rotorpy_closed:,.0f} steps/s; batch {r['pid_batch'] / rotorpy_closed:,.0f}x, one "
            f"vehicle {r['pid_one'] / rotorpy_closed:,.0f}x (context: the target's ratio is to "
            "the vehicle step alone, above)"
        )
    return lines


if __name__ == "__main__":
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    import bench_rotorpy

    res = run(reference=bench_rotorpy.steps_per_s)
    rp, rp_closed = bench_rotorpy.steps_per_s(), bench_rotorpy.closed_loop_steps_per_s()
    print("\n".join(report(res, rp, rp_closed)))
    print(f"load: {os.getloadavg()}")
