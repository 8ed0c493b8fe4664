"""Closed-loop speed with realistic sensing: IMU + motion capture (+ its yaw) + EKF, against the
same study with ideal sensing (the true state), in simulation steps per second on one core.

The study of bench_study (6 controller variants, 30 s at 1 kHz, full model with every effect,
wind); realistic sensing: ADIS16448 IMU at 1 kHz, Vicon at 200 Hz with 5 ms latency, motion
capture yaw, the 15-state EKF (docs/sensing.md). Target: >= 0.5 million steps/s per core.

Per core: one thread (simulate_runs(..., threads=1), the whole call on the calling thread),
steps per second of that thread's CPU time (time.thread_time: other jobs on a shared machine
count less, and idle BLAS threads of scipy spinning in this process do not count); the EKF and
the ideal-sensing study alternate, best of a few repetitions each. With 2 threads: the same EKF
study on a pool of 2 threads (threads=2), steps per second of wall time. The machine's load
average (os.getloadavg) is printed beside the figures."""

from __future__ import annotations

import dataclasses
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bench_study

from mfcbench.estimation.config import EstimatorConfig
from mfcbench.metrics import M_DIVERGED
from mfcbench.sensors.config import HEADING_PRESETS, IMU_PRESETS, POSITION_PRESETS, SensorSuite
from mfcbench.sim.batch import RunResult, RunSpec, simulate_runs

TARGET = 500_000
MOCAP = SensorSuite(
    imu=IMU_PRESETS["adis16448"],
    position=POSITION_PRESETS["vicon"],
    heading=HEADING_PRESETS["mocap-yaw"],
)


def _specs(duration: float, kind: str) -> list[RunSpec]:
    specs = bench_study.specs(duration)
    if kind == "ideal":
        return specs
    cfg = EstimatorConfig(kind=kind)  # type: ignore[arg-type]
    return [dataclasses.replace(s, sensors=MOCAP, estimation=cfg) for s in specs]


def _study(kind: str) -> tuple[list[RunSpec], int]:
    simulate_runs(_specs(0.5, kind), threads=1)  # compile or load the cache
    study = _specs(30.0, kind)
    return study, sum(s.n_steps for s in study)


def _diverged(results: list[RunResult]) -> int:
    return sum(int(r.metrics[M_DIVERGED] > 0.5) for r in results)


def run(repeats: int = 3) -> dict[str, float]:
    """Per-core rates (CPU time, one thread) of the ideal and EKF studies, measured alternately,
    the EKF study's wall rate on 2 threads, and the largest load average seen meanwhile."""
    studies = {kind: _study(kind) for kind in ("ideal", "ekf")}
    best = dict.fromkeys(studies, 0.0)
    diverged = dict.fromkeys(studies, 0)
    load = [os.getloadavg()[0]]
    for _ in range(repeats):
        for kind, (study, steps) in studies.items():
            t0 = time.thread_time()
            results = simulate_runs(study, threads=1)
            best[kind] = max(best[kind], steps / (time.thread_time() - t0))
            diverged[kind] = _diverged(results)
    load.append(os.getloadavg()[0])
    study, steps = studies["ekf"]
    wall = 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate_runs(study, threads=2)
        wall = max(wall, steps / (time.perf_counter() - t0))
    load.append(os.getloadavg()[0])
    return {
        "ideal_steps_per_s": best["ideal"],
        "ekf_steps_per_s": best["ekf"],
        "ekf_2threads_wall_steps_per_s": wall,
        "diverged": diverged["ideal"] + diverged["ekf"],
        "load_avg": max(load),
    }


if __name__ == "__main__":
    r = run()
    print(
        f"closed loop, IMU + motion capture + EKF: {r['ekf_steps_per_s']:,.0f} steps/s per core "
        f"(ideal sensing {r['ideal_steps_per_s']:,.0f}; target {TARGET:,}); 2 threads "
        f"{r['ekf_2threads_wall_steps_per_s']:,.0f} steps/s wall; load average {r['load_avg']:.1f}"
    )
