"""Disturbances: wind, force and torque profiles, sensor noise, uncertainty, faults."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import (
    Field,
    model_validator,
)

from ...disturbances import (
    ConstantProfile,
    ConstantWind,
    DrydenTurbulence,
    OneMinusCosineGust,
    ParametricUncertainty,
    SensorNoise,
    SinusoidProfile,
    StepProfile,
    WindSteps,
)
from ...disturbances.profiles import Profile
from ...disturbances.wind_model import WindModel
from ..errors import RuleError
from .base import NonNeg, NonNegScalarOrVec3, Pos, ScalarOrVec3, Vec3, _Buildable, _Model

# --- disturbances ------------------------------------------------------------------------------


class ConstantWindSpec(_Buildable):
    """Constant wind."""

    kind: Literal["constant"]
    velocity_m_s: Vec3 = Field(description="wind velocity, Earth frame [m/s]")

    def build(self) -> WindModel:
        return ConstantWind(self.velocity_m_s)


class WindStepsSpec(_Buildable):
    """Piecewise-constant wind: velocities_m_s[i] from times_s[i] on, zero before times_s[0]."""

    kind: Literal["steps"]
    times_s: list[NonNeg] = Field(min_length=1, description="switch times, increasing [s]")
    velocities_m_s: list[Vec3] = Field(min_length=1, description="wind after each switch [m/s]")

    def build(self) -> WindModel:
        if len(self.times_s) != len(self.velocities_m_s):
            raise ValueError(
                f"times_s and velocities_m_s need the same length (got {len(self.times_s)} "
                f"and {len(self.velocities_m_s)})"
            )
        return WindSteps(self.times_s, self.velocities_m_s)


class GustSpec(_Buildable):
    """Discrete 1-cos gust (MIL-F-8785C)."""

    kind: Literal["gust"]
    start_s: NonNeg = Field(description="gust start [s]")
    length_s: Pos = Field(description="gust duration [s]")
    amplitude_m_s: Vec3 = Field(description="peak wind, Earth frame [m/s]")

    def build(self) -> WindModel:
        return OneMinusCosineGust(self.start_s, self.length_s, self.amplitude_m_s)


class DrydenSpec(_Buildable):
    """Low-altitude Dryden turbulence (MIL-F-8785C). Give at most one of ``intensity``,
    ``sigma_w_m_s`` and ``w20_m_s`` (none: light). Airspeed and altitude come from the
    reference (|v_r|, z_r), clamped by the disturbance module."""

    kind: Literal["dryden"]
    intensity: Literal["light", "moderate", "severe"] | None = Field(
        default=None, description="light / moderate / severe: W20 = 15 / 30 / 45 kt"
    )
    sigma_w_m_s: NonNeg | None = Field(default=None, description="vertical intensity sigma_w [m/s]")
    w20_m_s: NonNeg | None = Field(default=None, description="wind speed at 20 ft W20 [m/s]")
    mean_wind_m_s: Vec3 = Field(
        default_factory=lambda: [0.0, 0.0, 0.0], description="mean wind added [m/s]"
    )

    def build(self) -> WindModel:
        given = [k for k in ("intensity", "sigma_w_m_s", "w20_m_s") if getattr(self, k) is not None]
        if len(given) > 1:
            raise ValueError(f"give at most one of intensity, sigma_w_m_s, w20_m_s (got {given})")
        intensity: str | float | None = self.intensity
        if self.sigma_w_m_s is not None:
            intensity = self.sigma_w_m_s
        return DrydenTurbulence(
            intensity=intensity,  # type: ignore[arg-type]
            wind_speed_20ft_m_s=self.w20_m_s,
            mean_wind=self.mean_wind_m_s,
        )


WindSpec = Annotated[
    ConstantWindSpec | WindStepsSpec | GustSpec | DrydenSpec, Field(discriminator="kind")
]


class ConstantProfileSpec(_Buildable):
    """f(t) = value."""

    kind: Literal["constant"]
    value: Vec3 = Field(description="force [N] or torque [N m]")

    def build(self) -> Profile:
        return ConstantProfile(self.value)


class StepProfileSpec(_Buildable):
    """f(t) = value from time_s on."""

    kind: Literal["step"]
    time_s: NonNeg = Field(description="step time [s]")
    value: Vec3 = Field(description="force [N] or torque [N m] after the step")

    def build(self) -> Profile:
        return StepProfile(self.time_s, self.value)


class SinusoidProfileSpec(_Buildable):
    """f(t) = offset + amplitude sin(2 pi frequency_hz t + phase)."""

    kind: Literal["sinusoid"]
    amplitude: Vec3 = Field(description="amplitude [N] or [N m]")
    frequency_hz: NonNeg = Field(description="frequency [Hz]")
    phase_deg: ScalarOrVec3 = Field(
        default_factory=lambda: [0.0] * 3, description="phase [deg], scalar or per axis"
    )
    offset: ScalarOrVec3 = Field(
        default_factory=lambda: [0.0] * 3, description="offset [N] or [N m], scalar or per axis"
    )

    def build(self) -> Profile:
        return SinusoidProfile(
            self.amplitude,
            self.frequency_hz,
            tuple(math.radians(p) for p in self.phase_deg),
            self.offset,
        )


ProfileSpec = Annotated[
    ConstantProfileSpec | StepProfileSpec | SinusoidProfileSpec, Field(discriminator="kind")
]


class NoiseSpec(_Model):
    """White Gaussian noise (std: scalar or per axis) plus constant bias on the measured state."""

    position_std_m: NonNegScalarOrVec3 = Field(
        default_factory=lambda: [0.0] * 3, description="position noise std [m]"
    )
    velocity_std_m_s: NonNegScalarOrVec3 = Field(
        default_factory=lambda: [0.0] * 3, description="velocity noise std [m/s]"
    )
    angle_std_rad: NonNegScalarOrVec3 = Field(
        default_factory=lambda: [0.0] * 3, description="Euler angle noise std [rad]"
    )
    rate_std_rad_s: NonNegScalarOrVec3 = Field(
        default_factory=lambda: [0.0] * 3, description="body rate noise std [rad/s]"
    )
    position_bias_m: Vec3 = Field(default_factory=lambda: [0.0] * 3, description="bias [m]")
    velocity_bias_m_s: Vec3 = Field(default_factory=lambda: [0.0] * 3, description="bias [m/s]")
    angle_bias_rad: Vec3 = Field(default_factory=lambda: [0.0] * 3, description="bias [rad]")
    rate_bias_rad_s: Vec3 = Field(default_factory=lambda: [0.0] * 3, description="bias [rad/s]")

    def build(self) -> SensorNoise:
        return SensorNoise(
            position_std_m=self.position_std_m,
            velocity_std_m_s=self.velocity_std_m_s,
            angle_std_rad=self.angle_std_rad,
            rate_std_rad_s=self.rate_std_rad_s,
            position_bias=self.position_bias_m,
            velocity_bias=self.velocity_bias_m_s,
            angle_bias=self.angle_bias_rad,
            rate_bias=self.rate_bias_rad_s,
        )


class UncertaintySpec(_Model):
    """Parametric uncertainty of the PLANT (the nominal airframe is not changed): factors
    1 + r z on mass, inertia (3 axes drawn independently), b, d and every arm length.

    mode "sampled": z drawn per Monte Carlo sample (``distribution``: uniform on [-1, 1] or
    normal clipped to +-3); mode "fixed": z = ``corner`` for every factor (+1: all at +r), or
    per factor, e.g. {mass: 1, thrust_coeff: -1} (heavier, weaker propellers).
    """

    mass_rel: NonNeg = Field(default=0.0, description="relative uncertainty of m [-]")
    inertia_rel: NonNeg = Field(default=0.0, description="relative uncertainty of Ix, Iy, Iz [-]")
    thrust_coeff_rel: NonNeg = Field(default=0.0, description="relative uncertainty of b [-]")
    drag_coeff_rel: NonNeg = Field(default=0.0, description="relative uncertainty of d [-]")
    arm_rel: NonNeg = Field(default=0.0, description="relative uncertainty of the arm lengths [-]")
    mode: Literal["sampled", "fixed"] = Field(
        default="sampled", description="random or fixed corner"
    )
    distribution: Literal["uniform", "normal"] = Field(default="uniform", description="draw of z")
    corner: (
        float
        | dict[
            Literal[
                "mass", "inertia_x", "inertia_y", "inertia_z", "thrust_coeff", "drag_coeff", "arm"
            ],
            float,
        ]
    ) = Field(
        default=1.0,
        description="z of every factor in fixed mode, or z per factor (missing: 0, nominal) [-]",
    )

    def build(self) -> ParametricUncertainty:
        return ParametricUncertainty(
            mass_rel=self.mass_rel,
            inertia_rel=self.inertia_rel,
            thrust_coeff_rel=self.thrust_coeff_rel,
            drag_coeff_rel=self.drag_coeff_rel,
            arm_rel=self.arm_rel,
            distribution=self.distribution,
        )

    def corner_z(self) -> float | dict[str, float]:
        """``corner`` as ParametricUncertainty.fixed takes it."""
        if isinstance(self.corner, dict):
            return {str(k): float(v) for k, v in self.corner.items()}
        return float(self.corner)

    @model_validator(mode="after")
    def _check(self) -> UncertaintySpec:
        try:
            unc = self.build()
            if self.mode == "fixed":
                unc.fixed(self.corner_z())
        except ValueError as exc:
            raise RuleError.at((), str(exc)) from None
        return self


class FaultSpec(_Model):
    """Loss of effectiveness of one rotor at ``time_s``."""

    time_s: NonNeg = Field(description="fault time [s]")
    rotor: int = Field(ge=1, description="faulty rotor, 1-based (mfcbench airframes --show)")
    effectiveness: float = Field(default=0.0, ge=0, le=1, description="remaining effectiveness [-]")
    reallocate: bool = Field(default=True, description="switch to the weakened mixer at the fault")

    def effectiveness_vector(self, n_rotors: int) -> tuple[float, ...]:
        return tuple(self.effectiveness if i == self.rotor - 1 else 1.0 for i in range(n_rotors))


class DisturbancesSpec(_Model):
    """Everything the controllers did not ask for. In a case, each key given replaces the
    scenario's key as a whole (``wind: []`` or ``fault: null`` removes it)."""

    wind: list[WindSpec] = Field(default_factory=list, description="wind parts, summed [m/s]")
    force: list[ProfileSpec] = Field(
        default_factory=list, description="external force, Earth frame, summed [N]"
    )
    torque: list[ProfileSpec] = Field(
        default_factory=list, description="external torque, body frame, summed [N m]"
    )
    noise: NoiseSpec | None = Field(default=None, description="sensor noise")
    uncertainty: UncertaintySpec | None = Field(default=None, description="parametric uncertainty")
    fault: FaultSpec | None = Field(default=None, description="rotor fault")

    def merged(self, override: DisturbancesSpec) -> DisturbancesSpec:
        return self.model_copy(update={k: getattr(override, k) for k in override.model_fields_set})

    @property
    def is_empty(self) -> bool:
        return not (
            self.wind or self.force or self.torque or self.noise or self.uncertainty or self.fault
        )
