"""Study throughput: 6 controller variants, 30 s at 1 kHz, full model with wind.

The target is under 2 s of wall time on one core after compilation."""

from __future__ import annotations

import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from control_helpers import KINDS, controller
from mfcbench import Effects, Plant, make_airframe
from mfcbench.disturbances import ConstantWind, DrydenTurbulence
from mfcbench.metrics import M_DIVERGED
from mfcbench.references import Circle, Trajectory3D, YawRate
from mfcbench.sim.batch import RunSpec, simulate_runs


def specs(duration: float) -> list[RunSpec]:
    plant = Plant(make_airframe("X4"), effects=Effects())
    ref = Trajectory3D(Circle((0, 0, 2), 1.5, 10.0, ramp_time=3.0), YawRate(0.2))
    dtc = 0.005
    t = np.arange(int(duration / dtc) + 1) * dtc
    rng = np.random.default_rng(1)
    wind = ConstantWind((2.0, 0.0, 0.0)).sample(t, rng, airspeed_m_s=2.0, altitude_m=2.0)
    wind += DrydenTurbulence("light").sample(t, rng, airspeed_m_s=2.0, altitude_m=2.0)
    dist = np.zeros((t.size, 9))
    dist[:, :3] = wind
    return [
        RunSpec(
            plant,
            controller(k, dt_s=dtc),
            ref,
            duration_s=duration,
            dt_s=1e-3,
            dist=dist,
            history_stride=10,
        )
        for k in KINDS
    ]


def run() -> dict[str, float]:
    t0 = time.perf_counter()
    simulate_runs(specs(0.5), threads=1)
    compile_s = time.perf_counter() - t0
    study = specs(30.0)
    t0 = time.perf_counter()
    results = simulate_runs(study, threads=1)
    wall = time.perf_counter() - t0
    steps = sum(s.n_steps for s in study)
    diverged = sum(int(r.metrics[M_DIVERGED] > 0.5) for r in results)
    return {
        "compile_s": compile_s,
        "wall_s": wall,
        "steps_per_s": steps / wall,
        "diverged": diverged,
    }


if __name__ == "__main__":
    import run as _run

    _run.main()
