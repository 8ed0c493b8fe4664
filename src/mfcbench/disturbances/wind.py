"""Wind models sampled on a time grid: constant, steps, 1-cos gust, Dryden turbulence.

Every model has ``sample(t, rng, *, airspeed_m_s, altitude_m) -> (N, 3)``: the wind velocity in
the Earth frame (Z_E up) [m/s] at the instants ``t`` [s]; the kernel holds it constant over each
sample. ``airspeed_m_s`` [m/s] and ``altitude_m`` [m] are scalars or arrays shaped like ``t``;
only the Dryden model uses them.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._jit import kernel

__all__ = [
    "FT",
    "KT",
    "MAX_ALTITUDE_M",
    "MIN_AIRSPEED_M_S",
    "MIN_ALTITUDE_M",
    "W20_BY_INTENSITY",
    "CompositeWind",
    "ConstantWind",
    "DrydenFilters",
    "DrydenTurbulence",
    "Intensity",
    "OneMinusCosineGust",
    "PreparedWind",
    "WindModel",
    "WindSteps",
    "dryden_length_scales",
    "dryden_psd",
    "dryden_sigmas",
]

FloatArray = NDArray[np.float64]
Vec3Like = Sequence[float] | NDArray[np.float64]
Intensity = Literal["light", "moderate", "severe"]

#: Foot [m] and knot [m/s].
FT = 0.3048
KT = 1852.0 / 3600.0
#: Wind speed at 20 ft W20 [m/s] per intensity (MIL-F-8785C sec. 3.7.2.3: 15, 30, 45 kt).
W20_BY_INTENSITY: dict[str, float] = {
    "light": 15.0 * KT,
    "moderate": 30.0 * KT,
    "severe": 45.0 * KT,
}
#: Validity range of the low-altitude model, 10 ft <= h <= 1000 ft; altitudes are clamped to it.
MIN_ALTITUDE_M = 10.0 * FT
MAX_ALTITUDE_M = 1000.0 * FT
#: Airspeeds below this are raised to it (the Dryden filters have time constants L/V).
MIN_AIRSPEED_M_S = 0.5

_SQRT3 = math.sqrt(3.0)


@runtime_checkable
class WindModel(Protocol):
    """Anything with the wind ``sample`` signature."""

    def sample(
        self,
        t: ArrayLike,
        rng: np.random.Generator,
        *,
        airspeed_m_s: ArrayLike,
        altitude_m: ArrayLike,
    ) -> FloatArray: ...


def _vec3(value: ArrayLike, name: str) -> tuple[float, float, float]:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite 3-vector (got {value!r})")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def _time_grid(t: ArrayLike, *, increasing: bool = False) -> FloatArray:
    arr = np.atleast_1d(np.asarray(t, dtype=np.float64))
    if arr.ndim != 1 or not np.all(np.isfinite(arr)):
        raise ValueError("t must be a finite 1-D array of times [s]")
    if increasing and arr.size > 1 and np.any(np.diff(arr) <= 0.0):
        raise ValueError("t must be strictly increasing")
    return arr


def _per_sample(value: ArrayLike, n: int, name: str) -> FloatArray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    elif arr.shape != (n,):
        raise ValueError(f"{name} must be a scalar or have the shape of t ({n},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


@dataclass(frozen=True)
class ConstantWind:
    """Constant wind ``velocity`` in the Earth frame [m/s]."""

    velocity: Vec3Like = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "velocity", _vec3(self.velocity, "velocity"))

    def sample(
        self,
        t: ArrayLike,
        rng: np.random.Generator,
        *,
        airspeed_m_s: ArrayLike,
        altitude_m: ArrayLike,
    ) -> FloatArray:
        n = _time_grid(t).size
        return np.tile(np.asarray(self.velocity, dtype=np.float64), (n, 1))


@dataclass(frozen=True)
class WindSteps:
    """Piecewise-constant wind: ``velocities[i]`` [m/s] for ``times[i] <= t < times[i+1]`` [s],
    zero before ``times[0]``. ``times`` strictly increasing."""

    times: Sequence[float]
    velocities: Sequence[Vec3Like]

    def __post_init__(self) -> None:
        times = tuple(float(x) for x in self.times)
        velocities = tuple(_vec3(v, "velocities[i]") for v in self.velocities)
        if len(times) != len(velocities):
            raise ValueError("times and velocities must have the same length")
        if not all(math.isfinite(x) for x in times) or any(
            b <= a for a, b in itertools.pairwise(times)
        ):
            raise ValueError("times must be finite and strictly increasing")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "velocities", velocities)

    def sample(
        self,
        t: ArrayLike,
        rng: np.random.Generator,
        *,
        airspeed_m_s: ArrayLike,
        altitude_m: ArrayLike,
    ) -> FloatArray:
        tt = _time_grid(t)
        table = np.vstack([np.zeros((1, 3)), np.asarray(self.velocities, dtype=np.float64)])
        index = np.searchsorted(np.asarray(self.times, dtype=np.float64), tt, side="right")
        return table[index].copy()


@dataclass(frozen=True)
class OneMinusCosineGust:
    """Discrete 1-cos gust (MIL-F-8785C sec. 3.7.3, MIL-HDBK-1797 app. A), time-domain form:

    v(t) = A/2 (1 - cos(2 pi (t - start_s)/length_s)) for start_s <= t <= start_s + length_s,
    0 outside; peak ``amplitude`` A [m/s] (Earth frame) at start_s + length_s/2. ``length_s`` [s]
    is the whole gust duration (2 d_m / V in the standard's distance form).
    """

    start_s: float
    length_s: float
    amplitude: Vec3Like

    def __post_init__(self) -> None:
        if not (math.isfinite(self.start_s) and math.isfinite(self.length_s)):
            raise ValueError("start_s and length_s must be finite")
        if not self.length_s > 0.0:
            raise ValueError(f"length_s must be > 0 s (got {self.length_s})")
        object.__setattr__(self, "amplitude", _vec3(self.amplitude, "amplitude"))

    def sample(
        self,
        t: ArrayLike,
        rng: np.random.Generator,
        *,
        airspeed_m_s: ArrayLike,
        altitude_m: ArrayLike,
    ) -> FloatArray:
        phase = (_time_grid(t) - self.start_s) / self.length_s
        inside = (phase >= 0.0) & (phase <= 1.0)
        shape = np.where(inside, 0.5 * (1.0 - np.cos(2.0 * np.pi * phase)), 0.0)
        return shape[:, None] * np.asarray(self.amplitude, dtype=np.float64)


# --- Dryden turbulence -------------------------------------------------------------------------


def _altitude_ft(altitude_m: ArrayLike) -> FloatArray:
    return np.clip(np.asarray(altitude_m, dtype=np.float64) / FT, 10.0, 1000.0)


def dryden_length_scales(altitude_m: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Low-altitude scale lengths (L_u, L_v, L_w) [m], MIL-F-8785C sec. 3.7.2.3 (MIL-HDBK-1797
    app. A): L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2, h in ft clamped to [10, 1000] ft."""
    h = _altitude_ft(altitude_m)
    l_u = h / (0.177 + 0.000823 * h) ** 1.2 * FT
    return l_u, l_u.copy(), h * FT


def dryden_sigmas(
    altitude_m: ArrayLike, wind_speed_20ft_m_s: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Low-altitude intensities (sigma_u, sigma_v, sigma_w) [m/s], MIL-F-8785C sec. 3.7.2.3:
    sigma_w = 0.1 W20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4 (h [ft], clamped)."""
    h = _altitude_ft(altitude_m)
    sigma_w = np.full_like(h, 0.1 * wind_speed_20ft_m_s)
    sigma_u = sigma_w / (0.177 + 0.000823 * h) ** 0.4
    return sigma_u, sigma_u.copy(), sigma_w


def dryden_psd(
    omega_rad_s: ArrayLike,
    *,
    altitude_m: float,
    airspeed_m_s: float,
    wind_speed_20ft_m_s: float,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Dryden spectra (Phi_u, Phi_v, Phi_w) [(m/s)^2/(rad/s)] in temporal frequency omega [rad/s],
    one-sided (int_0^inf Phi d omega = sigma^2), MIL-F-8785C sec. 3.7.2.2:
    Phi_u = sigma_u^2 2 L_u/(pi V) / (1 + (L_u omega/V)^2),
    Phi_{v,w} = sigma^2 L/(pi V) (1 + 3 (L omega/V)^2) / (1 + (L omega/V)^2)^2."""
    omega = np.asarray(omega_rad_s, dtype=np.float64)
    v = max(float(airspeed_m_s), MIN_AIRSPEED_M_S)
    l_u, l_v, l_w = (float(x) for x in dryden_length_scales(altitude_m))
    s_u, s_v, s_w = (float(x) for x in dryden_sigmas(altitude_m, wind_speed_20ft_m_s))

    def lateral(sigma: float, length: float) -> FloatArray:
        x2 = (length * omega / v) ** 2
        return sigma**2 * length / (np.pi * v) * (1.0 + 3.0 * x2) / (1.0 + x2) ** 2

    phi_u = s_u**2 * 2.0 * l_u / (np.pi * v) / (1.0 + (l_u * omega / v) ** 2)
    return phi_u, lateral(s_v, l_v), lateral(s_w, l_w)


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


def _filters_loop(
    tau_u: FloatArray, tau_v: FloatArray, tau_w: FloatArray, z0: FloatArray, innov: FloatArray
) -> FloatArray:
    """Time-varying coefficients (one set per step), plain recursion."""
    coeffs = _loop_coefficients(np.column_stack([tau_u, tau_v, tau_w]))
    return _recursion(coeffs, np.asarray(z0, np.float64), innov)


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
    L_v, Phi_w, L_w as in ``_filters_loop``) and (N-1, 5) unit innovations -> (N, 3)."""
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


@dataclass(frozen=True)
class DrydenTurbulence:
    """Low-altitude (h < 1000 ft) Dryden turbulence, MIL-F-8785C sec. 3.7 / MIL-HDBK-1797 app. A.

    Intensity: ``intensity`` "light"/"moderate"/"severe" (W20 = 15/30/45 kt), or a float taken as
    sigma_w [m/s]; or ``wind_speed_20ft_m_s`` W20 [m/s] (then ``intensity`` must be None; both
    None means "light"). Scales and intensities: see ``dryden_length_scales``/``dryden_sigmas``.
    Filters, with T = L/V (V airspeed, clamped to >= MIN_AIRSPEED_M_S; h clamped to [10, 1000] ft):

        H_u = sigma_u sqrt(2 L_u/(pi V)) / (1 + T_u s)
        H_v = sigma_v sqrt(L_v/(pi V)) (1 + sqrt3 T_v s) / (1 + T_v s)^2     (H_w likewise)

    (The sqrt3 numerator goes with L_v = L_u, L_w = h of MIL-F-8785C; MIL-HDBK-1797 writes the
    same filter as (1 + 2 sqrt3 L_v/V s)/(1 + 2 L_v/V s)^2 with its half-length L_v = L_u/2.)

    Discretisation: each filter is written in normalised time s' = T s as a unit-variance
    process and discretised exactly over tau_k = V_k dt_k / L_k (AR(1) for u; expm + Van Loan
    noise covariance for v, w, see ``_second_order``), driven by unit Gaussian white noise and
    multiplied by sigma_k. The state keeps its stationary covariance whatever tau_k, so each
    sample has variance sigma_k^2 even when V and h vary; step k -> k+1 uses sample k's V, h
    and dt_k. Constant tau (scalar V, h, uniform grid) runs vectorised through scipy lfilter,
    otherwise a compiled per-sample recursion; both give the same result. Everything but the
    draws depends on the grid, V and h only: ``prepare`` computes it once (the filters of a
    Monte Carlo study's samples, which all fly the same reference), and ``sample`` is
    ``prepare(...).sample(rng)``.
    The initial state is drawn from the stationary distribution (no start-up transient).

    Axes: u along the horizontal mean-wind direction (X_E when it is zero), v horizontal and
    90 deg to its left (u, v, w right-handed), w along Z_E; ``mean_wind`` [m/s] is added.
    Random draws: 5 normals (initial state) then a (N-1, 5) block, so a seed fixes the output.
    """

    intensity: Intensity | float | None = None
    wind_speed_20ft_m_s: float | None = None
    mean_wind: Vec3Like = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "mean_wind", _vec3(self.mean_wind, "mean_wind"))
        if self.wind_speed_20ft_m_s is not None:
            if self.intensity is not None:
                raise ValueError("give either intensity or wind_speed_20ft_m_s, not both")
            if not (math.isfinite(self.wind_speed_20ft_m_s) and self.wind_speed_20ft_m_s >= 0.0):
                raise ValueError("wind_speed_20ft_m_s must be finite and >= 0")
        elif isinstance(self.intensity, str):
            if self.intensity not in W20_BY_INTENSITY:
                raise ValueError(
                    f"intensity must be one of {sorted(W20_BY_INTENSITY)} or sigma_w [m/s] "
                    f"(got {self.intensity!r})"
                )
        elif self.intensity is not None:
            if isinstance(self.intensity, bool) or not (
                math.isfinite(self.intensity) and self.intensity >= 0.0
            ):
                raise ValueError(f"sigma_w must be finite and >= 0 m/s (got {self.intensity!r})")

    @property
    def w20_m_s(self) -> float:
        """Wind speed at 20 ft, W20 [m/s] (= 10 sigma_w)."""
        if self.wind_speed_20ft_m_s is not None:
            return float(self.wind_speed_20ft_m_s)
        if self.intensity is None:
            return W20_BY_INTENSITY["light"]
        if isinstance(self.intensity, str):
            return W20_BY_INTENSITY[self.intensity]
        return 10.0 * float(self.intensity)

    def sigmas(self, altitude_m: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(sigma_u, sigma_v, sigma_w) [m/s] at ``altitude_m``."""
        return dryden_sigmas(altitude_m, self.w20_m_s)

    def wind_axes(self) -> FloatArray:
        """Rows: Earth-frame unit vectors of u, v, w."""
        mx, my, _ = (float(x) for x in self.mean_wind)
        horizontal = math.hypot(mx, my)
        cx, cy = (mx / horizontal, my / horizontal) if horizontal > 1e-9 else (1.0, 0.0)
        return np.array([[cx, cy, 0.0], [-cy, cx, 0.0], [0.0, 0.0, 1.0]])

    def prepare(
        self, t: ArrayLike, *, airspeed_m_s: ArrayLike, altitude_m: ArrayLike
    ) -> DrydenFilters:
        """The filters on the grid ``t`` for this airspeed and altitude (everything but the
        random draws): :meth:`DrydenFilters.sample` then draws realizations, each the same as
        ``sample`` with that generator, without computing the filters again."""
        tt = _time_grid(t, increasing=True)
        n = tt.size
        if n == 0:
            return DrydenFilters(self, 0, np.zeros((0, 3)), None, None)
        speed = np.maximum(_per_sample(airspeed_m_s, n, "airspeed_m_s"), MIN_AIRSPEED_M_S)
        altitude = _per_sample(altitude_m, n, "altitude_m")
        lengths = np.column_stack(dryden_length_scales(altitude))
        sigmas = np.column_stack(self.sigmas(altitude))
        # tau_k = V_k dt_k / L_k per step; (nearly) constant tau -> vectorised lfilter path.
        tau = speed[:-1, None] * np.diff(tt)[:, None] / lengths[:-1]
        if n < 3 or np.allclose(tau, tau[0], rtol=1e-9, atol=0.0):
            tau0 = tau.mean(axis=0) if n > 1 else np.ones(3)
            return DrydenFilters(
                self, n, sigmas, (float(tau0[0]), float(tau0[1]), float(tau0[2])), None
            )
        return DrydenFilters(self, n, sigmas, None, _loop_coefficients(tau))

    def sample_components(
        self,
        t: ArrayLike,
        rng: np.random.Generator,
        *,
        airspeed_m_s: ArrayLike,
        altitude_m: ArrayLike,
    ) -> FloatArray:
        """Turbulence (u, v, w) in wind axes [m/s], (N, 3), without the mean wind."""
        filters = self.prepare(t, airspeed_m_s=airspeed_m_s, altitude_m=altitude_m)
        return filters.sample_components(rng)

    def sample(
        self,
        t: ArrayLike,
        rng: np.random.Generator,
        *,
        airspeed_m_s: ArrayLike,
        altitude_m: ArrayLike,
    ) -> FloatArray:
        """Wind velocity in the Earth frame [m/s], (N, 3): mean wind + rotated (u, v, w)."""
        return self.prepare(t, airspeed_m_s=airspeed_m_s, altitude_m=altitude_m).sample(rng)


@dataclass(frozen=True)
class DrydenFilters:
    """:class:`DrydenTurbulence` on one time grid, airspeed and altitude
    (:meth:`DrydenTurbulence.prepare`): the intensities (N, 3) and either the constant
    normalised times of the lfilter path or the (N-1, 16) coefficient rows of the recursion
    (see ``_filters_loop``). A Monte Carlo study flies every sample on the same reference, so
    its samples share these and differ in the draws only."""

    model: DrydenTurbulence
    n: int
    sigmas: FloatArray
    tau: tuple[float, float, float] | None
    coeffs: FloatArray | None

    def sample_components(self, rng: np.random.Generator) -> FloatArray:
        """Turbulence (u, v, w) in wind axes [m/s], (N, 3), without the mean wind; draws 5
        normals (initial state) then a (N-1, 5) block from ``rng``."""
        if self.n == 0:
            return np.zeros((0, 3))
        z0 = rng.standard_normal(5)
        innov = rng.standard_normal((self.n - 1, 5))
        if self.coeffs is None:
            assert self.tau is not None
            unit = _filters_fast(self.tau, z0, innov)
        else:
            unit = _recursion(self.coeffs, np.asarray(z0, np.float64), innov)
        return unit * self.sigmas

    def sample(self, rng: np.random.Generator) -> FloatArray:
        """Wind velocity in the Earth frame [m/s], (N, 3): mean wind + rotated (u, v, w)."""
        comps = self.sample_components(rng)
        return comps @ self.model.wind_axes() + np.asarray(self.model.mean_wind, dtype=np.float64)


@dataclass(frozen=True)
class CompositeWind:
    """Sum of several wind models. Parts draw from the same ``rng`` one after the other, in
    order, so the result is deterministic for a given seed (and part order)."""

    parts: Sequence[WindModel]

    def __post_init__(self) -> None:
        object.__setattr__(self, "parts", tuple(self.parts))

    def sample(
        self,
        t: ArrayLike,
        rng: np.random.Generator,
        *,
        airspeed_m_s: ArrayLike,
        altitude_m: ArrayLike,
    ) -> FloatArray:
        total = np.zeros((_time_grid(t).size, 3))
        for part in self.parts:
            total += part.sample(t, rng, airspeed_m_s=airspeed_m_s, altitude_m=altitude_m)
        return total

    def prepare(
        self, t: ArrayLike, *, airspeed_m_s: ArrayLike, altitude_m: ArrayLike
    ) -> PreparedWind:
        """The parts on the grid ``t`` for this airspeed and altitude, computed once: the
        deterministic models (constant, steps, 1-cos gust) sampled, the Dryden filters made
        (:meth:`DrydenTurbulence.prepare`); any other model is sampled at draw time.
        :meth:`PreparedWind.sample` with a generator gives what ``sample`` gives with it."""
        kw = {"airspeed_m_s": airspeed_m_s, "altitude_m": altitude_m}
        parts: list[FloatArray | DrydenFilters | WindModel] = []
        for part in self.parts:
            if isinstance(part, DrydenTurbulence):
                parts.append(part.prepare(t, **kw))
            elif isinstance(part, ConstantWind | WindSteps | OneMinusCosineGust):
                parts.append(part.sample(t, np.random.default_rng(0), **kw))  # draws nothing
            else:
                parts.append(part)
        return PreparedWind(np.asarray(t), airspeed_m_s, altitude_m, tuple(parts))


@dataclass(frozen=True)
class PreparedWind:
    """A :class:`CompositeWind` prepared on one grid (:meth:`CompositeWind.prepare`)."""

    t: FloatArray
    airspeed_m_s: ArrayLike
    altitude_m: ArrayLike
    parts: tuple[FloatArray | DrydenFilters | WindModel, ...]

    def sample(self, rng: np.random.Generator) -> FloatArray:
        """Wind velocity in the Earth frame [m/s], (N, 3): the parts summed in order, each
        drawing from ``rng`` in turn (as :meth:`CompositeWind.sample`)."""
        total = np.zeros((_time_grid(self.t).size, 3))
        for part in self.parts:
            if isinstance(part, np.ndarray):
                total += part
            elif isinstance(part, DrydenFilters):
                total += part.sample(rng)
            else:
                total += part.sample(
                    self.t, rng, airspeed_m_s=self.airspeed_m_s, altitude_m=self.altitude_m
                )
        return total
