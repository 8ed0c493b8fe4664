"""Dryden turbulence as a wind model: the intensity chosen, the wind axes, the filters prepared
on a grid and their realisations drawn.

:class:`DrydenTurbulence` is the low-altitude model of MIL-F-8785C sec. 3.7 (scales, intensities
and spectra in :mod:`mfcbench.disturbances.dryden_spectra`, the discretised filters in
:mod:`mfcbench.disturbances.dryden_discretisation`); :class:`DrydenFilters` holds everything but
the random draws for one grid, airspeed and altitude, so that the samples of a Monte Carlo study
share it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .dryden_discretisation import _filters_fast, _loop_coefficients, _recursion
from .dryden_spectra import (
    MIN_AIRSPEED_M_S,
    W20_BY_INTENSITY,
    Intensity,
    dryden_length_scales,
    dryden_sigmas,
)
from .wind_model import FloatArray, Vec3Like, _per_sample, _time_grid, _vec3

__all__ = ["DrydenFilters", "DrydenTurbulence"]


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
    (see :mod:`mfcbench.disturbances.dryden_discretisation`). A Monte Carlo study flies every
    sample on the same reference, so its samples share these and differ in the draws only."""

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
