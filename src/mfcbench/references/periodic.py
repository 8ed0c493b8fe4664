"""Periodic position references (circle, helix, figure eight) that start and stop at rest.

All of them are driven by a phase theta(t) = phase + w R(t), w = 2 pi / period, where R is the
smoothly ramped clock of :func:`~mfcbench.references.base.ramp_profile`: the angular speed
rises from 0 to w with the C^3 polynomial s7 over ``ramp_time`` (so the motion starts at
rest with zero velocity, acceleration, jerk and snap) and, if ``duration`` is given, decays
back to 0 so that the reference is at rest after t0 + duration.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .base import (
    FloatArray,
    PositionDerivatives,
    PositionReference,
    StepDerivatives,
    as_point,
    check_ramp,
    positive,
    ramp_profile,
)

ComplexArray = NDArray[np.complex128]


def expi_derivatives(u: StepDerivatives) -> tuple[ComplexArray, ...]:
    """Time derivatives 0..4 of exp(i u(t)) given u and its derivatives u1..u4 (Faa di Bruno).

    E' = i u1 E, E'' = (i u2 - u1^2) E, E''' = (i u3 - 3 u1 u2 - i u1^3) E,
    E'''' = (i u4 - 4 u1 u3 - 3 u2^2 + u1^4 - 6 i u1^2 u2) E.
    """
    u0, u1, u2, u3, u4 = u
    e = np.exp(1j * u0)
    return (
        e,
        1j * u1 * e,
        (1j * u2 - u1**2) * e,
        (1j * u3 - 3.0 * u1 * u2 - 1j * u1**3) * e,
        (1j * u4 - 4.0 * u1 * u3 - 3.0 * u2**2 + u1**4 - 6j * u1**2 * u2) * e,
    )


def _scaled(u: StepDerivatives, gain: float, offset: float = 0.0) -> StepDerivatives:
    """offset + gain * u and the scaled derivatives."""
    return StepDerivatives(offset + gain * u.d0, gain * u.d1, gain * u.d2, gain * u.d3, gain * u.d4)


class _RampedPeriodic(PositionReference):
    """Common ramp handling: w = 2 pi / period, clock R(t) from ramp_profile."""

    def __init__(
        self, period: float, ramp_time: float | None, t0: float, duration: float | None
    ) -> None:
        self.period = positive(period, "period")
        self.omega = 2.0 * math.pi / self.period
        self.ramp_time = self.period if ramp_time is None else float(ramp_time)
        self.t0 = float(t0)
        self.duration = None if duration is None else float(duration)
        check_ramp(self.ramp_time, self.duration)

    @property
    def end_time(self) -> float:
        return math.inf if self.duration is None else self.t0 + self.duration

    def _clock(self, t: FloatArray) -> StepDerivatives:
        return ramp_profile(t, self.t0, self.ramp_time, self.duration)


def _on_circle(
    center: FloatArray, radius: float, theta: StepDerivatives, heights: list[FloatArray]
) -> PositionDerivatives:
    """x, y = center + radius (cos theta, sin theta) and its derivatives, with z and its
    derivatives given (``heights``, orders 0-4)."""
    out = []
    for k, ek in enumerate(expi_derivatives(theta)):
        xy = radius * ek
        if k == 0:
            xy = xy + (center[0] + 1j * center[1])
        out.append(np.column_stack((xy.real, xy.imag, heights[k])))
    return PositionDerivatives(*out)


class Circle(_RampedPeriodic):
    """Horizontal circle p = center + radius (cos theta, sin theta, 0) [m].

    theta = phase + (2 pi / period) R(t) [rad], counter-clockwise seen from above; full
    speed 2 pi radius / period [m/s] after ramp_time (default: one period). Starts (rest)
    at center + radius (cos phase, sin phase, 0) at t0.
    """

    def __init__(
        self,
        center: ArrayLike,
        radius: float,
        period: float,
        phase: float = 0.0,
        ramp_time: float | None = None,
        *,
        t0: float = 0.0,
        duration: float | None = None,
    ) -> None:
        super().__init__(period, ramp_time, t0, duration)
        self.center = as_point(center, "center")
        self.radius = positive(radius, "radius")
        self.phase = float(phase)

    def __repr__(self) -> str:
        return (
            f"Circle(center={self.center.tolist()}, radius={self.radius}, period={self.period}, "
            f"phase={self.phase}, ramp_time={self.ramp_time}, t0={self.t0}, "
            f"duration={self.duration})"
        )

    def _evaluate(self, t: FloatArray) -> PositionDerivatives:
        theta = _scaled(self._clock(t), self.omega, self.phase)
        zero = np.zeros_like(t)
        heights = [zero + self.center[2]] + [zero] * 4
        return _on_circle(self.center, self.radius, theta, heights)


class Helix(_RampedPeriodic):
    """Helix: Circle in the horizontal plane plus z = center_z + climb_rate R(t) [m].

    Horizontal and vertical motion share the ramped clock, so the pitch
    (climb_rate * period per turn) is constant and the motion starts at rest; the climb speed
    is climb_rate [m/s] (may be negative) after the ramp.
    """

    def __init__(
        self,
        center: ArrayLike,
        radius: float,
        period: float,
        climb_rate: float,
        ramp_time: float | None = None,
        *,
        phase: float = 0.0,
        t0: float = 0.0,
        duration: float | None = None,
    ) -> None:
        super().__init__(period, ramp_time, t0, duration)
        self.center = as_point(center, "center")
        self.radius = positive(radius, "radius")
        self.climb_rate = float(climb_rate)
        if not math.isfinite(self.climb_rate):
            raise ValueError("climb_rate must be finite")
        self.phase = float(phase)

    def __repr__(self) -> str:
        return (
            f"Helix(center={self.center.tolist()}, radius={self.radius}, period={self.period}, "
            f"climb_rate={self.climb_rate}, ramp_time={self.ramp_time}, phase={self.phase}, "
            f"t0={self.t0}, duration={self.duration})"
        )

    def _evaluate(self, t: FloatArray) -> PositionDerivatives:
        clock = self._clock(t)
        theta = _scaled(clock, self.omega, self.phase)
        height = _scaled(clock, self.climb_rate, float(self.center[2]))
        return _on_circle(self.center, self.radius, theta, list(height))


class Lemniscate(_RampedPeriodic):
    """Figure eight (1:2 Lissajous) in the horizontal plane [m].

    x = cx + a sin(theta), y = cy + b sin(2 theta), z = cz, theta = (2 pi / period) R(t), so
    |x - cx| <= a and |y - cy| <= b; one figure eight per period once at full speed. Starts at
    rest at the center (the crossing point) at t0.
    """

    def __init__(
        self,
        center: ArrayLike,
        a: float,
        b: float,
        period: float,
        ramp_time: float | None = None,
        *,
        t0: float = 0.0,
        duration: float | None = None,
    ) -> None:
        super().__init__(period, ramp_time, t0, duration)
        self.center = as_point(center, "center")
        self.a = positive(a, "a")
        self.b = positive(b, "b")

    def __repr__(self) -> str:
        return (
            f"Lemniscate(center={self.center.tolist()}, a={self.a}, b={self.b}, "
            f"period={self.period}, ramp_time={self.ramp_time}, t0={self.t0}, "
            f"duration={self.duration})"
        )

    def _evaluate(self, t: FloatArray) -> PositionDerivatives:
        clock = self._clock(t)
        e1 = expi_derivatives(_scaled(clock, self.omega))
        e2 = expi_derivatives(_scaled(clock, 2.0 * self.omega))
        zero = np.zeros_like(t)
        out = []
        for k in range(5):
            col = np.column_stack((self.a * e1[k].imag, self.b * e2[k].imag, zero))
            out.append(col + self.center if k == 0 else col)
        return PositionDerivatives(*out)
