"""Complementary filter: an explicit complementary attitude filter on SO(3) and a linear
Kalman filter on position and velocity driven by the accelerometer.

Attitude (current time, every IMU sample, interval T; Mahony, Hamel, Pflimlin, "Nonlinear
complementary filters on the special orthogonal group", IEEE TAC 53(5), 2008, eq. 13 with one
vector measurement): v = f / |f| the measured specific-force direction, v_hat = R_hat^T r / |r|
the direction expected, r = a_c + g e3, e = v x v_hat; b_hat' = -k_I e,
R_hat' = R_hat [w - b_hat + k_P e]x.
The tilt correction is skipped while | |f| - g | > gate g (acceleration or free fall).
Acceleration compensation: a_c is the low-passed (time constant E_ACC_TAU) derivative of the
position filter's velocity, which the position measurements keep right on average, so that a
sustained acceleration does not tilt the estimate (with E_ACC_TAU = 0, a_c = 0: the classical
filter, whose tilt error under a sustained horizontal acceleration a is about a / g).
Heading (at its samples, period T_h): e_psi = wrap(psi_m - psi_hat(t_stamp)), with psi_hat at
the time of validity taken from the filter's own history (the delayed sample is compared with
the estimate it describes; the correction of a constant-gain filter is then applied on arrival):
R_hat <- Rz(min(1, k_h T_h) e_psi) R_hat, b_hat -= k_Ih T_h e_psi R_hat^T e3.

Position and velocity (per axis, decoupled): x = (p, v), input a = R_hat f - g e3 from the
attitude filter, F = [[1, T], [0, 1]], B = (T^2/2, T), process noise of a white acceleration of
density q: Q = q [[T^3/3, T^2/2], [T^2/2, T]] (Bar-Shalom, Li, Kirubarajan, "Estimation with
Applications to Tracking and Navigation", 2001, section 6.2.2). Updates: position, GNSS
velocity, barometer (z). Delayed samples are fused at their time of validity on a horizon that
trails the present by the largest latency; the current-time state is the horizon state
propagated with the stored inputs, and because the filter is linear an update (dp, dv) at the
horizon moves the current state by exactly (dp + dv (t - t_h), dv).

Reads/writes es: ES_OQ (attitude, current time), ES_BG, ES_P/ES_V (horizon), ES_OP/ES_OV
(current), ES_KF (P_pp, P_pv, P_vv per axis); eb[S_IMU] slots EB_AW, EB_YAW (inputs and yaw
history). Units: m, m/s, rad, rad/s, m/s^2.
"""

from __future__ import annotations

import math

from .._jit import inline_leaf, leaf_kernel
from .attitude import (
    euler_from_quat,
    quat_exp,
    quat_from_euler,
    quat_mul,
    quat_normalize,
    rot_from_quat,
    wrap_pi,
)
from .layout import (
    E_ACC_GATE,
    E_ACC_TAU,
    E_G,
    E_HDG_PERIOD,
    E_K_HDG,
    E_KI_ATT,
    E_KI_HDG,
    E_KP_ATT,
    E_P0,
    E_Q_ACC,
    EB_AW,
    EB_STEP,
    EB_VALID,
    EB_YAW,
    ES_ACOMP,
    ES_BA,
    ES_BG,
    ES_KF,
    ES_OP,
    ES_OQ,
    ES_OV,
    ES_P,
    ES_V,
    ES_VPREV,
)


@inline_leaf
def cf_init(ep, es, xinit):
    for i in range(3):
        es[ES_P + i] = xinit[i]
        es[ES_V + i] = xinit[3 + i]
        es[ES_OP + i] = xinit[i]
        es[ES_OV + i] = xinit[3 + i]
        es[ES_BG + i] = 0.0
        es[ES_BA + i] = 0.0
        es[ES_KF + 3 * i] = ep[E_P0]
        es[ES_KF + 3 * i + 1] = 0.0
        es[ES_KF + 3 * i + 2] = ep[E_P0 + 1]
    for i in range(3):
        es[ES_ACOMP + i] = 0.0
        es[ES_VPREV + i] = xinit[3 + i]
    w, x, y, z = quat_from_euler(xinit[6], xinit[7], xinit[8])
    es[ES_OQ] = w
    es[ES_OQ + 1] = x
    es[ES_OQ + 2] = y
    es[ES_OQ + 3] = z


