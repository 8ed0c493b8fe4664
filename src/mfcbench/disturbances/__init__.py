"""Disturbances sampled on a uniform time grid: wind (constant, steps, 1-cos gust, Dryden
turbulence), external force/torque profiles, sensor noise and parametric uncertainty.

Pure numpy/scipy; Earth frame Z up, SI units.
"""

from .deterministic_wind import ConstantWind, OneMinusCosineGust, WindSteps
from .dryden import DrydenTurbulence
from .dryden_spectra import (
    FT,
    KT,
    MAX_ALTITUDE_M,
    MIN_AIRSPEED_M_S,
    MIN_ALTITUDE_M,
    W20_BY_INTENSITY,
    Intensity,
    dryden_length_scales,
    dryden_psd,
    dryden_sigmas,
)
from .noise import STATE_LABELS, SensorNoise
from .profiles import ConstantProfile, Profile, SinusoidProfile, StepProfile, SumProfile
from .uncertainty import FACTOR_KEYS, MIN_FACTOR, ParametricUncertainty
from .wind import CompositeWind
from .wind_model import WindModel

__all__ = [
    "FACTOR_KEYS",
    "FT",
    "KT",
    "MAX_ALTITUDE_M",
    "MIN_AIRSPEED_M_S",
    "MIN_ALTITUDE_M",
    "MIN_FACTOR",
    "STATE_LABELS",
    "W20_BY_INTENSITY",
    "CompositeWind",
    "ConstantProfile",
    "ConstantWind",
    "DrydenTurbulence",
    "Intensity",
    "OneMinusCosineGust",
    "ParametricUncertainty",
    "Profile",
    "SensorNoise",
    "SinusoidProfile",
    "StepProfile",
    "SumProfile",
    "WindModel",
    "WindSteps",
    "dryden_length_scales",
    "dryden_psd",
    "dryden_sigmas",
]
