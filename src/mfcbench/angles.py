"""Angle helpers shared by the stages: wrapping, Euler-rate kinematics (eq. 3), attitude error,
and the memo of sines and cosines two stages need of one angle."""

from __future__ import annotations

import math

import numpy as np

from ._jit import inline_leaf, inlined_kernel

_TWO_PI = 2.0 * math.pi


@inline_leaf
def wrap_angle(a):
    """Angle wrapped into [-pi, pi) [rad]: (a + pi) mod 2 pi - pi with Python's float modulo,
    bit for bit, without the library fmod call in the common case: for a + pi in [-2 pi, 2 pi)
    the modulo is a + pi or a + pi + 2 pi (fmod is exact there and Python's modulo adds the
    divisor to a negative remainder); elsewhere the modulo itself."""
    x = a + math.pi
    if x >= 0.0 and x < _TWO_PI:
        m = x
    elif x < 0.0 and x >= -_TWO_PI:
        m = x + _TWO_PI
    else:
        m = x % _TWO_PI
    return m - math.pi


@inline_leaf
def euler_rates(phi, theta, p, q, r):
    """(phi', theta', psi') [rad/s] from the body rates p, q, r [rad/s], eq. (3)."""
    return euler_rates_of(math.sin(phi), math.cos(phi), math.cos(theta), math.tan(theta), p, q, r)


@inline_leaf
def euler_rates_of(sph, cph, cth, tth, p, q, r):
    """Eq. (3) from sin phi, cos phi, cos theta, tan theta: for a caller that keeps them."""
    return p + sph * tth * q + cph * tth * r, cph * q - sph * r, (sph * q + cph * r) / cth


@inline_leaf
def memo_cos(x, memo, k):
    """cos x, read from the entry memo[k:k + 3] = (angle, cos, sin) when its angle is x (the
    bits cos would give: cos(-0.0) = cos(0.0)), else computed and kept there. For the cosines
    that two stages need of one value (layout: sim.contracts, trig_memo)."""
    if memo[k] == x:
        return memo[k + 1]
    c = math.cos(x)
    memo_put(memo, k, x, c, np.nan)
    return c


@inline_leaf
def memo_sincos(x, memo, k):
    """(sin x, cos x) by the entry memo[k:k + 3] as :func:`memo_cos`; a hit needs the sine
    (not NaN) and the angle's sign (sin(-0.0) is -0.0)."""
    if (
        memo[k] == x
        and not math.isnan(memo[k + 2])
        and math.copysign(1.0, memo[k]) == math.copysign(1.0, x)
    ):
        return memo[k + 2], memo[k + 1]
    s = math.sin(x)
    c = math.cos(x)
    memo_put(memo, k, x, c, s)
    return s, c


@inline_leaf
def memo_put(memo, k, x, c, s):
    """The entry memo[k:k + 3] = (x, c, s): an angle x [rad], its cosine c and its sine s (NaN
    when not known); only ever the functions of x (the readers above rely on it)."""
    memo[k] = x
    memo[k + 1] = c
    memo[k + 2] = s


@inlined_kernel
def attitude_error_angle(phi_a, theta_a, psi_a, phi_b, theta_b, psi_b):
    """Angle [rad] of the rotation between two attitudes given as eq. (1) Euler angles:
    2 atan2(|v|, |w|) of the quaternion q_a^* q_b, q = q_z(psi) q_y(theta) q_x(phi).

    Equal angles (as values: +0.0 == -0.0) are one attitude, and the angle is exactly 0: the
    product q_a^* q_b of two rounded quaternions would leave a rounding residue of about 1e-17
    rad (the estimation error of ideal sensing would not be zero), and costs six sines and
    cosines and an arctangent at every controller sample."""
    if phi_a == phi_b and theta_a == theta_b and psi_a == psi_b:
        return 0.0
    w1, x1, y1, z1 = _quat(phi_a, theta_a, psi_a)
    w2, x2, y2, z2 = _quat(phi_b, theta_b, psi_b)
    return _relative_angle(w1, x1, y1, z1, w2, x2, y2, z2)


@inline_leaf
def _relative_angle(w1, x1, y1, z1, w2, x2, y2, z2):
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


@inline_leaf
def memo_clear(memo):
    """Every entry of the memo empty (a NaN angle matches no angle)."""
    for k in range(memo.shape[0]):
        memo[k] = np.nan
