"""Plug-in controllers at compiled speed: the cost of calling user code through a pointer.

1. The controller stage alone: the SE(3) example's step called 200,000 times through the
   first-class function pointer the loop uses (``plugin_controller`` with the cfunc), against
   the same step called directly from a compiled loop (numba sees and may inline it): the
   price of one cached loop serving every plug-in.
2. A study: the SE(3) plug-in beside the built-in PID cascade, 30 s at 1 kHz, full model with
   wind (as bench_study): closed-loop steps per second of each; target: the plug-in within 2x
   of the built-in law (the plant dominates both). The built-in flies the vectorised loop
   (``layout="auto"``), plug-ins the staged loop (a plug-in may draw from numba's per-thread
   generator, which runs stepped in lock-step would interleave): so the built-in is also
   measured in the staged loop, which gives the cost of the controller alone.

Needs the example package (pip install -e examples/mfcbench-se3); skipped without it."""

from __future__ import annotations

import os
import sys
import time

import numba
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from mfcbench.control.plugin_stage import plugin_controller
from mfcbench.control.registry import compile_plugin, installed_plugins

N_CALLS = 200_000


@numba.njit(cache=True)
def _through_pointer(step_fn, n, xhat, ref_row, nominal, params, state, u_prev, cmd):
    acc = 0.0
    for k in range(n):
        xhat[0] = 1e-6 * k
        plugin_controller(step_fn, 0.005 * k, xhat, ref_row, nominal, params, state, u_prev, cmd, 4)
        acc += cmd[0]
    return acc


def _direct_loop(step):  # a loop compiled against this one step (what inlining could give)
    @numba.njit
    def loop(n, xhat, ref_row, nominal, params, state, u_prev, cmd):
        acc = 0.0
        for k in range(n):
            xhat[0] = 1e-6 * k
            for i in range(cmd.shape[0]):
                cmd[i] = np.nan
            step(0.005 * k, xhat, ref_row, nominal, params, state, u_prev, cmd)
            acc += cmd[0]
        return acc

    return loop


def _arrays():
    import mfcbench as mb
    from mfcbench.airframe.allocation import Mixer
    from mfcbench.control.plugin_config import PluginControllerConfig

    af = mb.make_airframe("X4")
    cfg = PluginControllerConfig(name="SE3", entry="se3", dt_s=0.005)
    packed = cfg.pack(0.001, af, Mixer(af), 9.81, 100.0)
    xhat = np.zeros(15)
    ref = np.zeros(18)
    ref[0:3] = (0.1, -0.2, 1.0)
    return packed, (
        xhat,
        ref,
        packed.nominal,
        packed.params,
        packed.state0.copy(),
        np.zeros(4),
        np.zeros(4),
    )


def best_of(fn, *args, repeat: int = 5) -> float:
    fn(*args)
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn(*args)
        best = min(best, time.perf_counter() - t0)
    return best


SE3_STUDY_PARAMS = {  # scenarios/plugin-se3.yaml: the study's bandwidths as a double pole
    "position_gain": 4.0,
    "velocity_gain": 4.0,
    "attitude_gain": [144.0, 144.0, 36.0],
    "rate_gain": [24.0, 24.0, 12.0],
}


def _study(duration: float) -> tuple[list, list]:
    """bench_study's runs for PID and for the SE(3) plug-in, four of each (one batch each)."""
    from dataclasses import replace

    import bench_study

    from mfcbench.control.plugin_config import PluginControllerConfig

    base = bench_study.specs(duration)
    pid = next(s for s in base if s.controller.kind == "pid")
    se3 = PluginControllerConfig(name="SE3", entry="se3", params=SE3_STUDY_PARAMS, dt_s=0.005)
    return [replace(pid) for _ in range(4)], [replace(pid, controller=se3) for _ in range(4)]


def _steps_per_s(specs: list, layout: str = "auto") -> float:
    from mfcbench.sim.batch import simulate_runs

    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        res = simulate_runs(specs, layout=layout)
        best = min(best, time.perf_counter() - t0)
    assert not any(r.failure for r in res)
    return sum(s.n_steps for s in specs) / best


def run() -> dict[str, float] | None:
    if "se3" not in installed_plugins():
        return None
    compiled = compile_plugin("se3")
    _, arrays = _arrays()
    ptr = best_of(_through_pointer, compiled.step, N_CALLS, *arrays)
    direct = best_of(_direct_loop(compiled.plugin.step), N_CALLS, *arrays)
    from mfcbench.sim.batch import simulate_runs

    warm_pid, warm_se3 = _study(0.5)
    simulate_runs(warm_pid + warm_se3)
    simulate_runs(warm_pid, layout="staged")
    pid, se3 = _study(30.0)
    return {
        "pointer_ns": ptr / N_CALLS * 1e9,
        "direct_ns": direct / N_CALLS * 1e9,
        "pid_steps_per_s": _steps_per_s(pid),
        "pid_staged_steps_per_s": _steps_per_s(pid, "staged"),
        "se3_steps_per_s": _steps_per_s(se3),
    }


if __name__ == "__main__":
    import run as _run

    _run.main()
