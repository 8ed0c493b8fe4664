"""Additive sensor noise on the measured 12-state [x y z vx vy vz phi theta psi p q r].

noise_k = bias + std * n_k, n_k ~ N(0, I) white; units m, m/s, rad, rad/s per block.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["STATE_LABELS", "SensorNoise"]

FloatArray = NDArray[np.float64]
Vec3Like = Sequence[float] | NDArray[np.float64]

#: Order of the 12 columns returned by ``SensorNoise.sample``.
STATE_LABELS = ("x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r")


def _vec3(value: ArrayLike, name: str, *, scalar_ok: bool) -> tuple[float, float, float]:
    arr = np.asarray(value, dtype=np.float64)
    if scalar_ok and arr.ndim == 0:
        arr = np.full(3, float(arr))
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite 3-vector (got {value!r})")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


@dataclass(frozen=True)
class SensorNoise:
    """White Gaussian noise plus constant bias per state block. Standard deviations are scalars
    (same on the three axes) or 3-vectors, >= 0: position [m], velocity [m/s], Euler angles
    [rad], body rates [rad/s]; biases are 3-vectors in the same units."""

    position_std_m: float | Vec3Like = 0.0
    velocity_std_m_s: float | Vec3Like = 0.0
    angle_std_rad: float | Vec3Like = 0.0
    rate_std_rad_s: float | Vec3Like = 0.0
    position_bias: Vec3Like = (0.0, 0.0, 0.0)
    velocity_bias: Vec3Like = (0.0, 0.0, 0.0)
    angle_bias: Vec3Like = (0.0, 0.0, 0.0)
    rate_bias: Vec3Like = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("position_std_m", "velocity_std_m_s", "angle_std_rad", "rate_std_rad_s"):
            value = _vec3(getattr(self, name), name, scalar_ok=True)
            if min(value) < 0.0:
                raise ValueError(f"{name} must be >= 0 (got {value})")
            object.__setattr__(self, name, value)
        for name in ("position_bias", "velocity_bias", "angle_bias", "rate_bias"):
            object.__setattr__(self, name, _vec3(getattr(self, name), name, scalar_ok=False))

    @property
    def std(self) -> FloatArray:
        """Standard deviations, (12,)."""
        return np.concatenate(
            [
                np.asarray(v, dtype=np.float64)
                for v in (
                    self.position_std_m,
                    self.velocity_std_m_s,
                    self.angle_std_rad,
                    self.rate_std_rad_s,
                )
            ]
        )

    @property
    def bias(self) -> FloatArray:
        """Biases, (12,)."""
        return np.concatenate(
            [
                np.asarray(v, dtype=np.float64)
                for v in (self.position_bias, self.velocity_bias, self.angle_bias, self.rate_bias)
            ]
        )

    def sample(self, n_samples: int, rng: np.random.Generator) -> FloatArray:
        """Noise to add to the measured state, (n_samples, 12); draws n_samples x 12 normals."""
        if isinstance(n_samples, bool) or int(n_samples) != n_samples or n_samples < 0:
            raise ValueError(f"n_samples must be a non-negative integer (got {n_samples!r})")
        return self.bias + self.std * rng.standard_normal((int(n_samples), 12))
