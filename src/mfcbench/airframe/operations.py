"""The structural operations of Section II (Fig. 2) as composable building blocks.

Each operation maps a rotor layout (a tuple of :class:`Rotor`) to a new layout. Starting from the
main configuration of Fig. 1 (equal arms l_M, successive arms alpha_M = pi/Nr apart, spins
alternating around the frame), the paper derives every shape of Fig. 2 with:

1. rotation about Z_B (:class:`Rotate`),
2. a change of the characteristic angles alpha_{i,i+1} (:class:`CharacteristicAngles`),
3. a change of the arm lengths (:class:`ArmLengths`), and free placement (:class:`ArmAngles`),
4. coaxial counter-rotating rotors (:class:`AddCoaxial`),
5. a change of the number of rotor pairs Nr (:class:`RotorPairs`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

from .geometry import Rotor

__all__ = [
    "AddCoaxial",
    "ArmAngles",
    "ArmLengths",
    "CharacteristicAngles",
    "Operation",
    "Rotate",
    "RotorPairs",
    "apply_operations",
    "main_configuration",
]

Layout = tuple[Rotor, ...]


def main_configuration(pairs: int, arm_m: float) -> Layout:
    """Fig. 1 generalised to Nr pairs: alpha_i = alpha_M/2 + (i-1) alpha_M, alpha_M = pi/Nr,
    so that rotors i and i+Nr are opposite (alpha_{i+Nr} = alpha_i + pi) and no arm points
    along X_B ("X" flight). Spins alternate around the frame, S_p1 = +1."""
    if pairs < 2:
        raise ValueError(f"a multirotor needs at least 2 rotor pairs (got {pairs})")
    alpha_m = math.pi / pairs
    return tuple(
        Rotor(arm_m=arm_m, angle_rad=alpha_m / 2 + i * alpha_m, spin=1 if i % 2 == 0 else -1)
        for i in range(2 * pairs)
    )


class Operation:
    """A structural operation: a pure function of the layout."""

    def __call__(self, layout: Layout) -> Layout:  # pragma: no cover - interface
        raise NotImplementedError

    def describe(self) -> str:  # pragma: no cover - interface
        raise NotImplementedError


@dataclass(frozen=True)
class Rotate(Operation):
    """Operation 1: rotate every arm about Z_B by ``angle_rad`` (X4 -> +4 with pi/4)."""

    angle_rad: float

    def __call__(self, layout: Layout) -> Layout:
        return tuple(replace(r, angle_rad=r.angle_rad + self.angle_rad) for r in layout)

    def describe(self) -> str:
        return f"rotate about Z_B by {math.degrees(self.angle_rad):g} deg"


@dataclass(frozen=True)
class CharacteristicAngles(Operation):
    """Operation 2: set alpha_{i,i+1}, i = 1..Nr-1, the angles between successive arms.

    The remaining gap alpha_{Nr,Nr+1} = pi - sum(alpha_{i,i+1}) is split evenly about X_B, and
    opposite rotors stay opposite (alpha_{i+Nr} = alpha_i + pi), which keeps the centre of thrust
    at the centre of gravity. Works on a layout of 2 Nr rotors in frame order.
    """

    angles_rad: tuple[float, ...]

    def __call__(self, layout: Layout) -> Layout:
        pairs = len(layout) // 2
        if len(self.angles_rad) != pairs - 1:
            raise ValueError(
                f"{pairs} rotor pairs need {pairs - 1} characteristic angles "
                f"(got {len(self.angles_rad)})"
            )
        last_gap = math.pi - sum(self.angles_rad)
        if last_gap <= 0 or min(self.angles_rad) <= 0:
            raise ValueError("characteristic angles must be > 0 and sum to less than pi")
        alphas = [last_gap / 2]
        for gap in self.angles_rad:
            alphas.append(alphas[-1] + gap)
        alphas += [a + math.pi for a in alphas]
        return tuple(replace(r, angle_rad=a) for r, a in zip(layout, alphas, strict=True))

    def describe(self) -> str:
        return (
            "characteristic angles "
            + ", ".join(f"{math.degrees(a):g}" for a in self.angles_rad)
            + " deg"
        )


@dataclass(frozen=True)
class ArmLengths(Operation):
    """Operation 3: set each arm length [m] (one value per rotor, in layout order)."""

    lengths_m: tuple[float, ...]

    def __call__(self, layout: Layout) -> Layout:
        if len(self.lengths_m) != len(layout):
            raise ValueError(f"need {len(layout)} arm lengths (got {len(self.lengths_m)})")
        return tuple(replace(r, arm_m=x) for r, x in zip(layout, self.lengths_m, strict=True))

    def describe(self) -> str:
        return "arm lengths " + ", ".join(f"{x:g}" for x in self.lengths_m) + " m"


@dataclass(frozen=True)
class ScaleArms(Operation):
    """Operation 3, relative form: multiply each arm length by a factor (one per rotor)."""

    factors: tuple[float, ...]

    def __call__(self, layout: Layout) -> Layout:
        if len(self.factors) != len(layout):
            raise ValueError(f"need {len(layout)} arm factors (got {len(self.factors)})")
        return tuple(
            replace(r, arm_m=r.arm_m * f) for r, f in zip(layout, self.factors, strict=True)
        )

    def describe(self) -> str:
        return "arm length factors " + ", ".join(f"{x:.4g}" for x in self.factors)


@dataclass(frozen=True)
class ArmAngles(Operation):
    """Free placement: set each arm angle alpha_i [rad] (one per rotor, in layout order)."""

    angles_rad: tuple[float, ...]

    def __call__(self, layout: Layout) -> Layout:
        if len(self.angles_rad) != len(layout):
            raise ValueError(f"need {len(layout)} arm angles (got {len(self.angles_rad)})")
        return tuple(replace(r, angle_rad=a) for r, a in zip(layout, self.angles_rad, strict=True))

    def describe(self) -> str:
        return "arm angles " + ", ".join(f"{math.degrees(a):g}" for a in self.angles_rad) + " deg"


@dataclass(frozen=True)
class AddCoaxial(Operation):
    """Operation 4: a counter-rotating rotor under each rotor, on the same axis (X4 -> X8 coaxial).

    ``lower_thrust_ratio`` scales the lower rotors' b and d (the lower rotor works in the upper
    one's wake; 1.0 keeps the paper's idealisation).
    """

    lower_thrust_ratio: float = 1.0

    def __call__(self, layout: Layout) -> Layout:
        lower = []
        for r in layout:
            b = None if r.b is None else r.b * self.lower_thrust_ratio
            d = None if r.d is None else r.d * self.lower_thrust_ratio
            lower.append(replace(r, spin=-r.spin, b=b, d=d))
        return layout + tuple(lower)

    def describe(self) -> str:
        return "add coaxial counter-rotating rotors"


@dataclass(frozen=True)
class RotorPairs(Operation):
    """Operation 5: rebuild the main configuration with ``pairs`` rotor pairs (X4 -> X6 -> X8),
    keeping the first arm's length."""

    pairs: int

    def __call__(self, layout: Layout) -> Layout:
        return main_configuration(self.pairs, layout[0].arm_m)

    def describe(self) -> str:
        return f"{self.pairs} rotor pairs (main configuration)"


def apply_operations(layout: Layout, operations: Sequence[Operation]) -> Layout:
    """Apply the operations left to right."""
    for op in operations:
        layout = op(layout)
    return layout
