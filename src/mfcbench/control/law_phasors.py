"""A channel's control law linearised about hover, as phasors: the law of
``control.channel.channel_step`` (PID terms with the sampled integral, the model-free
estimators, the boundary layer's linear gain K_s / Phi, ADRC's reduced-order ESO) as a
linear combination of its inputs with coefficients complex per frequency on z = exp(j w T),
and the input its estimator believes acted (the command, or through the nominal motor lag).
The loops of :mod:`mfcbench.control.margins` close these around the plant's phasors."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

CArray = NDArray[np.complex128]


@dataclass(frozen=True)
class LawModel:
    """One channel's law, linearised: kind (control.layout.KIND_NAMES), gains K_P [1/s^2],
    K_I [1/s^3], K_D [1/s], the boundary-layer slope K_s / Phi [1/s^2 per unit of s],
    ADRC observer bandwidth w_o [rad/s], iPID's alpha / beta_nominal [-], the estimator
    (``finite_difference`` with filter_tau_s, ``algebraic`` with its (2, N) weights, ``exact``),
    and input_tau_s [s], the motor time constant through which the estimator sees its own
    previous output (0: the command itself)."""

    kind: str
    kp: float
    ki: float
    kd: float
    ks_over_phi: float = 0.0
    observer_bandwidth: float = 0.0
    alpha_ratio: float = 1.0
    differentiator: str = "finite_difference"
    filter_tau_s: float = 0.0
    weights: tuple[tuple[float, ...], tuple[float, ...]] | None = None
    input_tau_s: float = 0.0


_INPUTS = ("y", "yd", "acc", "r", "rd", "rdd", "ua")


class _Lin:
    """A signal as a linear combination of the law's inputs, coefficients complex per frequency."""

    def __init__(self, terms: dict[str, CArray | complex | float]) -> None:
        self.t = dict(terms)

    def __add__(self, other: _Lin) -> _Lin:
        out = dict(self.t)
        for k, v in other.t.items():
            out[k] = out[k] + v if k in out else v
        return _Lin(out)

    def __sub__(self, other: _Lin) -> _Lin:
        return self + other * -1.0

    def __mul__(self, c: CArray | complex | float) -> _Lin:
        return _Lin({k: v * c for k, v in self.t.items()})

    __rmul__ = __mul__

    def get(self, k: str, like: CArray) -> CArray:
        """The coefficient of input ``k`` per frequency (0 if absent), shaped like ``like``."""
        return np.asarray(self.t.get(k, 0.0) * np.ones_like(like))


def _fir(w: tuple[float, ...], zi: CArray) -> CArray:
    """sum_j w[j] z^-(N-1-j) (Horner): the window's newest sample is the last slot."""
    out = np.zeros_like(zi)
    for wj in w:
        out = out * zi + wj
    return out


@lru_cache(maxsize=512)
def _eso_reduced(omega_o: float, dt: float) -> NDArray[np.float64]:
    """Reduced-order ESO on the measured rate (same matrices as control.config)."""
    from .config import eso_matrices

    return eso_matrices(omega_o, dt)


def law_response(law: LawModel, zi: CArray, dt: float, beta: float = 1.0) -> _Lin:
    """The law's output u = sum_k K_k(z) input_k, inputs: measured y, y', oracle acceleration,
    reference r, r', r'' and the input ``ua`` that acted over the last sample (so that the
    estimator term is -beta_c ua, beta_c = alpha for iPID, beta otherwise). Mirrors
    control.channel.channel_step."""
    one = np.ones_like(zi)
    integ = dt / (1.0 - zi)  # ie_k = ie_{k-1} + e_k dt
    e = _Lin({"r": one, "y": -one})
    ed = _Lin({"rd": one, "yd": -one})
    ie = e * integ
    pid = law.kp * e + law.ki * ie + law.kd * ed
    rdd = _Lin({"rdd": one})
    beta_c = beta * (law.alpha_ratio if law.kind == "ipid" else 1.0)
    v = _Lin({"ua": beta_c * one})
    num = rdd + pid
    if law.kind in ("ipid", "rmfc", "smc_mfc"):
        if law.differentiator == "algebraic" and law.weights is not None:
            f_hat = _Lin({"yd": _fir(law.weights[0], zi)}) - v * _fir(law.weights[1], zi)
        else:
            ydd = (
                _Lin({"acc": one})
                if law.differentiator == "exact"
                else _Lin({"yd": (1.0 - zi) / dt})
            )
            a = dt / (law.filter_tau_s + dt)
            f_hat = (ydd - v) * (a / (1.0 - (1.0 - a) * zi))
        num = num - f_hat
    if law.kind in ("smc", "smc_mfc"):
        slide = ed + law.kd * e + law.kp * ie + law.ki * (ie * integ)
        num = num + law.ks_over_phi * slide
    if law.kind == "adrc":
        m = _eso_reduced(law.observer_bandwidth, dt)
        ad = m[0:4].reshape(2, 2)
        bv, by = m[4:6], m[6:8]
        # Z_k = Ad Z_{k-1} + Bv v_k + By y'_k  ->  Z = (I - Ad z^-1)^-1 (Bv V + By Y')
        a11 = 1.0 - ad[0, 0] * zi
        a12 = -ad[0, 1] * zi
        a21 = -ad[1, 0] * zi
        a22 = 1.0 - ad[1, 1] * zi
        det = a11 * a22 - a12 * a21
        # second row of the inverse: (-a21, a11) / det
        z3 = (v * bv[0] + _Lin({"yd": by[0] * one})) * (-a21 / det) + (
            v * bv[1] + _Lin({"yd": by[1] * one})
        ) * (a11 / det)
        num = num - z3
    return num * (1.0 / beta_c)


def acted_input(law: LawModel, zi: CArray, dt: float) -> CArray:
    """The input ``ua`` the law's estimator takes as acted over the last sample, per unit of its
    own output u: z^-1 for the command itself; with the nominal motor (input_tau_s > 0) the mean
    of the exact ZOH response over the interval (control.channel.delivered_inputs):
    a_k = p a_{k-1} + (1 - p) u_{k-1}, ua_k = (1 - c) u_{k-1} + c a_{k-1}, p = exp(-T / tau),
    c = (tau / T)(1 - p), so ua / u = z^-1 [(1 - c) + c (1 - p) z^-1 / (1 - p z^-1)]."""
    if law.input_tau_s <= 0:
        return zi
    p = math.exp(-dt / law.input_tau_s)
    c = law.input_tau_s / dt * (1.0 - p)
    return zi * ((1.0 - c) + c * (1.0 - p) * zi / (1.0 - p * zi))
