"""Parametric uncertainty: multiplicative factors on the nominal airframe parameters.

Factor = 1 + r z per parameter, r the relative uncertainty: z ~ U[-1, 1] ("uniform"), or
z ~ N(0, 1) clipped to [-3, 3] ("normal", factor also floored at MIN_FACTOR > 0). The three
inertia axes are drawn independently with the same r.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np

__all__ = ["FACTOR_KEYS", "MIN_FACTOR", "ParametricUncertainty"]

#: Keys of the factor dictionaries, in draw order.
FACTOR_KEYS = (
    "mass",
    "inertia_x",
    "inertia_y",
    "inertia_z",
    "thrust_coeff",
    "drag_coeff",
    "arm",
)
#: Smallest factor a normal draw can give (keeps every parameter positive).
MIN_FACTOR = 1e-3


@dataclass(frozen=True)
class ParametricUncertainty:
    """Relative uncertainties (dimensionless, >= 0; < 1 for "uniform") of mass, inertia,
    thrust coefficient b, drag coefficient d and arm length l."""

    mass_rel: float = 0.0
    inertia_rel: float = 0.0
    thrust_coeff_rel: float = 0.0
    drag_coeff_rel: float = 0.0
    arm_rel: float = 0.0
    distribution: Literal["uniform", "normal"] = "uniform"

    def __post_init__(self) -> None:
        if self.distribution not in ("uniform", "normal"):
            raise ValueError(f"distribution must be 'uniform' or 'normal' ({self.distribution!r})")
        for key, r in self.relative().items():
            if not (math.isfinite(r) and r >= 0.0):
                raise ValueError(f"relative uncertainty of {key} must be finite and >= 0 ({r})")
            if self.distribution == "uniform" and r >= 1.0:
                raise ValueError(f"uniform relative uncertainty of {key} must be < 1 ({r})")

    def relative(self) -> dict[str, float]:
        """r per factor key."""
        return {
            "mass": float(self.mass_rel),
            "inertia_x": float(self.inertia_rel),
            "inertia_y": float(self.inertia_rel),
            "inertia_z": float(self.inertia_rel),
            "thrust_coeff": float(self.thrust_coeff_rel),
            "drag_coeff": float(self.drag_coeff_rel),
            "arm": float(self.arm_rel),
        }

    def sample(self, rng: np.random.Generator) -> dict[str, float]:
        """Random factors {key: 1 + r z}; always draws 7 numbers (FACTOR_KEYS order)."""
        r = np.array(list(self.relative().values()))
        if self.distribution == "uniform":
            factors = 1.0 + r * rng.uniform(-1.0, 1.0, size=r.size)
        else:
            z = np.clip(rng.standard_normal(r.size), -3.0, 3.0)
            factors = np.maximum(1.0 + r * z, MIN_FACTOR)
        return {key: float(f) for key, f in zip(FACTOR_KEYS, factors, strict=True)}

    def fixed(self, corner: float | Mapping[str, float] = 1.0) -> dict[str, float]:
        """Deterministic factors 1 + c r at corner c: a scalar for every key (1.0: all at +r,
        -1.0: all at -r, 0.0: nominal) or a mapping key -> c (missing keys: 0, nominal)."""
        if isinstance(corner, Mapping):
            unknown = set(corner) - set(FACTOR_KEYS)
            if unknown:
                raise ValueError(f"unknown factor keys {sorted(unknown)}; use {FACTOR_KEYS}")
            coords = {key: float(corner.get(key, 0.0)) for key in FACTOR_KEYS}
        else:
            coords = dict.fromkeys(FACTOR_KEYS, float(corner))
        out = {key: 1.0 + coords[key] * r for key, r in self.relative().items()}
        bad = {k: v for k, v in out.items() if not (math.isfinite(v) and v > 0.0)}
        if bad:
            raise ValueError(f"corner gives non-positive factors {bad}")
        return out
