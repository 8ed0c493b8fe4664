"""Inertial measurement unit: three-axis gyroscope and accelerometer.

Per axis and sample (period T): y_k = clip(truth_k + b_k + sigma_d n_k, +-range),
b_0 = constant bias + turn-on bias ~ N(0, sigma_b0^2), and every n = SP_IMU_RW_EVERY samples
b_{k+n} = b_k + sigma_rw_d w_k (the bias held in between: the same random walk observed on a
coarser grid, which saves draws), n, w ~ N(0, 1) white, sigma_d = N / sqrt(T) with N the
white-noise density [unit/sqrt(Hz)], sigma_rw_d = K sqrt(n T) with K the bias random-walk
density [unit/s/sqrt(Hz)]: IEEE Std 952-1997 Annex C; Woodman, "An introduction to inertial
navigation" (Cambridge UCAM-CL-TR-696, 2007), section 4; the Kalibr IMU noise model.

The gyroscope measures the body rates truth[T_RATE] [rad/s]; the accelerometer the specific
force truth[T_SPF] = R^T (a + g e3) [m/s^2] in R_B (not the acceleration: at rest it reads +g
along Z_B). Reads truth, sp[SP_IMU_*, SP_GYRO_*, SP_ACC_*], ss[SS_GYRO_BIAS, SS_ACC_BIAS]; writes
vals[0:6] (gyro, acc) and advances the biases in ss. Draw order per sample: gyro noise x y z, acc
noise x y z, then at every n-th sample gyro walk x y z, acc walk x y z, each only where its std
is > 0.
"""

from __future__ import annotations

from .._jit import inline_leaf
from .gauss import gauss
from .layout import (
    SP_ACC_BIAS,
    SP_ACC_BIAS_STD,
    SP_ACC_RANGE,
    SP_ACC_RW,
    SP_ACC_STD,
    SP_GYRO_BIAS,
    SP_GYRO_BIAS_STD,
    SP_GYRO_RANGE,
    SP_GYRO_RW,
    SP_GYRO_STD,
    SP_IMU_RW_EVERY,
    SS_ACC_BIAS,
    SS_GYRO_BIAS,
    SS_IMU_COUNT,
    T_RATE,
    T_SPF,
)


@inline_leaf
def imu_init(sp, ss, rng):
    """Biases at the run start: constant + turn-on draw (gyro x y z, then acc x y z)."""
    for i in range(3):
        b = sp[SP_GYRO_BIAS + i]
        if sp[SP_GYRO_BIAS_STD + i] > 0.0:
            b += sp[SP_GYRO_BIAS_STD + i] * gauss(rng)
        ss[SS_GYRO_BIAS + i] = b
    for i in range(3):
        b = sp[SP_ACC_BIAS + i]
        if sp[SP_ACC_BIAS_STD + i] > 0.0:
            b += sp[SP_ACC_BIAS_STD + i] * gauss(rng)
        ss[SS_ACC_BIAS + i] = b


@inline_leaf
def imu_sample(truth, sp, ss, vals, rng):
    """One IMU sample into vals[0:3] (gyro [rad/s]) and vals[3:6] (acc [m/s^2])."""
    gr = sp[SP_GYRO_RANGE]
    ar = sp[SP_ACC_RANGE]
    for i in range(3):
        y = truth[T_RATE + i] + ss[SS_GYRO_BIAS + i]
        if sp[SP_GYRO_STD + i] > 0.0:
            y += sp[SP_GYRO_STD + i] * gauss(rng)
        vals[i] = min(gr, max(-gr, y))
    for i in range(3):
        y = truth[T_SPF + i] + ss[SS_ACC_BIAS + i]
        if sp[SP_ACC_STD + i] > 0.0:
            y += sp[SP_ACC_STD + i] * gauss(rng)
        vals[3 + i] = min(ar, max(-ar, y))
    count = ss[SS_IMU_COUNT] + 1.0
    if count < sp[SP_IMU_RW_EVERY]:
        ss[SS_IMU_COUNT] = count
        return
    ss[SS_IMU_COUNT] = 0.0
    for i in range(3):
        if sp[SP_GYRO_RW + i] > 0.0:
            ss[SS_GYRO_BIAS + i] += sp[SP_GYRO_RW + i] * gauss(rng)
    for i in range(3):
        if sp[SP_ACC_RW + i] > 0.0:
            ss[SS_ACC_BIAS + i] += sp[SP_ACC_RW + i] * gauss(rng)
