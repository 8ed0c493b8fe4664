"""Yaw profiles psi_r(t) [rad] (continuous, not wrapped to (-pi, pi])."""

from __future__ import annotations

import math

import numpy as np

from .base import FloatArray, YawDerivatives, YawProfile, check_ramp, ramp_profile
from .steps import PiecewiseSteps


def _finite(value: float, name: str) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value}")
    return v


class ConstantYaw(YawProfile):
    """psi_r = psi [rad]; zero rate and acceleration."""

    def __init__(self, psi: float = 0.0) -> None:
        self.psi = _finite(psi, "psi")

    def __repr__(self) -> str:
        return f"ConstantYaw(psi={self.psi})"

    @property
    def end_time(self) -> float:
        return 0.0

    def _evaluate(self, t: FloatArray) -> YawDerivatives:
        z = np.zeros_like(t)
        return YawDerivatives(np.full_like(t, self.psi), z, z.copy())


class YawStep(YawProfile):
    """psi_r = psi0 + (psi1 - psi0) s7((t - t0)/duration) [rad] (smoothstep7, C^3).

    Holds psi0 before t0 and psi1 after t0 + duration. No angle wrapping is applied: the
    yaw travels the signed difference psi1 - psi0.
    """

    def __init__(self, psi0: float, psi1: float, t0: float, duration: float) -> None:
        self.psi0 = _finite(psi0, "psi0")
        self.psi1 = _finite(psi1, "psi1")
        self.t0 = float(t0)
        self.duration = float(duration)
        self._steps = PiecewiseSteps([[self.psi0], [self.psi1]], [self.t0], self.duration)

    def __repr__(self) -> str:
        return (
            f"YawStep(psi0={self.psi0}, psi1={self.psi1}, t0={self.t0}, duration={self.duration})"
        )

    @property
    def end_time(self) -> float:
        return self._steps.end_time

    def _evaluate(self, t: FloatArray) -> YawDerivatives:
        v = self._steps.evaluate(t)
        return YawDerivatives(v[0][:, 0], v[1][:, 0], v[2][:, 0])


class YawRate(YawProfile):
    """Constant yaw rate after a smooth ramp: psi_r = psi0 + rate R(t) [rad].

    R is the ramped clock of :func:`~mfcbench.references.base.ramp_profile`: the rate rises
    from 0 to ``rate`` [rad/s] over [t0, t0 + ramp_time] with s7 and, if ``duration`` is
    given, returns to 0 at t0 + duration (then psi_r is constant).
    """

    def __init__(
        self,
        rate: float,
        ramp_time: float = 1.0,
        *,
        psi0: float = 0.0,
        t0: float = 0.0,
        duration: float | None = None,
    ) -> None:
        self.rate = _finite(rate, "rate")
        self.ramp_time = float(ramp_time)
        self.psi0 = _finite(psi0, "psi0")
        self.t0 = float(t0)
        self.duration = None if duration is None else float(duration)
        check_ramp(self.ramp_time, self.duration)

    def __repr__(self) -> str:
        return (
            f"YawRate(rate={self.rate}, ramp_time={self.ramp_time}, psi0={self.psi0}, "
            f"t0={self.t0}, duration={self.duration})"
        )

    @property
    def end_time(self) -> float:
        return math.inf if self.duration is None else self.t0 + self.duration

    def _evaluate(self, t: FloatArray) -> YawDerivatives:
        r = ramp_profile(t, self.t0, self.ramp_time, self.duration)
        return YawDerivatives(self.psi0 + self.rate * r.d0, self.rate * r.d1, self.rate * r.d2)
