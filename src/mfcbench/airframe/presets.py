"""Every configuration of Fig. 2 as a recipe: main configuration + structural operations.

Each preset keeps the centre of thrust on the centre of gravity (sum l_i cos a_i = sum l_i sin a_i
= 0) and the yaw torques balanced, so equal rotor speeds hover it (test: tests/test_airframes.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from .geometry import Airframe, Rotor
from .operations import (
    AddCoaxial,
    ArmAngles,
    CharacteristicAngles,
    Operation,
    Rotate,
    RotorPairs,
    ScaleArms,
    apply_operations,
    main_configuration,
)
from .parameters import parameter_set

__all__ = ["PRESETS", "Preset", "make_airframe", "preset"]

_D = math.radians


@dataclass(frozen=True)
class Preset:
    """A named shape: ``pairs`` of the starting main configuration and the operations after it."""

    name: str
    figure: str
    description: str
    operations: tuple[Operation, ...]
    pairs: int = 2
    default_params: str = "os4"

    def layout(self, arm_m: float) -> tuple[Rotor, ...]:
        return apply_operations(
            main_configuration(2, arm_m), (RotorPairs(self.pairs), *self.operations)
        )


def _v_shape(front_deg: tuple[float, ...], rear_deg: tuple[float, ...]) -> tuple[Operation, ...]:
    """Front arms (angles in (0, 90) deg, length l_M) and rear arms (in (90, 180) deg), mirrored
    about X_B; rear arms are shortened so that sum l_i cos a_i = 0 (thrust centre on the CoG)."""
    front = sum(math.cos(_D(a)) for a in front_deg)
    rear = -sum(math.cos(_D(a)) for a in rear_deg)
    k = front / rear
    half = list(front_deg) + list(rear_deg)
    angles = [_D(a) for a in half] + [-_D(a) for a in reversed(half)]
    factors = [1.0] * len(front_deg) + [k] * len(rear_deg)
    factors = factors + list(reversed(factors))
    return (ArmAngles(tuple(angles)), ScaleArms(tuple(factors)))


_SQRT1_2 = math.sqrt(0.5)

PRESETS: dict[str, Preset] = {
    p.name: p
    for p in (
        Preset("X4", "Fig. 1", "quadrotor main configuration, X flight", ()),
        Preset(
            "+4", "Fig. 2a", "main configuration rotated by alpha_M/2 = 45 deg", (Rotate(_D(45)),)
        ),
        Preset(
            "H4", "Fig. 2b", "characteristic angle 120 deg", (CharacteristicAngles((_D(120),)),)
        ),
        Preset(
            "V4",
            "Fig. 2c",
            "front arms at +-45 deg, shorter rear arms at +-160 deg (V tail)",
            _v_shape((45.0,), (160.0,)),
        ),
        Preset("X8-coaxial", "Fig. 2d", "X4 with coaxial counter-rotating rotors", (AddCoaxial(),)),
        Preset(
            "X6",
            "Fig. 2e",
            "hexarotor main configuration (3 pairs)",
            (),
            pairs=3,
            default_params="firefly",
        ),
        Preset(
            "+6",
            "Fig. 2f",
            "X6 rotated by alpha_M/2 = 30 deg",
            (Rotate(_D(30)),),
            pairs=3,
            default_params="firefly",
        ),
        Preset(
            "H6",
            "Fig. 2g",
            "hexarotor, characteristic angles 45, 45 deg and middle arms l_M/sqrt(2) (H frame)",
            (CharacteristicAngles((_D(45), _D(45))), ScaleArms((1, _SQRT1_2, 1, 1, _SQRT1_2, 1))),
            pairs=3,
            default_params="firefly",
        ),
        Preset("X8", "Fig. 2h", "octorotor main configuration (4 pairs)", (), pairs=4),
        Preset(
            "diamond-8",
            "Fig. 2i",
            "rotors on a diamond: arms on the axes l_M, diagonal arms l_M/sqrt(2)",
            (Rotate(_D(22.5)), ScaleArms((_SQRT1_2, 1) * 4)),
            pairs=4,
        ),
        Preset(
            "square-8",
            "Fig. 2j",
            "rotors on a square: corner arms l_M, mid-side arms l_M/sqrt(2)",
            (Rotate(_D(22.5)), ScaleArms((1, _SQRT1_2) * 4)),
            pairs=4,
        ),
        Preset(
            "V8",
            "Fig. 2k",
            "octorotor, front arms at +-30 and +-60 deg, shorter rear arms at +-150 and +-170 deg",
            _v_shape((30.0, 60.0), (150.0, 170.0)),
            pairs=4,
        ),
    )
}


def preset(name: str) -> Preset:
    try:
        return PRESETS[name]
    except KeyError:
        raise KeyError(f"unknown airframe preset {name!r} (known: {', '.join(PRESETS)})") from None


def make_airframe(
    name: str = "X4",
    params: str | None = None,
    *,
    operations: tuple[Operation, ...] = (),
    rotors: tuple[Rotor, ...] | None = None,
    **overrides: Any,
) -> Airframe:
    """Build an airframe from a preset shape and a parameter set, with overrides.

    ``operations`` are applied after the preset's own; ``rotors`` replaces the layout entirely;
    ``overrides`` replace Airframe fields (``mass_kg=0.6``, ``inertia_kgm2=(...)``...).
    ``arm_m`` in overrides sets l_M of the main configuration.
    """
    shape = preset(name)
    p = parameter_set(params or shape.default_params)
    arm = float(overrides.pop("arm_m", p.arm_m))
    layout = rotors if rotors is not None else shape.layout(arm)
    layout = apply_operations(layout, operations)
    fields: dict[str, Any] = dict(
        name=name,
        rotors=layout,
        mass_kg=p.mass_kg,
        inertia_kgm2=p.inertia_kgm2,
        rotor_inertia_kgm2=p.rotor_inertia_kgm2,
        thrust_coeff=p.thrust_coeff,
        drag_coeff=p.drag_coeff,
        omega_min_rad_s=p.omega_min_rad_s,
        omega_max_rad_s=p.omega_max_rad_s,
        motor_time_constant_s=p.motor_time_constant_s,
        aero=p.aero,
        source=f"shape {shape.figure}; parameters: {p.source} (assumed: {p.assumed})",
    )
    unknown = set(overrides) - set(fields)
    if unknown:
        raise KeyError(f"unknown airframe override(s): {', '.join(sorted(unknown))}")
    fields.update(overrides)
    if "inertia_kgm2" in overrides:
        fields["inertia_kgm2"] = tuple(float(v) for v in fields["inertia_kgm2"])
    return Airframe(**fields)
