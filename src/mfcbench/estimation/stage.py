"""The estimation stage of the closed loop: one estimator per run, shared by every controller.

Contract (per run, every simulation step, after the sensor stage):
  reads  meas (NMEAS,), fresh (NSENS,), stamp (NSENS,) (:mod:`mfcbench.sensors.layout`), step
  writes xhat (NXH,) (:mod:`mfcbench.estimation.layout`): position, velocity (R_E), Euler angles,
         body rates, Euler rates (eq. 3 at the estimate); m, m/s, rad, rad/s
  keeps  ep (NEP,) parameters, es (NES,) filter state, eb (NSENS, depth, EB_W) buffers
  rate   complementary and EKF: the filter at every IMU delivery; xhat is written only at the
         steps the caller asks for it (``out``: the controller samples in the closed loop),
         where it is the estimate at that step (other steps leave xhat as it was);
         ideal (EST_IDEAL): nothing here, the loop's ideal estimator writes xhat.

Delayed measurements (complementary position filter and EKF): the filter runs on a fusion
horizon t_h = t - E_LAG dt that trails the present by the largest latency of the fused sensors.
Delivered samples wait in eb until the horizon reaches their time of validity, where they are
fused after the prediction to that IMU sample (so exactly at their stamp when the IMU runs at
the simulation rate, else at the first IMU sample at or after it). The current-time output is
the horizon state propagated with the buffered IMU samples: recomputed from the horizon after
each fusion (EKF, when the output is asked for: the same strapdown steps on the same samples as
when it is propagated at every step, so the same numbers for fewer steps), or shifted by the
exact linear correction (complementary). This is the
delayed-horizon scheme of PX4's EKF2 (ECL), equivalent to re-propagating a filter from the stamp
(a filter fed the same samples without delay reaches the same state once the sample has arrived)
at the price of delaying the low-latency sensors' corrections to the horizon; the covariance is
never re-propagated. The complementary attitude filter runs at the current time and compares a
delayed heading with its own estimate at the stamp (history in eb).
"""

from __future__ import annotations

import math

from .._jit import inline_leaf, leaf_kernel
from ..sensors.layout import (
    M_ACC,
    M_BARO,
    M_GYRO,
    M_POS,
    M_YAW,
    S_BARO,
    S_HEADING,
    S_IMU,
    S_POS,
)
from .attitude import euler_from_quat, rot_from_quat
from .complementary import cf_heading, cf_imu, cf_init, cf_kf_predict, cf_kf_update
from .ekf import (
    ekf_fuse_baro,
    ekf_fuse_heading,
    ekf_fuse_position,
    ekf_fuse_velocity,
    ekf_init,
    ekf_predict,
)
from .inertial import strapdown
from .layout import (
    E_DT,
    E_G,
    E_IMU_PERIOD,
    E_KIND,
    E_LAG,
    E_R_BARO,
    E_R_POS,
    E_R_VEL,
    E_USE_BARO,
    E_USE_HDG,
    E_USE_POS,
    E_USE_VEL,
    EB_AW,
    EB_STEP,
    EB_VAL,
    EB_VALID,
    EB_YAW,
    ES_BA,
    ES_BG,
    ES_GYRO,
    ES_H_STEP,
    ES_LAST_IMU,
    ES_OP,
    ES_OQ,
    ES_OUT_RESET,
    ES_OUT_STEP,
    ES_OV,
    ES_P,
    ES_Q,
    ES_V,
    EST_EKF,
    EST_IDEAL,
    NXH,
    XH_EUL,
    XH_EUL_RATE,
    XH_POS,
    XH_RATE,
    XH_VEL,
)


@leaf_kernel
def estimator_init(ep, es, eb, xinit, xhat):
    """Run start: the filter state from xinit[0:NXH], the vehicle's state at t = 0 (the filter is
    initialised while the vehicle is held, as the loop starts in equilibrium);
    xhat[0:NXH] = xinit[0:NXH]."""
    for i in range(es.shape[0]):
        es[i] = 0.0
    for s in range(eb.shape[0]):
        for j in range(eb.shape[1]):
            for w in range(eb.shape[2]):
                eb[s, j, w] = 0.0
    for i in range(NXH):
        xhat[i] = xinit[i]
    for i in range(3):
        es[ES_GYRO + i] = xinit[XH_RATE + i]
    kind = int(ep[E_KIND])
    if kind == EST_IDEAL:
        return
    if kind == EST_EKF:
        ekf_init(ep, es, xinit)
        for i in range(3):
            es[ES_OP + i] = es[ES_P + i]
            es[ES_OV + i] = es[ES_V + i]
        for i in range(4):
            es[ES_OQ + i] = es[ES_Q + i]
    else:
        cf_init(ep, es, xinit)


