"""Attitude representations: unit quaternion <-> rotation matrix R <-> the paper's Euler angles.

The paper's attitude is the X-Y-Z Tait-Bryan sequence, ``R = Rz(psi) Ry(theta) Rx(phi)`` (eq. 1),
R taking body vectors to R_E. Its kinematics (eq. 3) are singular at theta = +-pi/2, so the full
model integrates a unit quaternion q = (q_w, q_x, q_y, q_z) instead,

    q' = 1/2 q (x) (0, p, q, r)        (body rates, Hamilton product; e.g. Sola 2017, eq. 212)

renormalised after every RK4 step, and the Euler angles are extracted from R when someone needs
them. Every function here is a scalar numba kernel; angles in rad, rates in rad/s.
"""

from __future__ import annotations

import math

from .. import trig
from .._jit import inline_leaf, piece

__all__ = [
    "euler_rates",
    "euler_to_quat",
    "euler_to_rot",
    "quat_derivative",
    "quat_to_euler",
    "quat_to_rot",
    "rot_to_euler",
]


@piece
def euler_to_rot(phi, theta, psi):
    """R = Rz(psi) Ry(theta) Rx(phi), eq. (1), as (r00, r01, r02, r10, ..., r22) (row major)."""
    sph = math.sin(phi)
    cph = math.cos(phi)
    sth = math.sin(theta)
    cth = math.cos(theta)
    sps = math.sin(psi)
    cps = math.cos(psi)
    return (
        cps * cth,
        cps * sth * sph - sps * cph,
        cps * sth * cph + sps * sph,
        sps * cth,
        sps * sth * sph + cps * cph,
        sps * sth * cph - cps * sph,
        -sth,
        cth * sph,
        cth * cph,
    )


@piece
def quat_to_rot(qw, qx, qy, qz):
    """R of the quaternion q (row major). Exact rotation for any q != 0: the factor 2/|q|^2
    divides out the norm, so intermediate RK4 stages (slightly off the unit sphere) stay
    rigid."""
    s = 2.0 / (qw * qw + qx * qx + qy * qy + qz * qz)
    return (
        1.0 - s * (qy * qy + qz * qz),
        s * (qx * qy - qw * qz),
        s * (qx * qz + qw * qy),
        s * (qx * qy + qw * qz),
        1.0 - s * (qx * qx + qz * qz),
        s * (qy * qz - qw * qx),
        s * (qx * qz - qw * qy),
        s * (qy * qz + qw * qx),
        1.0 - s * (qx * qx + qy * qy),
    )


@inline_leaf
def rot_to_euler(r00, r10, r20, r21, r22):
    """(phi, theta, psi) of eq. (1) from the entries of R: theta = atan2(-r20, hypot(r00, r10))
    (accurate near +-pi/2, where asin is not), phi = atan2(r21, r22), psi = atan2(r10, r00) in
    [-pi, pi]. At theta = +-pi/2 exactly only phi -/+ psi is defined; psi = 0 is returned there
    only if r00 = r10 = 0 (atan2(0, 0) = 0). atan2 is :func:`mfcbench.trig.atan2`: the same bits
    on every machine. Inlined at numba IR level: as a piece, too large for LLVM's inliner, it
    stayed a call, and a loop over lanes calling it ran scalar."""
    theta = trig.atan2(-r20, math.sqrt(r00 * r00 + r10 * r10))
    phi = trig.atan2(r21, r22)
    psi = trig.atan2(r10, r00)
    return phi, theta, psi


@inline_leaf
def quat_to_euler(qw, qx, qy, qz):
    """(phi, theta, psi) of eq. (1) from a quaternion (any norm)."""
    r00, _, _, r10, _, _, r20, r21, r22 = quat_to_rot(qw, qx, qy, qz)
    return rot_to_euler(r00, r10, r20, r21, r22)


@piece
def euler_to_quat(phi, theta, psi):
    """Unit quaternion of R = Rz(psi) Ry(theta) Rx(phi): q = q_z(psi) (x) q_y(theta) (x) q_x(phi),
    with q_w >= 0 at zero angles."""
    ch = math.cos(0.5 * phi)
    sh = math.sin(0.5 * phi)
    ct = math.cos(0.5 * theta)
    st = math.sin(0.5 * theta)
    cs = math.cos(0.5 * psi)
    ss = math.sin(0.5 * psi)
    return (
        ch * ct * cs + sh * st * ss,
        sh * ct * cs - ch * st * ss,
        ch * st * cs + sh * ct * ss,
        ch * ct * ss - sh * st * cs,
    )


@piece
def quat_derivative(qw, qx, qy, qz, p, q, r):
    """q' = 1/2 q (x) (0, w) for body rates w = (p, q, r) [rad/s]."""
    return (
        -0.5 * (qx * p + qy * q + qz * r),
        0.5 * (qw * p + qy * r - qz * q),
        0.5 * (qw * q + qz * p - qx * r),
        0.5 * (qw * r + qx * q - qy * p),
    )


@piece
def euler_rates(phi, theta, p, q, r):
    """(phi', theta', psi') from the body rates, eq. (3) (singular at theta = +-pi/2)."""
    sph = math.sin(phi)
    cph = math.cos(phi)
    cth = math.cos(theta)
    tth = math.sin(theta) / cth
    return p + sph * tth * q + cph * tth * r, cph * q - sph * r, (sph * q + cph * r) / cth
