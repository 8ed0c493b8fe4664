"""Deterministic wind: constant, piecewise-constant steps and the discrete 1-cos gust.

Models of :mod:`mfcbench.disturbances.wind_model` that draw nothing from the generator: the same
grid gives the same wind whatever the seed, so a prepared composite samples them once
(:meth:`mfcbench.disturbances.wind.CompositeWind.prepare`). The gust is the time-domain form of
MIL-F-8785C sec. 3.7.3 (MIL-HDBK-1797 app. A).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .wind_model import FloatArray, Vec3Like, _time_grid, _vec3

__all__ = ["ConstantWind", "OneMinusCosineGust", "WindSteps"]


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