@inline_leaf
def _stamp_step(t, dt):
    return math.floor(t / dt + 0.5)


@leaf_kernel
def estimator_step(step, meas, fresh, stamp, ep, es, eb, xhat, out):
    """Estimate at simulation step ``step`` from this step's sensor deliveries; with ``out``
    write it into xhat."""
    kind = int(ep[E_KIND])
    if kind == EST_IDEAL:
        return
    ekf = kind == EST_EKF
    dt = ep[E_DT]
    depth = eb.shape[1]
    ni = int(ep[E_IMU_PERIOD])
    T = ni * dt
    # ---- buffer this step's deliveries --------------------------------------------------------
    if fresh[S_IMU] > 0.5:
        ks = _stamp_step(stamp[S_IMU], dt)
        row = eb[S_IMU, ks % depth]
        row[EB_VALID] = 1.0
        row[EB_STEP] = ks
        for i in range(6):
            row[EB_VAL + i] = meas[M_GYRO + i]
        for i in range(3):
            es[ES_GYRO + i] = meas[M_GYRO + i]
        es[ES_LAST_IMU] = ks
        if not ekf and ks > int(es[ES_OUT_STEP]):
            cf_imu(
                ep,
                es,
                row,
                meas[M_GYRO],
                meas[M_GYRO + 1],
                meas[M_GYRO + 2],
                meas[M_ACC],
                meas[M_ACC + 1],
                meas[M_ACC + 2],
                (ks - int(es[ES_OUT_STEP])) * dt,
            )
            es[ES_OUT_STEP] = ks
        elif not ekf:
            # a sample the output already holds (the run's first): its yaw is the output's
            # (the heading correction of a sample stamped then compares with it)
            _, _, yaw0 = euler_from_quat(es[ES_OQ], es[ES_OQ + 1], es[ES_OQ + 2], es[ES_OQ + 3])
            row[EB_YAW] = yaw0
    if fresh[S_POS] > 0.5:
        ks = _stamp_step(stamp[S_POS], dt)
        row = eb[S_POS, ks % depth]
        row[EB_VALID] = 1.0
        row[EB_STEP] = ks
        for i in range(6):
            row[EB_VAL + i] = meas[M_POS + i]
    if fresh[S_HEADING] > 0.5:
        ks = _stamp_step(stamp[S_HEADING], dt)
        if ekf:
            row = eb[S_HEADING, ks % depth]
            row[EB_VALID] = 1.0
            row[EB_STEP] = ks
            row[EB_VAL] = meas[M_YAW]
        elif ep[E_USE_HDG] > 0.5:
            cf_heading(ep, es, eb[S_IMU], ks, meas[M_YAW])
    if fresh[S_BARO] > 0.5:
        ks = _stamp_step(stamp[S_BARO], dt)
        row = eb[S_BARO, ks % depth]
        row[EB_VALID] = 1.0
        row[EB_STEP] = ks
        row[EB_VAL] = meas[M_BARO]
    # ---- advance the fusion horizon --------------------------------------------------------------
    horizon = step - int(ep[E_LAG])
    use_pos = ep[E_USE_POS] > 0.5
    use_vel = ep[E_USE_VEL] > 0.5
    use_hdg = ep[E_USE_HDG] > 0.5
    use_baro = ep[E_USE_BARO] > 0.5
    updated = False
    while True:
        hn = int(es[ES_H_STEP]) + ni
        if hn > horizon:
            break
        imu = eb[S_IMU, hn % depth]
        if imu[EB_VALID] < 0.5 or int(imu[EB_STEP]) != hn:
            break
        if ekf:
            ekf_predict(
                ep,
                es,
                imu[EB_VAL],
                imu[EB_VAL + 1],
                imu[EB_VAL + 2],
                imu[EB_VAL + 3],
                imu[EB_VAL + 4],
                imu[EB_VAL + 5],
                T,
            )
        else:
            cf_kf_predict(ep, es, imu[EB_AW], imu[EB_AW + 1], imu[EB_AW + 2], T)
        es[ES_H_STEP] = hn
        ahead = (int(es[ES_OUT_STEP]) - hn) * dt
        for kk in range(hn - ni + 1, hn + 1):
            sl = kk % depth
            row = eb[S_POS, sl]
            if use_pos and row[EB_VALID] > 0.5 and int(row[EB_STEP]) == kk:
                row[EB_VALID] = 0.0
                updated = True
                if ekf:
                    ekf_fuse_position(ep, es, row[EB_VAL], row[EB_VAL + 1], row[EB_VAL + 2])
                    if use_vel:
                        ekf_fuse_velocity(ep, es, row[EB_VAL + 3], row[EB_VAL + 4], row[EB_VAL + 5])
                else:
                    for a in range(3):
                        cf_kf_update(es, a, False, row[EB_VAL + a], ep[E_R_POS + a], ahead)
                    if use_vel:
                        for a in range(3):
                            cf_kf_update(es, a, True, row[EB_VAL + 3 + a], ep[E_R_VEL + a], ahead)
            row = eb[S_HEADING, sl]
            if ekf and use_hdg and row[EB_VALID] > 0.5 and int(row[EB_STEP]) == kk:
                row[EB_VALID] = 0.0
                updated = True
                ekf_fuse_heading(ep, es, row[EB_VAL])
            row = eb[S_BARO, sl]
            if use_baro and row[EB_VALID] > 0.5 and int(row[EB_STEP]) == kk:
                row[EB_VALID] = 0.0
                updated = True
                if ekf:
                    ekf_fuse_baro(ep, es, row[EB_VAL])
                else:
                    cf_kf_update(es, 2, False, row[EB_VAL], ep[E_R_BARO], ahead)
    # ---- current-time output -----------------------------------------------------------------
    if ekf:
        if updated:
            es[ES_OUT_RESET] = 1.0
        if not out:
            return
        if es[ES_OUT_RESET] > 0.5 or int(es[ES_OUT_STEP]) < int(es[ES_H_STEP]):
            es[ES_OUT_RESET] = 0.0
            for i in range(3):
                es[ES_OP + i] = es[ES_P + i]
                es[ES_OV + i] = es[ES_V + i]
            for i in range(4):
                es[ES_OQ + i] = es[ES_Q + i]
            es[ES_OUT_STEP] = es[ES_H_STEP]
        while int(es[ES_OUT_STEP]) + ni <= int(es[ES_LAST_IMU]):
            kn = int(es[ES_OUT_STEP]) + ni
            imu = eb[S_IMU, kn % depth]
            if imu[EB_VALID] < 0.5 or int(imu[EB_STEP]) != kn:
                break
            strapdown(
                es,
                ES_OP,
                ES_OV,
                ES_OQ,
                imu[EB_VAL] - es[ES_BG],
                imu[EB_VAL + 1] - es[ES_BG + 1],
                imu[EB_VAL + 2] - es[ES_BG + 2],
                imu[EB_VAL + 3] - es[ES_BA],
                imu[EB_VAL + 4] - es[ES_BA + 1],
                imu[EB_VAL + 5] - es[ES_BA + 2],
                T,
                ep[E_G],
            )
            es[ES_OUT_STEP] = kn
    # ---- xhat ----------------------------------------------------------------------------------
    if not out:
        return
    for i in range(3):
        xhat[XH_POS + i] = es[ES_OP + i]
        xhat[XH_VEL + i] = es[ES_OV + i]
    # angles and eq. (3) from the rotation matrix: sin and cos of phi and theta without trig
    r00, _, _, r10, _, _, r20, r21, r22 = rot_from_quat(
        es[ES_OQ], es[ES_OQ + 1], es[ES_OQ + 2], es[ES_OQ + 3]
    )
    cth = math.sqrt(r21 * r21 + r22 * r22)
    xhat[XH_EUL] = math.atan2(r21, r22)
    xhat[XH_EUL + 1] = math.atan2(-r20, cth)
    xhat[XH_EUL + 2] = math.atan2(r10, r00)
    p = es[ES_GYRO] - es[ES_BG]
    q = es[ES_GYRO + 1] - es[ES_BG + 1]
    r = es[ES_GYRO + 2] - es[ES_BG + 2]
    xhat[XH_RATE] = p
    xhat[XH_RATE + 1] = q
    xhat[XH_RATE + 2] = r
    sph = r21 / cth
    cph = r22 / cth
    tth = -r20 / cth
    xhat[XH_EUL_RATE] = p + sph * tth * q + cph * tth * r
    xhat[XH_EUL_RATE + 1] = cph * q - sph * r
    xhat[XH_EUL_RATE + 2] = (sph * q + cph * r) / cth
