"""Angle helpers shared by the stages: wrapping, Euler-rate kinematics (eq. 3), attitude error."""

from __future__ import annotations

import math

from ._jit import inline_leaf, leaf_kernel


@inline_leaf
def wrap_angle(a):
    """Angle wrapped into [-pi, pi) [rad]."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@inline_leaf
def euler_rates(phi, theta, p, q, r):
    """(phi', theta', psi') [rad/s] from the body rates p, q, r [rad/s], eq. (3)."""
    sph = math.sin(phi)
    cph = math.cos(phi)
    cth = math.cos(theta)
    tth = math.tan(theta)
    return p + sph * tth * q + cph * tth * r, cph * q - sph * r, (sph * q + cph * r) / cth


@leaf_kernel
def attitude_error_angle(phi_a, theta_a, psi_a, phi_b, theta_b, psi_b):
    """Angle [rad] of the rotation between two attitudes given as eq. (1) Euler angles:
    2 atan2(|v|, |w|) of the quaternion q_a^* q_b, q = q_z(psi) q_y(theta) q_x(phi)."""
    w1, x1, y1, z1 = _quat(phi_a, theta_a, psi_a)
    w2, x2, y2, z2 = _quat(phi_b, theta_b, psi_b)
    # conj(q1) * q2
    w = w1 * w2 + x1 * x2 + y1 * y2 + z1 * z2
    x = w1 * x2 - x1 * w2 - y1 * z2 + z1 * y2
    y = w1 * y2 + x1 * z2 - y1 * w2 - z1 * x2
    z = w1 * z2 - x1 * y2 + y1 * x2 - z1 * w2
    return 2.0 * math.atan2(math.sqrt(x * x + y * y + z * z), abs(w))


@inline_leaf
def _quat(phi, theta, psi):
    cr = math.cos(0.5 * phi)
    sr = math.sin(0.5 * phi)
    cp = math.cos(0.5 * theta)
    sp = math.sin(0.5 * theta)
    cy = math.cos(0.5 * psi)
    sy = math.sin(0.5 * psi)
    return (
        cy * cp * cr + sy * sp * sr,
        cy * cp * sr - sy * sp * cr,
        cy * sp * cr + sy * cp * sr,
        sy * cp * cr - cy * sp * sr,
    )