@inline_leaf
def cf_imu(ep, es, eb_row, gx, gy, gz, ax, ay, az, T):
    """Current-time attitude and output position/velocity over one IMU interval; stores the
    world acceleration and the yaw estimate in the IMU sample's buffer row eb_row."""
    g = ep[E_G]
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot_from_quat(
        es[ES_OQ], es[ES_OQ + 1], es[ES_OQ + 2], es[ES_OQ + 3]
    )
    ex = 0.0
    ey = 0.0
    ez = 0.0
    fn = math.sqrt(ax * ax + ay * ay + az * az)
    if abs(fn - g) < ep[E_ACC_GATE] * g and fn > 0.0:
        vx = ax / fn
        vy = ay / fn
        vz = az / fn
        # reference direction r = a_c + g e3 in R_E, expected in R_B: v_hat = R^T r / |r|
        cx = es[ES_ACOMP]
        cy = es[ES_ACOMP + 1]
        cz = es[ES_ACOMP + 2] + g
        cn = 1.0 / math.sqrt(cx * cx + cy * cy + cz * cz)
        hx = (r00 * cx + r10 * cy + r20 * cz) * cn
        hy = (r01 * cx + r11 * cy + r21 * cz) * cn
        hz = (r02 * cx + r12 * cy + r22 * cz) * cn
        ex = vy * hz - vz * hy
        ey = vz * hx - vx * hz
        ez = vx * hy - vy * hx
    ki = ep[E_KI_ATT]
    kp = ep[E_KP_ATT]
    es[ES_BG] -= ki * ex * T
    es[ES_BG + 1] -= ki * ey * T
    es[ES_BG + 2] -= ki * ez * T
    wx = gx - es[ES_BG] + kp * ex
    wy = gy - es[ES_BG + 1] + kp * ey
    wz = gz - es[ES_BG + 2] + kp * ez
    dw, dx, dy, dz = quat_exp(wx * T, wy * T, wz * T)
    qw, qx, qy, qz = quat_mul(
        es[ES_OQ], es[ES_OQ + 1], es[ES_OQ + 2], es[ES_OQ + 3], dw, dx, dy, dz
    )
    es[ES_OQ] = qw
    es[ES_OQ + 1] = qx
    es[ES_OQ + 2] = qy
    es[ES_OQ + 3] = qz
    quat_normalize(es, ES_OQ)
    # world acceleration at the sample, with the attitude at the sample
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rot_from_quat(
        es[ES_OQ], es[ES_OQ + 1], es[ES_OQ + 2], es[ES_OQ + 3]
    )
    awx = r00 * ax + r01 * ay + r02 * az
    awy = r10 * ax + r11 * ay + r12 * az
    awz = r20 * ax + r21 * ay + r22 * az - g
    eb_row[EB_AW] = awx
    eb_row[EB_AW + 1] = awy
    eb_row[EB_AW + 2] = awz
    eb_row[EB_YAW] = math.atan2(r10, r00)
    hT2 = 0.5 * T * T
    es[ES_OP] += es[ES_OV] * T + awx * hT2
    es[ES_OP + 1] += es[ES_OV + 1] * T + awy * hT2
    es[ES_OP + 2] += es[ES_OV + 2] * T + awz * hT2
    es[ES_OV] += awx * T
    es[ES_OV + 1] += awy * T
    es[ES_OV + 2] += awz * T
    tau = ep[E_ACC_TAU]
    if tau > 0.0:
        alpha = T / (tau + T)
        for i in range(3):
            a_inst = (es[ES_OV + i] - es[ES_VPREV + i]) / T
            es[ES_ACOMP + i] += alpha * (a_inst - es[ES_ACOMP + i])
            es[ES_VPREV + i] = es[ES_OV + i]


