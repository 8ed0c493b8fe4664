"""The realistic sensor stage of the closed loop: sampling, noise and delay of the IMU, position
(motion capture or GNSS), heading and barometer, per step (the ideal measurement is the loop's
ideal sensor stage, mfcbench.sensors.ideal).

Contract (per run, every simulation step, after the plant stage):
  reads  truth (NT,) (layout.T_*; T_SPF must be filled when the IMU is on), step, t = step dt [s]
  writes meas (NMEAS,) (layout.M_*: a block keeps its last delivered value between deliveries),
         fresh (NSENS,) 1.0 where a sample of that sensor is delivered at this step, else 0.0,
         stamp (NSENS,) time of validity [s] of the delivered sample (delivery time - latency)
  keeps  sp (NSP,) parameters, ss (NSS,) biases and drifts, ring (NSENS, depth, RING_W) delay lines
  rate   the IMU samples where step % SP_IMU_PERIOD == 0; position, heading and barometer at
         the first step at or after each of their sample instants n SP_*_PERIOD (any rate up
         to the simulation rate); each delivers its sample SP_*_LATENCY steps later.

Random numbers: the ziggurat of :mod:`mfcbench.sensors.gauss` over ``rng``, the run's own
MT19937 state row (:mod:`mfcbench.sensors.rng`), seeded by the loop before sensors_init.
Order at the run start: IMU turn-on biases (gyro, acc), position Gauss-Markov, baro drift; in
a step: IMU, position, heading, barometer (each sensor's own order in its module). A sensor
that is off draws nothing. All stage kernels are leaf kernels
(:func:`mfcbench._jit.leaf_kernel`): no allocation.
"""

from __future__ import annotations

import math

from .._jit import inline_leaf, leaf_kernel
from .delay import ring_read, ring_slot
from .heading import baro_init, baro_sample, heading_sample
from .imu import imu_init, imu_sample
from .layout import (
    M_BARO,
    M_GYRO,
    M_POS,
    M_YAW,
    NMEAS,
    NSENS,
    RG_VAL,
    RG_VALID,
    S_BARO,
    S_HEADING,
    S_IMU,
    S_POS,
    SP_BARO_LATENCY,
    SP_BARO_ON,
    SP_BARO_PERIOD,
    SP_HDG_LATENCY,
    SP_HDG_ON,
    SP_HDG_PERIOD,
    SP_IMU_LATENCY,
    SP_IMU_ON,
    SP_IMU_PERIOD,
    SP_POS_LATENCY,
    SP_POS_ON,
    SP_POS_PERIOD,
)
from .position import position_init, position_sample


@inline_leaf
def due(step, period):
    """True when a sample instant n * period (in steps, period >= 1) falls in (step - 1, step]
    (1e-9 absorbs the rounding of instants that fall on a step). A whole period takes the
    same decision by one integer remainder."""
    whole = int(period)
    if whole == period:
        return step % whole == 0
    return math.floor(step / period + 1e-9) != math.floor((step - 1) / period + 1e-9)


@leaf_kernel
def sensors_init(sp, ss, ring, meas, fresh, stamp, rng):
    """Run start (after rng_seed of the run's state row ``rng``): draw turn-on biases and
    drifts, empty the delay lines, zero meas[M_GYRO:NMEAS] (this stage's slots), fresh and
    stamp."""
    for i in range(ring.shape[0]):
        for j in range(ring.shape[1]):
            ring[i, j, RG_VALID] = 0.0
    for i in range(M_GYRO, NMEAS):
        meas[i] = 0.0
    for i in range(NSENS):
        fresh[i] = 0.0
        stamp[i] = 0.0
    for i in range(ss.shape[0]):
        ss[i] = 0.0
    if sp[SP_IMU_ON] > 0.5:
        imu_init(sp, ss, rng)
    if sp[SP_POS_ON] > 0.5:
        position_init(sp, ss, rng)
    if sp[SP_BARO_ON] > 0.5:
        baro_init(sp, ss, rng)


@leaf_kernel
def sensors_step(step, t, truth, sp, ss, ring, meas, fresh, stamp, rng):
    """Sample, delay and deliver every enabled sensor at simulation step ``step`` (time t [s])."""
    slot = step % ring.shape[1]  # this step's slot of every delay line
    if sp[SP_IMU_ON] > 0.5:
        taken = step % int(sp[SP_IMU_PERIOD]) == 0
        ring_slot(ring, S_IMU, slot, taken, t)
        if taken:
            imu_sample(truth, sp, ss, ring[S_IMU, slot, RG_VAL:], rng)
        ring_read(ring, S_IMU, step, slot, int(sp[SP_IMU_LATENCY]), meas, M_GYRO, 6, fresh, stamp)
    else:
        fresh[S_IMU] = 0.0
    if sp[SP_POS_ON] > 0.5:
        taken = due(step, sp[SP_POS_PERIOD])
        ring_slot(ring, S_POS, slot, taken, t)
        if taken:
            position_sample(truth, sp, ss, ring[S_POS, slot, RG_VAL:], rng)
        ring_read(ring, S_POS, step, slot, int(sp[SP_POS_LATENCY]), meas, M_POS, 6, fresh, stamp)
    else:
        fresh[S_POS] = 0.0
    if sp[SP_HDG_ON] > 0.5:
        taken = due(step, sp[SP_HDG_PERIOD])
        ring_slot(ring, S_HEADING, slot, taken, t)
        if taken:
            heading_sample(truth, sp, ring[S_HEADING, slot, RG_VAL:], rng)
        ring_read(
            ring, S_HEADING, step, slot, int(sp[SP_HDG_LATENCY]), meas, M_YAW, 1, fresh, stamp
        )
    else:
        fresh[S_HEADING] = 0.0
    if sp[SP_BARO_ON] > 0.5:
        taken = due(step, sp[SP_BARO_PERIOD])
        ring_slot(ring, S_BARO, slot, taken, t)
        if taken:
            baro_sample(truth, sp, ss, ring[S_BARO, slot, RG_VAL:], rng)
        ring_read(ring, S_BARO, step, slot, int(sp[SP_BARO_LATENCY]), meas, M_BARO, 1, fresh, stamp)
    else:
        fresh[S_BARO] = 0.0
