"""The plant stage's output: the truth vector, the only view of the state other stages get.

Reads the state x (layout of :mod:`mfcbench.dynamics.indices`, whatever the attitude
representation inside) and writes truth (NT,):

- T_POS 0:3 position in R_E [m], T_VEL 3:6 velocity in R_E [m/s]
- T_EUL 6:9 (phi, theta, psi) [rad] of eq. (1), psi in [-pi, pi]
- T_RATE 9:12 body rates (p, q, r) [rad/s]; the simplified model (eq. 19) integrates the Euler
  rates and identifies them with the body rates (its approximation, eq. 11)
- T_EUL_RATE 12:15 (phi', theta', psi') [rad/s], eq. (3)
- T_SPF 15:18 specific force R^T (a + g e3) in R_B [m/s^2] (what an accelerometer measures),
  only when ``spf`` is true (it costs one evaluation of the right-hand side), else 0

Called every simulation step by the closed loop, and row by row for open-loop trajectories.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel, leaf_kernel, piece
from .attitude import euler_rates, euler_to_rot, quat_to_euler
from .indices import (
    MODEL_SIMPLIFIED,
    NT,
    P_G,
    P_MODEL,
    T_EUL,
    T_EUL_RATE,
    T_POS,
    T_RATE,
    T_SPF,
    T_VEL,
    X_ATT,
    X_POS,
    X_QUAT,
    X_RATE,
    X_VEL,
)
from .model import derivatives

__all__ = ["euler_accel", "truth_into", "truth_rows"]


@piece
def _wrap(a):
    """Angle into [-pi, pi) (only used for the simplified model's integrated yaw)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@leaf_kernel
def truth_into(x, p, rot, cmd, dist, omega, dx, truth, spf):
    """Fill truth (NT,) from the state x. rot, cmd, dist, omega and dx are only used when spf
    is true (dx then holds dx/dt at x under cmd and dist, omega the rotor speeds)."""
    for k in range(3):
        truth[T_POS + k] = x[X_POS + k]
        truth[T_VEL + k] = x[X_VEL + k]
        truth[T_RATE + k] = x[X_RATE + k]
    simplified = int(p[P_MODEL]) == MODEL_SIMPLIFIED
    if simplified:
        phi = x[X_ATT]
        theta = x[X_ATT + 1]
        psi = _wrap(x[X_ATT + 2])
        for k in range(3):
            truth[T_EUL_RATE + k] = x[X_RATE + k]
    else:
        phi, theta, psi = quat_to_euler(x[X_QUAT], x[X_QUAT + 1], x[X_QUAT + 2], x[X_QUAT + 3])
        d1, d2, d3 = euler_rates(phi, theta, x[X_RATE], x[X_RATE + 1], x[X_RATE + 2])
        truth[T_EUL_RATE] = d1
        truth[T_EUL_RATE + 1] = d2
        truth[T_EUL_RATE + 2] = d3
    truth[T_EUL] = phi
    truth[T_EUL + 1] = theta
    truth[T_EUL + 2] = psi
    for k in range(3):
        truth[T_SPF + k] = 0.0
    if spf:
        derivatives(x, p, rot, cmd, dist, omega, dx)
        g = p[P_G]
        ax = dx[X_VEL]
        ay = dx[X_VEL + 1]
        az = dx[X_VEL + 2] + g
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = euler_to_rot(phi, theta, psi)
        truth[T_SPF] = r00 * ax + r10 * ay + r20 * az
        truth[T_SPF + 1] = r01 * ax + r11 * ay + r21 * az
        truth[T_SPF + 2] = r02 * ax + r12 * ay + r22 * az


@leaf_kernel
def euler_accel(truth, p, dx):
    """(phi'', theta'', psi'') [rad/s^2] from truth and the state derivative dx (eq. 3
    differentiated: with a = s_phi q + c_phi r, phi' = p + t_theta a, theta' = c_phi q - s_phi r,
    psi' = a / c_theta)."""
    if int(p[P_MODEL]) == MODEL_SIMPLIFIED:
        return dx[X_RATE], dx[X_RATE + 1], dx[X_RATE + 2]
    phi = truth[T_EUL]
    theta = truth[T_EUL + 1]
    q = truth[T_RATE + 1]
    r = truth[T_RATE + 2]
    dphi = truth[T_EUL_RATE]
    dth = truth[T_EUL_RATE + 1]
    dp = dx[X_RATE]
    dq = dx[X_RATE + 1]
    dr = dx[X_RATE + 2]
    sph = math.sin(phi)
    cph = math.cos(phi)
    cth = math.cos(theta)
    sth = math.sin(theta)
    a = sph * q + cph * r
    da = dphi * dth + sph * dq + cph * dr  # dth = c_phi q - s_phi r
    return (
        dp + sth / cth * da + a * dth / (cth * cth),
        -dphi * a + cph * dq - sph * dr,
        da / cth + a * sth * dth / (cth * cth),
    )


@kernel
def truth_rows(states, p, rot, out):
    """truth_into for every row of states (N, nx) into out (N, NT), without specific force."""
    nx = states.shape[1]
    x = np.empty(nx)
    dx = np.empty(nx)
    scratch = np.zeros(max(rot.shape[0], 9))
    row = np.empty(NT)
    for j in range(states.shape[0]):
        for k in range(nx):
            x[k] = states[j, k]
        truth_into(x, p, rot, scratch, scratch, scratch, dx, row, False)
        for k in range(NT):
            out[j, k] = row[k]
