"""The exact discretisation of the Dryden shaping filters and their recursions.

Each filter of :class:`mfcbench.disturbances.dryden.DrydenTurbulence` is written in normalised
time s' = T s (T = L/V) as a unit-variance process: 1/(1 + s') for u (an exact AR(1)),
(1 + sqrt3 s')/(1 + s')^2 for v and w (expm and the Van Loan noise covariance in closed form).
Driven by unit Gaussian innovations over the normalised steps tau_k = V_k dt_k / L_k, the state
keeps its stationary covariance whatever tau_k. Constant tau runs vectorised through scipy's
lfilter (an equivalent ARMA recursion), varying tau through a compiled per-step recursion; both
give the same result.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import kernel
from .wind_model import FloatArray

_SQRT3 = math.sqrt(3.0)


def _first_order(tau: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Exact AR(1) of the unit-variance 1/(1 + s') process over normalised time tau = V dt / L:
    x+ = a x + b e, a = exp(-tau), b = sqrt(1 - a^2)."""
    return np.exp(-tau), np.sqrt(-np.expm1(-2.0 * tau))


def _second_order(tau: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Exact discretisation over normalised time tau of the (1 + sqrt3 s')/(1 + s')^2 filter.

    State x = (y1, y1'), y1'' + 2 y1' + y1 = unit white noise, output x1 + sqrt3 x2 (unit
    variance, stationary state covariance I/4). Phi = expm(A tau) = e^-tau [[1+tau, tau],
    [-tau, 1-tau]]; Q = int_0^tau Phi(s) B B^T Phi(s)^T ds (Van Loan) in closed form with
    I_n = int_0^tau s^n e^-2s ds = n!/2^(n+1) P(n+1, 2 tau). Returns (Phi, chol(Q)), (..., 2, 2).
    """
    e = np.exp(-tau)
    phi = np.empty((*tau.shape, 2, 2))
    phi[..., 0, 0] = e * (1.0 + tau)
    phi[..., 0, 1] = e * tau
    phi[..., 1, 0] = -e * tau
    phi[..., 1, 1] = e * (1.0 - tau)
    from scipy import special  # imported here: scipy costs ~0.5 s at start-up

    i0 = -0.5 * np.expm1(-2.0 * tau)
    i1 = 0.25 * special.gammainc(2.0, 2.0 * tau)
    i2 = 0.25 * special.gammainc(3.0, 2.0 * tau)
    q11, q12, q22 = i2, i1 - i2, i0 - 2.0 * i1 + i2
    chol = np.zeros_like(phi)
    chol[..., 0, 0] = np.sqrt(q11)
    chol[..., 1, 0] = q12 / chol[..., 0, 0]
    chol[..., 1, 1] = np.sqrt(np.maximum((q11 * q22 - q12**2) / q11, 0.0))
    return phi, chol


_C_LATERAL = np.array([1.0, _SQRT3])


def _lateral_fast(tau: float, x0: FloatArray, innov: FloatArray) -> FloatArray:
    """Constant-coefficient lateral/vertical filter: y_k = C x_k via the equivalent ARMA(2, 1)
    recursion y_{k+2} - 2 rho y_{k+1} + rho^2 y_k = C L e_{k+1} + C (Phi - 2 rho I) L e_k."""
    n = innov.shape[0] + 1
    phi, chol = (m[0] for m in _second_order(np.array([tau])))
    y = np.empty(n)
    y[0] = _C_LATERAL @ x0
    if n > 1:
        y[1] = _C_LATERAL @ (phi @ x0 + chol @ innov[0])
    if n > 2:
        rho = math.exp(-tau)
        g1 = _C_LATERAL @ chol
        g0 = _C_LATERAL @ (phi - 2.0 * rho * np.eye(2)) @ chol
        r = innov[1:] @ g1 + innov[:-1] @ g0
        from scipy import signal  # imported here: scipy.signal costs ~0.5 s at start-up

        den = [1.0, -2.0 * rho, rho * rho]
        zi = signal.lfiltic([1.0], den, y=[y[1], y[0]])
        y[2:] = signal.lfilter([1.0], den, r, zi=zi)[0]
    return y


def _filters_fast(tau: tuple[float, float, float], z0: FloatArray, innov: FloatArray) -> FloatArray:
    n = innov.shape[0] + 1
    out = np.empty((n, 3))
    out[0, 0] = z0[0]
    if n > 1:
        from scipy import signal

        a, b = (float(x) for x in _first_order(np.array(tau[0])))
        out[1:, 0] = signal.lfilter([b], [1.0, -a], innov[:, 0], zi=[a * z0[0]])[0]
    out[:, 1] = _lateral_fast(tau[1], 0.5 * z0[1:3], innov[:, 1:3])
    out[:, 2] = _lateral_fast(tau[2], 0.5 * z0[3:5], innov[:, 3:5])
    return out


def _loop_coefficients(tau: FloatArray) -> FloatArray:
    """The (N-1, 16) rows of ``_recursion`` for the (N-1, 3) normalised steps tau (u, v, w)."""
    a_u, b_u = _first_order(tau[:, 0])
    phi_v, l_v = _second_order(tau[:, 1])
    phi_w, l_w = _second_order(tau[:, 2])
    coeffs = np.column_stack(
        [
            a_u,
            b_u,
            phi_v.reshape(-1, 4),
            l_v[:, 0, 0],
            l_v[:, 1, 0],
            l_v[:, 1, 1],
            phi_w.reshape(-1, 4),
            l_w[:, 0, 0],
            l_w[:, 1, 0],
            l_w[:, 1, 1],
        ]
    )
    return np.ascontiguousarray(coeffs)


@kernel
def _recursion(coeffs, z0, innov):
    """The time-varying Dryden recursion over (N-1, 16) coefficient rows (a_u, b_u, Phi_v,
    L_v, Phi_w, L_w of ``_loop_coefficients``) and (N-1, 5) unit innovations -> (N, 3)."""
    n = innov.shape[0] + 1
    out = np.empty((n, 3))
    xu = z0[0]
    v1 = 0.5 * z0[1]
    v2 = 0.5 * z0[2]
    w1 = 0.5 * z0[3]
    w2 = 0.5 * z0[4]
    sq3 = math.sqrt(3.0)
    out[0, 0] = xu
    out[0, 1] = v1 + sq3 * v2
    out[0, 2] = w1 + sq3 * w2
    for k in range(n - 1):
        c = coeffs[k]
        e = innov[k]
        xu = c[0] * xu + c[1] * e[0]
        nv1 = c[2] * v1 + c[3] * v2 + c[6] * e[1]
        nv2 = c[4] * v1 + c[5] * v2 + c[7] * e[1] + c[8] * e[2]
        v1 = nv1
        v2 = nv2
        nw1 = c[9] * w1 + c[10] * w2 + c[13] * e[3]
        nw2 = c[11] * w1 + c[12] * w2 + c[14] * e[3] + c[15] * e[4]
        w1 = nw1
        w2 = nw2
        out[k + 1, 0] = xu
        out[k + 1, 1] = v1 + sq3 * v2
        out[k + 1, 2] = w1 + sq3 * w2
    return out
