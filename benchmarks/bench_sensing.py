"""Cost per simulation step of the sensor and estimation stages (one core), without the plant
and the controller: IMU at 1 kHz (the simulation rate), motion capture at 200 Hz with 5 ms
latency and its yaw, then each estimator, its estimate read every 5 ms (the study's controller
period: the closed loop asks the estimator for xhat at the controller samples). The closed-loop
target (>= 0.5 million steps/s with
IMU + motion capture + EKF) leaves these stages well under 1 us per step.

Prints ns/step, the best of several repetitions of a 20 s trajectory (process time, so that
other processes on a shared machine count less)."""

from __future__ import annotations

import os
import sys
import time

import numba
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))

from mfcbench.estimation import layout as EL
from mfcbench.estimation.config import EstimatorConfig, buffer_depth, pack_estimator
from mfcbench.estimation.replay import truth_from_motion
from mfcbench.estimation.stage import estimator_init, estimator_step
from mfcbench.sensors import layout as SL
from mfcbench.sensors.config import (
    HEADING_PRESETS,
    IMU_PRESETS,
    POSITION_PRESETS,
    SensorSuite,
    pack_sensors,
    ring_depth,
)
from mfcbench.sensors.rng import RNG_W, rng_seed
from mfcbench.sensors.stage import sensors_init, sensors_step

DT = 1e-3
OUT_EVERY = 5  # steps between two reads of the estimate (controller period 5 ms)


@numba.njit(cache=False, nogil=True)
def _stages(truth, dt, sp, ep, depth_s, depth_e, xinit, reps):  # type: ignore[no-untyped-def]
    ss = np.zeros(SL.NSS)
    ring = np.zeros((SL.NSENS, depth_s, SL.RING_W))
    es = np.zeros(EL.NES)
    eb = np.zeros((SL.NSENS, depth_e, EL.EB_W))
    meas = np.zeros(SL.NMEAS)
    fresh = np.zeros(SL.NSENS)
    stamp = np.zeros(SL.NSENS)
    xhat = np.zeros(EL.NXH)
    rng = np.zeros(RNG_W, dtype=np.uint32)
    acc = 0.0
    for _ in range(reps):
        rng_seed(rng, 1)  # the run's MT19937
        sensors_init(sp, ss, ring, meas, fresh, stamp, rng)
        estimator_init(ep, es, eb, xinit, xhat)
        for k in range(truth.shape[0]):
            sensors_step(k, k * dt, truth[k], sp, ss, ring, meas, fresh, stamp, rng)
            estimator_step(k, meas, fresh, stamp, ep, es, eb, xhat, k % OUT_EVERY == 0)
        acc += xhat[0]
    return acc


def _truth(n: int) -> np.ndarray:
    t = np.arange(n) * DT
    c, s = np.cos(0.5 * t), np.sin(0.5 * t)
    pos = np.column_stack([2 * c, 2 * s, 1.0 + 0 * t])
    vel = np.column_stack([-s, c, 0 * t])
    acc = np.column_stack([-0.5 * c, -0.5 * s, 0 * t])
    eul = np.column_stack([0.05 * np.sin(t), 0.03 * np.cos(0.7 * t), np.angle(np.exp(0.3j * t))])
    de = np.column_stack([0.05 * np.cos(t), -0.021 * np.sin(0.7 * t), 0.3 + 0 * t])
    return truth_from_motion(t, pos, eul, velocity=vel, acceleration=acc, euler_rates=de)


def run() -> dict[str, float]:
    n = 20_000
    truth = _truth(n)
    suite = SensorSuite(
        imu=IMU_PRESETS["adis16448"],
        position=POSITION_PRESETS["vicon"],
        heading=HEADING_PRESETS["mocap-yaw"],
    )
    cases = {
        "sensors only (ideal estimator)": EstimatorConfig(kind="ideal"),
        "sensors + complementary": EstimatorConfig(kind="complementary"),
        "sensors + EKF, covariance every sample": EstimatorConfig(kind="ekf", cov_period_s=0.0),
        "sensors + EKF, covariance every 5 ms": EstimatorConfig(kind="ekf", cov_period_s=0.005),
    }
    out: dict[str, float] = {}
    for name, cfg in cases.items():
        sp = pack_sensors(suite, DT)
        ep = pack_estimator(cfg, suite, DT, 9.80665)
        args = (truth, DT, sp, ep, ring_depth(suite, DT), buffer_depth(cfg, suite, DT))
        x0 = truth[0, : EL.NXH].copy()
        _stages(*args, x0, 1)
        best = float("inf")
        for _ in range(5):
            t0 = time.process_time()
            _stages(*args, x0, 2)
            best = min(best, (time.process_time() - t0) / (2 * n))
        out[name] = best * 1e9
    return out


if __name__ == "__main__":
    for k, v in run().items():
        print(f"{k}: {v:.0f} ns/step")
