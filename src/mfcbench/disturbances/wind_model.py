"""The wind model contract: what a wind model samples, on which grid, with which checks.

Every model has ``sample(t, rng, *, airspeed_m_s, altitude_m) -> (N, 3)``: the wind velocity in
the Earth frame (Z_E up) [m/s] at the instants ``t`` [s]; the kernel holds it constant over each
sample. ``airspeed_m_s`` [m/s] and ``altitude_m`` [m] are scalars or arrays shaped like ``t``;
only the Dryden model (:mod:`mfcbench.disturbances.dryden`) uses them. The checks of those
arguments and of a model's 3-vectors are shared by every model here.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["FloatArray", "Vec3Like", "WindModel"]

FloatArray = NDArray[np.float64]
Vec3Like = Sequence[float] | NDArray[np.float64]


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