@inline_leaf
def cf_heading(ep, es, eb_imu, stamp_step, yaw):
    """Heading correction from a sample valid at stamp_step (yaw estimate of that step from the
    IMU history when it is still there, else the current one)."""
    slot = stamp_step % eb_imu.shape[0]
    if eb_imu[slot, EB_VALID] > 0.5 and int(eb_imu[slot, EB_STEP]) == stamp_step:
        yaw_then = eb_imu[slot, EB_YAW]
    else:
        _, _, yaw_then = euler_from_quat(es[ES_OQ], es[ES_OQ + 1], es[ES_OQ + 2], es[ES_OQ + 3])
    e = wrap_pi(yaw - yaw_then)
    th = ep[E_HDG_PERIOD]
    k = min(1.0, ep[E_K_HDG] * th)
    half = 0.5 * k * e
    qw, qx, qy, qz = quat_mul(
        math.cos(half),
        0.0,
        0.0,
        math.sin(half),
        es[ES_OQ],
        es[ES_OQ + 1],
        es[ES_OQ + 2],
        es[ES_OQ + 3],
    )
    es[ES_OQ] = qw
    es[ES_OQ + 1] = qx
    es[ES_OQ + 2] = qy
    es[ES_OQ + 3] = qz
    quat_normalize(es, ES_OQ)
    _, _, _, _, _, _, r20, r21, r22 = rot_from_quat(qw, qx, qy, qz)
    kb = ep[E_KI_HDG] * th * e
    es[ES_BG] -= kb * r20
    es[ES_BG + 1] -= kb * r21
    es[ES_BG + 2] -= kb * r22


@inline_leaf
def cf_kf_predict(ep, es, awx, awy, awz, T):
    """Horizon position/velocity prediction over T with the stored world acceleration."""
    q = ep[E_Q_ACC]
    hT2 = 0.5 * T * T
    for i in range(3):
        a = awx if i == 0 else (awy if i == 1 else awz)
        es[ES_P + i] += es[ES_V + i] * T + a * hT2
        es[ES_V + i] += a * T
        k = ES_KF + 3 * i
        ppp = es[k]
        ppv = es[k + 1]
        pvv = es[k + 2]
        es[k] = ppp + 2.0 * T * ppv + T * T * pvv + q * T * T * T / 3.0
        es[k + 1] = ppv + T * pvv + q * hT2
        es[k + 2] = pvv + q * T


@leaf_kernel
def cf_kf_update(es, axis, on_velocity, z, r, dt_ahead):
    """Scalar update of one axis at the horizon (position, or velocity when on_velocity), and
    the same correction carried to the current-time state dt_ahead [s] later."""
    k = ES_KF + 3 * axis
    ppp = es[k]
    ppv = es[k + 1]
    pvv = es[k + 2]
    if on_velocity:
        s = pvv + r
        k0 = ppv / s
        k1 = pvv / s
        y = z - es[ES_V + axis]
        es[k] = ppp - ppv * ppv / s
        es[k + 1] = ppv - ppv * pvv / s
        es[k + 2] = pvv - pvv * pvv / s
    else:
        s = ppp + r
        k0 = ppp / s
        k1 = ppv / s
        y = z - es[ES_P + axis]
        es[k] = ppp - ppp * ppp / s
        es[k + 1] = ppv - ppp * ppv / s
        es[k + 2] = pvv - ppv * ppv / s
    dp = k0 * y
    dv = k1 * y
    es[ES_P + axis] += dp
    es[ES_V + axis] += dv
    es[ES_OP + axis] += dp + dv * dt_ahead
    es[ES_OV + axis] += dv
