"""Rotor geometry, the Fig. 2 presets and structural operations, parameter sets, allocation."""

from .allocation import AllocationError, Mixer, mixer_matrix
from .geometry import GRAVITY, Aerodynamics, Airframe, Rotor
from .operations import (
    AddCoaxial,
    ArmAngles,
    ArmLengths,
    CharacteristicAngles,
    Rotate,
    RotorPairs,
    ScaleArms,
    main_configuration,
)
from .parameters import PARAMETER_SETS, ParameterSet, parameter_set
from .presets import PRESETS, Preset, make_airframe, preset

__all__ = [
    "GRAVITY",
    "PARAMETER_SETS",
    "PRESETS",
    "AddCoaxial",
    "Aerodynamics",
    "Airframe",
    "AllocationError",
    "ArmAngles",
    "ArmLengths",
    "CharacteristicAngles",
    "Mixer",
    "ParameterSet",
    "Preset",
    "Rotate",
    "Rotor",
    "RotorPairs",
    "ScaleArms",
    "main_configuration",
    "make_airframe",
    "mixer_matrix",
    "parameter_set",
    "preset",
]
