"""`make bench`: run every benchmark on one core and print its figures."""

from __future__ import annotations

import json
import os
import subprocess
import sys

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bench_closed_loop
import bench_command
import bench_plant
import bench_plugin
import bench_rotorpy
import bench_sensing
import bench_study
import bench_vector_loop
import cold


def main() -> None:
    r = bench_plant.run()
    print(
        f"plant kernel: cold compile {cold.cold_seconds(cold.PLANT):.2f} s, "
        f"first call here (cache load, or compile if the cache is empty) {r['compile_s']:.2f} s"
    )
    print(
        f"one vehicle, full model, all effects: {r['single_steps_per_s']:,.0f} steps/s "
        "(target 1,000,000)"
    )
    print(
        f"batch of 1000 vehicles, one after another (scalar kernel): "
        f"{r['batch_vehicle_steps_per_s']:,.0f} vehicle-steps/s (target 1,000,000)"
    )
    rp = vector(r)
    print(f"load (uptime): {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
    # RotorPy's vehicle step measured again between the PID batch's repetitions: the ratio
    # compares two best-of-rounds figures of the same stretch of time (the machine's speed
    # moves, and RotorPy's more than the kernels': 555 and 1,285 steps/s in two runs three
    # minutes apart)
    loop = bench_vector_loop.run(reference=bench_rotorpy.steps_per_s)
    rp_closed = bench_rotorpy.closed_loop_steps_per_s()
    for line in bench_vector_loop.report(loop, rp, rp_closed):
        print(line)
    s = bench_study.run()
    print(
        f"closed-loop kernel: cold compile {cold.cold_seconds(cold.STUDY):.2f} s "
        f"(target < {cold.TARGET_S:g} s, once per machine), first call here {s['compile_s']:.2f} s "
        f"(load {os.getloadavg()[0]:.1f})"
    )
    print(
        "study of 6 controllers x 30 s at 1 kHz, full model, all effects, wind: "
        f"{s['wall_s']:.2f} s wall ({s['steps_per_s']:,.0f} steps/s; target < 2 s), "
        f"diverged runs: {s['diverged']:.0f}"
    )
    command()
    c = bench_closed_loop.run()
    print(
        "closed loop with IMU + motion capture + EKF (same study), per core (CPU time, 1 thread): "
        f"{c['ekf_steps_per_s']:,.0f} steps/s against {c['ideal_steps_per_s']:,.0f} with ideal "
        f"sensing (target {bench_closed_loop.TARGET:,} steps/s per core), "
        f"diverged runs: {c['diverged']:.0f}; load average {c['load_avg']:.1f}"
    )
    print(
        "  the same EKF study on 2 threads (simulate_runs(..., threads=2)): "
        f"{c['ekf_2threads_wall_steps_per_s']:,.0f} steps/s wall"
    )
    for name, ns in bench_sensing.run().items():
        print(f"sensing stages (IMU 1 kHz, Vicon, mocap yaw), {name}: {ns:.0f} ns/step")
    g = bench_plugin.run()
    if g is None:
        print("controller plug-ins: skipped (pip install -e examples/mfcbench-se3)")
        return
    print(
        f"plug-in step (SE(3) example) through the loop's function pointer: "
        f"{g['pointer_ns']:.0f} ns/call; called directly from compiled code: "
        f"{g['direct_ns']:.0f} ns/call"
    )
    ratio = g["pid_steps_per_s"] / g["se3_steps_per_s"]
    same = g["pid_staged_steps_per_s"] / g["se3_steps_per_s"]
    print(
        f"30 s circle with wind, 4 runs: SE(3) plug-in {g['se3_steps_per_s']:,.0f} steps/s "
        f"(staged loop), built-in PID {g['pid_steps_per_s']:,.0f} steps/s (vectorised loop): the "
        f"plug-in takes {ratio:.2f}x the built-in's time (target <= 2x); the built-in in the "
        f"staged loop too: {g['pid_staged_steps_per_s']:,.0f} steps/s, {same:.2f}x"
    )


def command() -> None:
    """Whole commands, warm, with the default executor (auto: threads in one process)."""
    r = bench_command.run()
    for key, what, target in (
        ("study", "`mfcbench run` of the same study (benchmarks/study-6x30.yaml)", "STUDY"),
        ("monte_carlo", "`mfcbench run benchmarks/monte-carlo-600.yaml` (600 runs)", "MONTE_CARLO"),
    ):
        f = r[key]
        print(
            f"{what}: {f['wall_s']:.2f} s wall, whole command, warm "
            f"(target < {getattr(bench_command, target + '_TARGET_S'):g} s), "
            f"{f['cpu_s']:.2f} s CPU, load {f['load']:.1f}"
        )


def _vector_run(threads: int, wide: bool = False) -> dict[str, float]:
    """bench_vector in a fresh process with NUMBA_NUM_THREADS=threads (and, when ``wide``,
    LLVM's preference for 256-bit vectors switched off, so that it uses 512-bit zmm)."""
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    if wide:
        import llvmlite.binding as llvm

        llvm.initialize_native_target()
        env["NUMBA_CPU_FEATURES"] = llvm.get_host_cpu_features().flatten() + ",-prefer-256-bit"
    here = os.path.dirname(os.path.abspath(__file__))
    res = subprocess.run(
        [sys.executable, os.path.join(here, "bench_vector.py"), str(threads)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(res.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]


def vector(r: dict[str, float]) -> float | None:
    """The vectorised batch kernel (mfcbench.simulate_batch): per core = per second of CPU
    time of the process, so the figure does not depend on what else runs on the machine.
    Returns RotorPy's steps/s measured here (None when it is not installed)."""
    target = 10_000_000
    one = _vector_run(1)
    two = _vector_run(2)
    wide = _vector_run(1, wide=True)
    print(
        f"vectorised batch kernel: first call {one['compile_s']:.2f} s (cache load, or compile "
        "if the cache is empty)"
    )
    print(
        f"  batch of 1000, 1 thread: {one['batch_per_core']:,.0f} vehicle-steps/s per core "
        f"(target {target:,}), wall {one['batch_wall']:,.0f}/s"
    )
    print(
        f"  batch of 1000, 2 threads: {two['batch_per_core']:,.0f} per core, "
        f"wall {two['batch_wall']:,.0f}/s"
    )
    print(
        f"  batch of 1000, 1 thread, 512-bit vectors (NUMBA_CPU_FEATURES=host,-prefer-256-bit): "
        f"{wide['batch_per_core']:,.0f} per core (target {target:,})"
    )
    print(
        f"  one vehicle (a block of 16 lanes for one): {one['single_per_core']:,.0f} steps/s "
        "per core"
    )
    rp = bench_rotorpy.steps_per_s()
    if rp is None:
        print("RotorPy: not installed (pip install -e .[rotorpy]), no ratio")
    else:
        print(
            f"RotorPy 3 Crazyflie (Multirotor.step, aero, 500 Hz): {rp:,.0f} steps/s per core; "
            f"batch kernel {one['batch_per_core'] / rp:,.0f}x, one vehicle (scalar kernel) "
            f"{r['single_steps_per_s'] / rp:,.0f}x"
        )
    return rp


if __name__ == "__main__":
    main()
