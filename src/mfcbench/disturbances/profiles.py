"""External force [N] / torque [N m] profiles: ``sample(t) -> (N, 3)`` on a time grid ``t`` [s].

The frame (Earth or body) is the consumer's choice; profiles only give the three components.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["ConstantProfile", "Profile", "SinusoidProfile", "StepProfile", "SumProfile"]

FloatArray = NDArray[np.float64]
Vec3Like = Sequence[float] | NDArray[np.float64]


@runtime_checkable
class Profile(Protocol):
    """Anything with ``sample(t) -> (N, 3)``."""

    def sample(self, t: ArrayLike) -> FloatArray: ...


def _vec3(value: ArrayLike, name: str, *, scalar_ok: bool = False) -> tuple[float, float, float]:
    arr = np.asarray(value, dtype=np.float64)
    if scalar_ok and arr.ndim == 0:
        arr = np.full(3, float(arr))
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite 3-vector (got {value!r})")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def _time_grid(t: ArrayLike) -> FloatArray:
    arr = np.atleast_1d(np.asarray(t, dtype=np.float64))
    if arr.ndim != 1 or not np.all(np.isfinite(arr)):
        raise ValueError("t must be a finite 1-D array of times [s]")
    return arr


@dataclass(frozen=True)
class ConstantProfile:
    """f(t) = value."""

    value: Vec3Like

    def __post_init__(self) -> None:
        object.__setattr__(self, "value", _vec3(self.value, "value"))

    def sample(self, t: ArrayLike) -> FloatArray:
        return np.tile(np.asarray(self.value, dtype=np.float64), (_time_grid(t).size, 1))


@dataclass(frozen=True)
class StepProfile:
    """f(t) = 0 for t < time_s, value for t >= time_s [s]."""

    time_s: float
    value: Vec3Like

    def __post_init__(self) -> None:
        if not math.isfinite(self.time_s):
            raise ValueError(f"time_s must be finite (got {self.time_s})")
        object.__setattr__(self, "value", _vec3(self.value, "value"))

    def sample(self, t: ArrayLike) -> FloatArray:
        on = (_time_grid(t) >= self.time_s).astype(np.float64)
        return on[:, None] * np.asarray(self.value, dtype=np.float64)


@dataclass(frozen=True)
class SinusoidProfile:
    """f(t) = offset + amplitude sin(2 pi frequency_hz t + phase_rad); ``phase_rad`` [rad] and
    ``offset`` are scalars (all axes) or 3-vectors; ``frequency_hz`` [Hz] >= 0."""

    amplitude: Vec3Like
    frequency_hz: float
    phase_rad: float | Vec3Like = 0.0
    offset: float | Vec3Like = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.frequency_hz) and self.frequency_hz >= 0.0):
            raise ValueError(f"frequency_hz must be finite and >= 0 (got {self.frequency_hz})")
        object.__setattr__(self, "amplitude", _vec3(self.amplitude, "amplitude"))
        object.__setattr__(self, "phase_rad", _vec3(self.phase_rad, "phase_rad", scalar_ok=True))
        object.__setattr__(self, "offset", _vec3(self.offset, "offset", scalar_ok=True))

    def sample(self, t: ArrayLike) -> FloatArray:
        arg = 2.0 * np.pi * self.frequency_hz * _time_grid(t)[:, None] + np.asarray(self.phase_rad)
        return np.asarray(self.offset) + np.asarray(self.amplitude) * np.sin(arg)


@dataclass(frozen=True)
class SumProfile:
    """f(t) = sum of the parts' profiles."""

    parts: Sequence[Profile]

    def __post_init__(self) -> None:
        object.__setattr__(self, "parts", tuple(self.parts))

    def sample(self, t: ArrayLike) -> FloatArray:
        total = np.zeros((_time_grid(t).size, 3))
        for part in self.parts:
            total += part.sample(t)
        return total
