"""Shared pieces of the reference generators: sample container, base classes, smooth ramps.

Conventions: Earth frame with Z up, SI units (m, s, rad). Every reference is evaluated with
analytic derivatives: position up to snap (4th derivative) and yaw up to yaw acceleration.

Piecewise definitions are *right-continuous*: at a breakpoint the derivatives of the piece that
starts there are returned (this only matters for quantities that jump, e.g. the snap of a C^3
step at its start and end).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.polynomial import polynomial as npoly
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

# Column layout of ReferenceSamples.as_array() (N, NREF).
REF_POS = 0  # x_r, y_r, z_r                         [m]
REF_VEL = 3  # dx_r, dy_r, dz_r                      [m/s]
REF_ACC = 6  # second derivatives                    [m/s^2]
REF_JERK = 9  # third derivatives                    [m/s^3]
REF_SNAP = 12  # fourth derivatives                  [m/s^4]
REF_YAW = 15  # psi_r (continuous, not wrapped)      [rad]
REF_YAW_RATE = 16  # dpsi_r                          [rad/s]
REF_YAW_ACC = 17  # ddpsi_r                          [rad/s^2]
NREF = 18

# Ascending-power coefficients of the normalised step polynomials s(tau), s(0)=0, s(1)=1.
# 7th order: s = 35 tau^4 - 84 tau^5 + 70 tau^6 - 20 tau^7 (zero 1st..3rd derivative at 0 and 1).
_SMOOTHSTEP7 = np.array([0.0, 0.0, 0.0, 0.0, 35.0, -84.0, 70.0, -20.0])
# 5th order (minimum jerk): s = 10 tau^3 - 15 tau^4 + 6 tau^5 (zero 1st, 2nd derivative at 0, 1).
_SMOOTHSTEP5 = np.array([0.0, 0.0, 0.0, 10.0, -15.0, 6.0])
# S(tau) = int_0^tau s7: 7 tau^5 - 14 tau^6 + 10 tau^7 - 2.5 tau^8, S(1) = 1/2.
_SMOOTHSTEP7_INT = npoly.polyint(_SMOOTHSTEP7)
SMOOTHSTEP7_INTEGRAL_AT_1 = 0.5


class StepDerivatives(NamedTuple):
    """A scalar profile and its first four derivatives (w.r.t. tau or t, as documented)."""

    d0: FloatArray
    d1: FloatArray
    d2: FloatArray
    d3: FloatArray
    d4: FloatArray


class PositionDerivatives(NamedTuple):
    """Position [m] and its first four time derivatives, each (N, 3)."""

    pos: FloatArray
    vel: FloatArray
    acc: FloatArray
    jerk: FloatArray
    snap: FloatArray


class YawDerivatives(NamedTuple):
    """Yaw [rad], yaw rate [rad/s] and yaw acceleration [rad/s^2], each (N,)."""

    yaw: FloatArray
    yaw_rate: FloatArray
    yaw_acc: FloatArray


def as_time(t: ArrayLike) -> FloatArray:
    """Convert a scalar or 1-D time argument [s] to a finite float64 array of shape (N,)."""
    arr = np.atleast_1d(np.asarray(t, dtype=np.float64))
    if arr.ndim != 1:
        raise ValueError(f"t must be a scalar or a 1-D array, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("t must be finite")
    return arr


def _clamped_poly(coef: FloatArray, tau: ArrayLike) -> StepDerivatives:
    """Evaluate a step polynomial on [0, 1], held constant outside (right-continuous)."""
    tau_arr = np.asarray(tau, dtype=np.float64)
    tc = np.clip(tau_arr, 0.0, 1.0)
    inside = (tau_arr >= 0.0) & (tau_arr < 1.0)
    out = [np.asarray(npoly.polyval(tc, coef), dtype=np.float64)]
    c = coef
    for _ in range(4):
        c = np.asarray(npoly.polyder(c), dtype=np.float64)
        out.append(np.where(inside, npoly.polyval(tc, c), 0.0))
    return StepDerivatives(*out)


def smoothstep7(tau: ArrayLike) -> StepDerivatives:
    """C^3 step s(tau) = 35 tau^4 - 84 tau^5 + 70 tau^6 - 20 tau^7 and d^k s/dtau^k, k=1..4.

    s = 0 for tau <= 0 and s = 1 for tau >= 1 (derivatives 0 there). The 1st..3rd
    derivatives vanish at both ends, so jerk is continuous; the 4th (snap) jumps (+-840).
    """
    return _clamped_poly(_SMOOTHSTEP7, tau)


def smoothstep5(tau: ArrayLike) -> StepDerivatives:
    """C^2 minimum-jerk step s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 and d^k s/dtau^k, k=1..4.

    Clamped like :func:`smoothstep7`; velocity and acceleration vanish at both ends.
    """
    return _clamped_poly(_SMOOTHSTEP5, tau)


def smoothstep7_integral(tau: ArrayLike) -> StepDerivatives:
    """S(tau) = int_0^tau s7(u) du and its first four derivatives (s7, s7', s7'', s7''').

    S = 7 tau^5 - 14 tau^6 + 10 tau^7 - 2.5 tau^8 on [0, 1]; S = 0 for tau <= 0 and
    S = 1/2 + (tau - 1) for tau >= 1 (unit slope, i.e. a smoothly started ramp).
    """
    tau_arr = np.asarray(tau, dtype=np.float64)
    s = smoothstep7(tau_arr)
    tc = np.clip(tau_arr, 0.0, 1.0)
    big = np.asarray(npoly.polyval(tc, _SMOOTHSTEP7_INT), dtype=np.float64)
    big = np.where(tau_arr >= 1.0, SMOOTHSTEP7_INTEGRAL_AT_1 + (tau_arr - 1.0), big)
    return StepDerivatives(big, s.d0, s.d1, s.d2, s.d3)


def ramp_profile(
    t: FloatArray, t0: float, ramp_time: float, duration: float | None = None
) -> StepDerivatives:
    """Smoothly started (and optionally stopped) unit-rate clock R(t) [s] and derivatives.

    dR/dt = s7((t - t0)/Tr) - s7((t - t0 - D + Tr)/Tr): rises from 0 to 1 over [t0, t0 + Tr],
    and, if a duration D is given, falls back to 0 over [t0 + D - Tr, t0 + D]. Hence
    R = Tr * (S(tau_up) - S(tau_down)), R = 0 before t0, R = t - t0 - Tr/2 at full rate,
    R = D - Tr after the stop. Returns (R, dR/dt, ..., d^4R/dt^4), C^4 in time.
    """
    tr = float(ramp_time)
    up = smoothstep7_integral((t - t0) / tr)
    parts = [up]
    if duration is not None:
        parts.append(smoothstep7_integral((t - t0 - duration + tr) / tr))
    out: list[FloatArray] = []
    for k in range(5):
        val = parts[0][k] - parts[1][k] if len(parts) == 2 else parts[0][k]
        out.append(np.asarray(val * tr ** (1 - k), dtype=np.float64))
    return StepDerivatives(*out)


def check_ramp(ramp_time: float, duration: float | None) -> None:
    """Validate a ramp time [s] (> 0) and an optional total duration [s] (>= 2 ramp_time)."""
    if not np.isfinite(ramp_time) or ramp_time <= 0.0:
        raise ValueError(f"ramp_time must be positive and finite, got {ramp_time}")
    if duration is not None and (not np.isfinite(duration) or duration < 2.0 * ramp_time):
        raise ValueError(f"duration must be >= 2 * ramp_time = {2.0 * ramp_time}, got {duration}")


def as_point(p: ArrayLike, name: str = "point") -> FloatArray:
    """Validate a 3-vector [m] and return a read-only float64 copy."""
    arr = np.array(p, dtype=np.float64)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite 3-vector, got {p!r}")
    arr.setflags(write=False)
    return arr


def positive(value: float, name: str) -> float:
    """Validate a strictly positive finite scalar."""
    v = float(value)
    if not np.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} must be positive and finite, got {value}")
    return v


@dataclass(frozen=True, eq=False)
class ReferenceSamples:
    """Reference evaluated at N times (Earth frame, Z up, SI units); see REF_* for layout."""

    t: FloatArray  # (N,)    s
    pos: FloatArray  # (N, 3)  m
    vel: FloatArray  # (N, 3)  m/s
    acc: FloatArray  # (N, 3)  m/s^2
    jerk: FloatArray  # (N, 3)  m/s^3
    snap: FloatArray  # (N, 3)  m/s^4
    yaw: FloatArray  # (N,)    rad
    yaw_rate: FloatArray  # (N,)    rad/s
    yaw_acc: FloatArray  # (N,)    rad/s^2

    def __post_init__(self) -> None:
        n = self.t.shape[0]
        for name in ("pos", "vel", "acc", "jerk", "snap"):
            if getattr(self, name).shape != (n, 3):
                raise ValueError(f"{name} must have shape ({n}, 3)")
        for name in ("yaw", "yaw_rate", "yaw_acc"):
            if getattr(self, name).shape != (n,):
                raise ValueError(f"{name} must have shape ({n},)")

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def as_array(self) -> FloatArray:
        """(N, 18) array: pos(3) vel(3) acc(3) jerk(3) snap(3) yaw yaw_rate yaw_acc."""
        return np.column_stack(
            (
                self.pos,
                self.vel,
                self.acc,
                self.jerk,
                self.snap,
                self.yaw,
                self.yaw_rate,
                self.yaw_acc,
            )
        ).astype(np.float64, copy=False)

    @classmethod
    def from_array(cls, t: ArrayLike, arr: ArrayLike) -> ReferenceSamples:
        """Inverse of :meth:`as_array` (t (N,), arr (N, 18))."""
        tt = as_time(t)
        a = np.asarray(arr, dtype=np.float64)
        if a.shape != (tt.shape[0], NREF):
            raise ValueError(f"arr must have shape ({tt.shape[0]}, {NREF}), got {a.shape}")
        return cls(
            t=tt,
            pos=a[:, REF_POS : REF_POS + 3].copy(),
            vel=a[:, REF_VEL : REF_VEL + 3].copy(),
            acc=a[:, REF_ACC : REF_ACC + 3].copy(),
            jerk=a[:, REF_JERK : REF_JERK + 3].copy(),
            snap=a[:, REF_SNAP : REF_SNAP + 3].copy(),
            yaw=a[:, REF_YAW].copy(),
            yaw_rate=a[:, REF_YAW_RATE].copy(),
            yaw_acc=a[:, REF_YAW_ACC].copy(),
        )


class Reference(ABC):
    """Anything that can be sampled into :class:`ReferenceSamples`."""

    @abstractmethod
    def sample(self, t: ArrayLike) -> ReferenceSamples:
        """Evaluate the reference at times t [s] (scalar or (N,))."""

    @property
    @abstractmethod
    def end_time(self) -> float:
        """Time [s] after which the reference is constant (math.inf if never)."""

    def sample_array(self, t: ArrayLike) -> FloatArray:
        """Shortcut for ``sample(t).as_array()`` -> (N, 18)."""
        return self.sample(t).as_array()


class PositionReference(Reference):
    """Position reference; sampled alone it has zero yaw (combine with Trajectory3D)."""

    @abstractmethod
    def _evaluate(self, t: FloatArray) -> PositionDerivatives:
        """Evaluate at a validated (N,) time array."""

    def derivatives(self, t: ArrayLike) -> PositionDerivatives:
        """Position [m] and its first four time derivatives at t [s], each (N, 3)."""
        return self._evaluate(as_time(t))

    def sample(self, t: ArrayLike) -> ReferenceSamples:
        tt = as_time(t)
        p = self._evaluate(tt)
        z = np.zeros_like(tt)
        return ReferenceSamples(tt, *p, yaw=z, yaw_rate=z.copy(), yaw_acc=z.copy())


class YawProfile(ABC):
    """Yaw reference psi_r(t) [rad] (continuous, not wrapped) with analytic derivatives."""

    @abstractmethod
    def _evaluate(self, t: FloatArray) -> YawDerivatives:
        """Evaluate at a validated (N,) time array."""

    @property
    @abstractmethod
    def end_time(self) -> float:
        """Time [s] after which the yaw is constant (math.inf if never)."""

    def derivatives(self, t: ArrayLike) -> YawDerivatives:
        """Yaw [rad], yaw rate [rad/s], yaw acceleration [rad/s^2] at t [s], each (N,)."""
        return self._evaluate(as_time(t))
