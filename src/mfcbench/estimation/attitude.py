"""Rotation helpers of the estimators: quaternions (w, x, y, z), body -> R_E, and the eq. (1)
X-Y-Z Tait-Bryan angles R = Rz(psi) Ry(theta) Rx(phi). Scalar kernels returning tuples (no
allocation). Quaternion algebra: Sola, "Quaternion kinematics for the error-state Kalman
filter" (arXiv:1711.02508, 2017), sections 1-4 (Hamilton convention).
"""

from __future__ import annotations

import math

from .._jit import inline_leaf, leaf_kernel


@inline_leaf
def quat_from_euler(phi, theta, psi):
    """q = qz(psi) (x) qy(theta) (x) qx(phi), the quaternion of eq. (1)."""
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


@inline_leaf
def rot_from_quat(w, x, y, z):
    """Rotation matrix body -> R_E, row major (r00, r01, ..., r22)."""
    return (
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    )


@inline_leaf
def euler_from_quat(w, x, y, z):
    """(phi, theta, psi) of eq. (1): phi = atan2(r21, r22), theta = -asin(r20),
    psi = atan2(r10, r00)."""
    r20 = 2.0 * (x * z - w * y)
    r21 = 2.0 * (y * z + w * x)
    r22 = 1.0 - 2.0 * (x * x + y * y)
    r10 = 2.0 * (x * y + w * z)
    r00 = 1.0 - 2.0 * (y * y + z * z)
    return math.atan2(r21, r22), -math.asin(min(1.0, max(-1.0, r20))), math.atan2(r10, r00)


@inline_leaf
def quat_mul(aw, ax, ay, az, bw, bx, by, bz):
    """Hamilton product a (x) b."""
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


@inline_leaf
def quat_exp(a, b, c):
    """exp of the rotation vector (a, b, c) [rad]: (cos(|v|/2), sin(|v|/2) v/|v|), by its Taylor
    series to |v|^4 (error below 1e-12 for |v| < 0.05 rad, i.e. 50 rad/s at 1 kHz)."""
    t2 = a * a + b * b + c * c
    cw = 1.0 - t2 / 8.0 + t2 * t2 / 384.0
    s = 0.5 - t2 / 48.0 + t2 * t2 / 3840.0
    return cw, s * a, s * b, s * c


@inline_leaf
def quat_normalize(es, i):
    """Normalise the quaternion stored at es[i:i+4] in place."""
    n = 1.0 / math.sqrt(es[i] ** 2 + es[i + 1] ** 2 + es[i + 2] ** 2 + es[i + 3] ** 2)
    for k in range(4):
        es[i + k] *= n


@leaf_kernel
def euler_rates_eq3(phi, theta, p, q, r):
    """(phi', theta', psi') from the body rates, eq. (3) (the closed loop's own operations)."""
    sph = math.sin(phi)
    cph = math.cos(phi)
    cth = math.cos(theta)
    tth = math.tan(theta)
    return p + sph * tth * q + cph * tth * r, cph * q - sph * r, (sph * q + cph * r) / cth


@leaf_kernel
def body_rates_eq3(phi, theta, dphi, dtheta, dpsi):
    """Inverse of eq. (3): (p, q, r) from the Euler rates."""
    sph = math.sin(phi)
    cph = math.cos(phi)
    sth = math.sin(theta)
    cth = math.cos(theta)
    return dphi - sth * dpsi, cph * dtheta + sph * cth * dpsi, -sph * dtheta + cph * cth * dpsi


@inline_leaf
def wrap_pi(a):
    """Angle wrapped into (-pi, pi]."""
    return math.pi - (math.pi - a) % (2.0 * math.pi)
