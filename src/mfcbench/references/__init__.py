"""Reference trajectories with analytic derivatives (Earth frame, Z up, SI units).

Position references (:class:`Hover`, :class:`SmoothStep`, :class:`StepSequence`,
:class:`Waypoints`, :class:`Circle`, :class:`Helix`, :class:`Lemniscate`) give position up to
snap; yaw profiles (:class:`ConstantYaw`, :class:`YawStep`, :class:`YawRate`) give yaw up to
yaw acceleration; :class:`Trajectory3D` combines one of each into a :class:`Reference` whose
samples pack into an (N, 18) array (column layout REF_*).
"""

from .base import (
    NREF,
    REF_ACC,
    REF_JERK,
    REF_POS,
    REF_SNAP,
    REF_VEL,
    REF_YAW,
    REF_YAW_ACC,
    REF_YAW_RATE,
    PositionDerivatives,
    PositionReference,
    Reference,
    ReferenceSamples,
    StepDerivatives,
    YawDerivatives,
    YawProfile,
    ramp_profile,
    smoothstep5,
    smoothstep7,
    smoothstep7_integral,
)
from .periodic import Circle, Helix, Lemniscate
from .steps import Hover, SmoothStep, StepSequence, Waypoints
from .trajectory import Trajectory3D
from .yaw import ConstantYaw, YawRate, YawStep

__all__ = [
    "NREF",
    "REF_ACC",
    "REF_JERK",
    "REF_POS",
    "REF_SNAP",
    "REF_VEL",
    "REF_YAW",
    "REF_YAW_ACC",
    "REF_YAW_RATE",
    "Circle",
    "ConstantYaw",
    "Helix",
    "Hover",
    "Lemniscate",
    "PositionDerivatives",
    "PositionReference",
    "Reference",
    "ReferenceSamples",
    "SmoothStep",
    "StepDerivatives",
    "StepSequence",
    "Trajectory3D",
    "Waypoints",
    "YawDerivatives",
    "YawProfile",
    "YawRate",
    "YawStep",
    "ramp_profile",
    "smoothstep5",
    "smoothstep7",
    "smoothstep7_integral",
]
