"""Error-state extended Kalman filter: 15 error states [dp dv dtheta dbg dba].

Nominal state (es[ES_P..ES_BA]): position, velocity in R_E, quaternion body -> R_E, gyro and
accelerometer biases in R_B. Attitude error is global: R_true = exp([dtheta]x) R_hat. Sola,
"Quaternion kinematics for the error-state Kalman filter" (2017): strapdown prediction (eq. 260),
error dynamics with global angular error (section 7.1.2 / eq. 436 with the global-error
Jacobian), injection (eq. 282-283, reset Jacobian taken as identity, section 6.3), update
(eq. 274-276) applied as sequential scalar updates (valid for a diagonal measurement noise).

Prediction (every IMU sample, interval T): w = gyro - bg, f = acc - ba, strapdown;
continuous error dynamics dp' = dv, dv' = -[R f]x dtheta - R dba + n_a,
dtheta' = -R dbg + n_g, dbg' = n_bg, dba' = n_ba, discretised to first order,
F = I + Fc T, Q = diag(0, q_a T, q_g T, q_bg T, q_ba T) (q: squared noise densities).
The covariance is propagated every E_COV_EPOCHS IMU samples with the summed Jacobian blocks of
those samples (sum of -[R f]x T and -R T), and always brought up to date before an update, so
that only its cost, not the time of the fusion, depends on that setting (1: per-sample
first-order propagation).

Updates: position (3 scalars, H = [I 0 0 0 0]), GNSS velocity (3, H on dv), heading
psi = atan2(r10, r00) with dpsi/dtheta = (-r20 r00 / n, -r20 r10 / n, 1), n = r00^2 + r10^2
(exact derivative under the global error), barometer (H on dp_z).

Reads/writes es (NES,): nominal state, ES_COV (15 x 15 row major), ES_ACC_A/B accumulators,
ES_SCRATCH; reads ep (NEP,). Units: m, m/s, rad, rad/s, m/s^2.
"""

from __future__ import annotations

import math

from .._jit import inline_leaf, leaf_kernel
from .attitude import quat_exp, quat_from_euler, quat_mul, quat_normalize, rot_from_quat, wrap_pi
from .inertial import strapdown
from .layout import (
    E_COV_EPOCHS,
    E_G,
    E_P0,
    E_Q_ACC,
    E_Q_BA,
    E_Q_BG,
    E_Q_GYRO,
    E_R_BARO,
    E_R_HDG,
    E_R_POS,
    E_R_VEL,
    ES_ACC_A,
    ES_ACC_B,
    ES_BA,
    ES_BG,
    ES_COV,
    ES_NCOV,
    ES_P,
    ES_Q,
    ES_SCRATCH,
    ES_TCOV,
    ES_V,
    NX_ERR,
)

_PH = ES_SCRATCH  # 15: P H^T of a scalar update
_DX = ES_SCRATCH + 15  # 15: error-state correction of a measurement group


@inline_leaf
def ekf_init(ep, es, xinit):
    """Nominal state from xinit (position, velocity, euler), zero biases, P = diag(E_P0)."""
    for i in range(3):
        es[ES_P + i] = xinit[i]
        es[ES_V + i] = xinit[3 + i]
        es[ES_BG + i] = 0.0
        es[ES_BA + i] = 0.0
    w, x, y, z = quat_from_euler(xinit[6], xinit[7], xinit[8])
    es[ES_Q] = w
    es[ES_Q + 1] = x
    es[ES_Q + 2] = y
    es[ES_Q + 3] = z
    for i in range(NX_ERR * NX_ERR):
        es[ES_COV + i] = 0.0
    for i in range(NX_ERR):
        es[ES_COV + i * NX_ERR + i] = ep[E_P0 + i // 3]
    for i in range(9):
        es[ES_ACC_A + i] = 0.0
        es[ES_ACC_B + i] = 0.0
    es[ES_NCOV] = 0.0
    es[ES_TCOV] = 0.0


@inline_leaf
def ekf_predict(ep, es, gx, gy, gz, ax, ay, az, T):
    """Strapdown of the nominal state over T with the IMU sample; Jacobian accumulation."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22, fx, fy, fz = strapdown(
        es,
        ES_P,
        ES_V,
        ES_Q,
        gx - es[ES_BG],
        gy - es[ES_BG + 1],
        gz - es[ES_BG + 2],
        ax - es[ES_BA],
        ay - es[ES_BA + 1],
        az - es[ES_BA + 2],
        T,
        ep[E_G],
    )
    # -[R f]x T
    es[ES_ACC_A + 1] += fz * T
    es[ES_ACC_A + 2] -= fy * T
    es[ES_ACC_A + 3] -= fz * T
    es[ES_ACC_A + 5] += fx * T
    es[ES_ACC_A + 6] += fy * T
    es[ES_ACC_A + 7] -= fx * T
    # -R T
    es[ES_ACC_B] -= r00 * T
    es[ES_ACC_B + 1] -= r01 * T
    es[ES_ACC_B + 2] -= r02 * T
    es[ES_ACC_B + 3] -= r10 * T
    es[ES_ACC_B + 4] -= r11 * T
    es[ES_ACC_B + 5] -= r12 * T
    es[ES_ACC_B + 6] -= r20 * T
    es[ES_ACC_B + 7] -= r21 * T
    es[ES_ACC_B + 8] -= r22 * T
    es[ES_NCOV] += 1.0
    es[ES_TCOV] += T
    if es[ES_NCOV] >= ep[E_COV_EPOCHS]:
        ekf_propagate_cov(ep, es)


@leaf_kernel
def ekf_propagate_cov(ep, es):
    """P = F P F^T + Q with the accumulated F = I + sum Fc T (block-sparse products)."""
    if es[ES_NCOV] == 0.0:
        return
    T = es[ES_TCOV]
    n = NX_ERR
    c = ES_COV
    m = ES_SCRATCH
    # M = F P (the coefficients of F in locals: the stores into es would make the compiler
    # load them again for every column)
    for i in range(3):
        a0 = es[ES_ACC_A + 3 * i]
        a1 = es[ES_ACC_A + 3 * i + 1]
        a2 = es[ES_ACC_A + 3 * i + 2]
        b0 = es[ES_ACC_B + 3 * i]
        b1 = es[ES_ACC_B + 3 * i + 1]
        b2 = es[ES_ACC_B + 3 * i + 2]
        for j in range(n):
            es[m + i * n + j] = es[c + i * n + j] + T * es[c + (3 + i) * n + j]
            acc = es[c + (3 + i) * n + j]
            acc += a0 * es[c + 6 * n + j]
            acc += b0 * es[c + 12 * n + j]
            acc += a1 * es[c + 7 * n + j]
            acc += b1 * es[c + 13 * n + j]
            acc += a2 * es[c + 8 * n + j]
            acc += b2 * es[c + 14 * n + j]
            acc2 = es[c + (6 + i) * n + j]
            acc2 += b0 * es[c + 9 * n + j]
            acc2 += b1 * es[c + 10 * n + j]
            acc2 += b2 * es[c + 11 * n + j]
            es[m + (3 + i) * n + j] = acc
            es[m + (6 + i) * n + j] = acc2
    for i in range(9, n):
        for j in range(n):
            es[m + i * n + j] = es[c + i * n + j]
    # P = M F^T: upper triangle (i <= j) from the sparse rows of F, mirrored (P is symmetric);
    # one loop per block of columns j (the rows of F: dp, dv, dtheta, then the biases' identity)
    for j in range(3):
        for i in range(j + 1):
            v = es[m + i * n + j] + T * es[m + i * n + 3 + j]
            es[c + i * n + j] = v
            es[c + j * n + i] = v
    for j in range(3, 6):
        a0 = es[ES_ACC_A + 3 * (j - 3)]
        a1 = es[ES_ACC_A + 3 * (j - 3) + 1]
        a2 = es[ES_ACC_A + 3 * (j - 3) + 2]
        b0 = es[ES_ACC_B + 3 * (j - 3)]
        b1 = es[ES_ACC_B + 3 * (j - 3) + 1]
        b2 = es[ES_ACC_B + 3 * (j - 3) + 2]
        for i in range(j + 1):
            row = m + i * n
            v = es[row + j]
            v += a0 * es[row + 6]
            v += b0 * es[row + 12]
            v += a1 * es[row + 7]
            v += b1 * es[row + 13]
            v += a2 * es[row + 8]
            v += b2 * es[row + 14]
            es[c + i * n + j] = v
            es[c + j * n + i] = v
    for j in range(6, 9):
        b0 = es[ES_ACC_B + 3 * (j - 6)]
        b1 = es[ES_ACC_B + 3 * (j - 6) + 1]
        b2 = es[ES_ACC_B + 3 * (j - 6) + 2]
        for i in range(j + 1):
            row = m + i * n
            v = es[row + j]
            v += b0 * es[row + 9]
            v += b1 * es[row + 10]
            v += b2 * es[row + 11]
            es[c + i * n + j] = v
            es[c + j * n + i] = v
    for j in range(9, n):
        for i in range(j + 1):
            v = es[m + i * n + j]
            es[c + i * n + j] = v
            es[c + j * n + i] = v
    for i in range(3):
        es[c + (3 + i) * n + 3 + i] += ep[E_Q_ACC] * T
        es[c + (6 + i) * n + 6 + i] += ep[E_Q_GYRO] * T
        es[c + (9 + i) * n + 9 + i] += ep[E_Q_BG] * T
        es[c + (12 + i) * n + 12 + i] += ep[E_Q_BA] * T
    for i in range(9):
        es[ES_ACC_A + i] = 0.0
        es[ES_ACC_B + i] = 0.0
    es[ES_NCOV] = 0.0
    es[ES_TCOV] = 0.0


@inline_leaf
def _begin(ep, es):
    ekf_propagate_cov(ep, es)
    for i in range(NX_ERR):
        es[_DX + i] = 0.0


@leaf_kernel
def _scalar_update(es, i0, h0, h1, h2, innov, r):
    """One scalar measurement z = h . x[i0:i0+3] + v, var(v) = r; innov = z - h(x_nominal).
    Accumulates the correction in es[_DX] (sequential updates of one group)."""
    n = NX_ERR
    c = ES_COV
    for i in range(n):
        es[_PH + i] = (
            es[c + i * n + i0] * h0 + es[c + i * n + i0 + 1] * h1 + es[c + i * n + i0 + 2] * h2
        )
    s = h0 * es[_PH + i0] + h1 * es[_PH + i0 + 1] + h2 * es[_PH + i0 + 2] + r
    y = innov - (h0 * es[_DX + i0] + h1 * es[_DX + i0 + 1] + h2 * es[_DX + i0 + 2])
    inv = 1.0 / s
    for i in range(n):
        es[_DX + i] += es[_PH + i] * inv * y
    for i in range(n):
        ki = es[_PH + i] * inv
        for j in range(i, n):
            v = es[c + i * n + j] - ki * es[_PH + j]
            es[c + i * n + j] = v
            es[c + j * n + i] = v


@leaf_kernel
def _unit_update(es, i0, innov, r):
    """:func:`_scalar_update` for h = e_i0 (a measurement of one error state): the same
    numbers (the products by 1 and 0 left out) for a third of the work of P H^T."""
    n = NX_ERR
    c = ES_COV
    for i in range(n):
        es[_PH + i] = es[c + i * n + i0]
    s = es[_PH + i0] + r
    y = innov - es[_DX + i0]
    inv = 1.0 / s
    for i in range(n):
        es[_DX + i] += es[_PH + i] * inv * y
    for i in range(n):
        ki = es[_PH + i] * inv
        for j in range(i, n):
            v = es[c + i * n + j] - ki * es[_PH + j]
            es[c + i * n + j] = v
            es[c + j * n + i] = v


@leaf_kernel
def _inject(es):
    for i in range(3):
        es[ES_P + i] += es[_DX + i]
        es[ES_V + i] += es[_DX + 3 + i]
        es[ES_BG + i] += es[_DX + 9 + i]
        es[ES_BA + i] += es[_DX + 12 + i]
    dw, dx, dy, dz = quat_exp(es[_DX + 6], es[_DX + 7], es[_DX + 8])
    w, x, y, z = quat_mul(dw, dx, dy, dz, es[ES_Q], es[ES_Q + 1], es[ES_Q + 2], es[ES_Q + 3])
    es[ES_Q] = w
    es[ES_Q + 1] = x
    es[ES_Q + 2] = y
    es[ES_Q + 3] = z
    quat_normalize(es, ES_Q)


@inline_leaf
def ekf_fuse_position(ep, es, px, py, pz):
    _begin(ep, es)
    _unit_update(es, 0, px - es[ES_P], ep[E_R_POS])
    _unit_update(es, 1, py - es[ES_P + 1], ep[E_R_POS + 1])
    _unit_update(es, 2, pz - es[ES_P + 2], ep[E_R_POS + 2])
    _inject(es)


@inline_leaf
def ekf_fuse_velocity(ep, es, vx, vy, vz):
    _begin(ep, es)
    _unit_update(es, 3, vx - es[ES_V], ep[E_R_VEL])
    _unit_update(es, 4, vy - es[ES_V + 1], ep[E_R_VEL + 1])
    _unit_update(es, 5, vz - es[ES_V + 2], ep[E_R_VEL + 2])
    _inject(es)


@inline_leaf
def ekf_fuse_heading(ep, es, yaw):
    _begin(ep, es)
    r00, _, _, r10, _, _, r20, _, _ = rot_from_quat(
        es[ES_Q], es[ES_Q + 1], es[ES_Q + 2], es[ES_Q + 3]
    )
    nn = r00 * r00 + r10 * r10
    if nn < 1e-6:
        return  # heading undefined near theta = +-90 deg
    innov = wrap_pi(yaw - math.atan2(r10, r00))
    _scalar_update(es, 6, -r20 * r00 / nn, -r20 * r10 / nn, 1.0, innov, ep[E_R_HDG])
    _inject(es)


@inline_leaf
def ekf_fuse_baro(ep, es, z):
    _begin(ep, es)
    _unit_update(es, 2, z - es[ES_P + 2], ep[E_R_BARO])
    _inject(es)
