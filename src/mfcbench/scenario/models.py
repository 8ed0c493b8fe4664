"""Pydantic v2 models of a scenario file (issue 4): what to fly, with what, against what.

Every model refuses unknown keys and is strict: numbers must be numbers (an integer is accepted
where a float is expected; strings and booleans are not), NaN and infinity are refused. Units are
in the field names (``_s``, ``_m``, ``_deg``, ``_rad_s``...) and in the field descriptions.
Tagged unions use ``kind`` (``op`` for airframe operations) as discriminator.

Top-level structure (see ``scenarios/example.yaml``)::

    name, description, seed
    airframe:     preset, params, rotors, operations, overrides
    plant:        model, inputs, effects, gravity_m_s2
    simulation:   dt_s, duration_s, history_stride, divergence_angle_deg, divergence_position_m
    reference:    position {kind: hover|step|steps|circle|helix|lemniscate|waypoints},
                  yaw {kind: constant|step|rate}
    nominal:      overrides (the airframe the controllers believe)
    controllers:  [{name, kind: pid|ipid|rmfc|smc|smc_mfc|adrc, dt_s, gains, limits,
                    sliding (smc, smc_mfc), observer (adrc), estimator (ipid, rmfc, smc_mfc)}]
    disturbances: wind [...], force [...], torque [...], noise, uncertainty, fault
    cases:        [{name, description, disturbances, plant, airframe}]
    monte_carlo:  samples
    output:       history_samples

Cross-field rules (raised as :class:`~mfcbench.scenario.errors.RuleError` with the location of
the offending field): controller dt_s a multiple of the simulation dt_s, duration a multiple of
dt_s, unique controller and case names, gains that pass ``ControllerConfig.validate``, ADRC
observer bandwidths below pi/dt_s, fault rotor index within the rotor count of every case's
airframe, airframes whose mixer has full rank.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    WithJsonSchema,
    model_validator,
)

from ..airframe import (
    GRAVITY,
    PARAMETER_SETS,
    PRESETS,
    AddCoaxial,
    Airframe,
    AllocationError,
    ArmAngles,
    ArmLengths,
    CharacteristicAngles,
    Mixer,
    Rotate,
    Rotor,
    RotorPairs,
    ScaleArms,
    make_airframe,
    parameter_set,
)
from ..airframe.operations import Operation
from ..control import layout as CL
from ..control.config import ChannelGains, ControllerConfig, ControllerConfigError
from ..disturbances import (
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
from ..disturbances.profiles import Profile
from ..disturbances.wind import WindModel
from ..dynamics.plant import Effects, Plant
from ..references import (
    Circle,
    ConstantYaw,
    Helix,
    Hover,
    Lemniscate,
    PositionReference,
    SmoothStep,
    StepSequence,
    Trajectory3D,
    Waypoints,
    YawProfile,
    YawRate,
    YawStep,
)
from .errors import Loc, RuleError

__all__ = [
    "CHANNEL_GROUPS",
    "UNION_TAGS",
    "AirframeOverrides",
    "AirframeSpec",
    "CaseSpec",
    "ChannelValues",
    "ControllerSpec",
    "DisturbancesSpec",
    "FaultSpec",
    "GainsSpec",
    "LimitsSpec",
    "MonteCarloSpec",
    "NoiseSpec",
    "NominalSpec",
    "OutputSpec",
    "PlantSpec",
    "ReferenceSpec",
    "ResolvedCase",
    "Scenario",
    "SimulationSpec",
    "UncertaintySpec",
]

#: Channel groups of the gain tables: position (x, y, z), attitude (phi, theta), yaw (psi).
CHANNEL_GROUPS: dict[str, tuple[str, ...]] = {
    "position": ("x", "y", "z"),
    "attitude": ("phi", "theta"),
    "yaw": ("psi",),
}
_GROUP_OF = {ch: group for group, chans in CHANNEL_GROUPS.items() for ch in chans}


# --- base model and field types ----------------------------------------------------------------


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, allow_inf_nan=False)


Pos = Annotated[float, Field(gt=0)]
NonNeg = Annotated[float, Field(ge=0)]
Vec3 = Annotated[list[float], Field(min_length=3, max_length=3)]
NonNegVec3 = Annotated[list[NonNeg], Field(min_length=3, max_length=3)]


def _broadcast3(value: Any) -> Any:
    """A number stands for the same value on the three axes."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return [value, value, value]
    return value


def _scalar_or_vec3(minimum: float | None) -> WithJsonSchema:
    number: dict[str, Any] = {"type": "number"}
    if minimum is not None:
        number["minimum"] = minimum
    return WithJsonSchema(
        {"anyOf": [number, {"type": "array", "items": number, "minItems": 3, "maxItems": 3}]}
    )


#: A scalar (same on the three axes) or a 3-vector.
ScalarOrVec3 = Annotated[Vec3, BeforeValidator(_broadcast3), _scalar_or_vec3(None)]
NonNegScalarOrVec3 = Annotated[NonNegVec3, BeforeValidator(_broadcast3), _scalar_or_vec3(0.0)]


def _one_of(known: list[str], value: str) -> str:
    if value not in known:
        raise ValueError(f"must be one of {', '.join(known)} (got {value!r})")
    return value


def _preset_name(value: str) -> str:
    return _one_of(list(PRESETS), value)


def _params_name(value: str | None) -> str | None:
    return None if value is None else _one_of(sorted(PARAMETER_SETS), value)


PresetName = Annotated[
    str,
    Field(json_schema_extra={"enum": list(PRESETS)}),
    BeforeValidator(lambda v: _preset_name(v) if isinstance(v, str) else v),
]
ParamsName = Annotated[
    str,
    Field(json_schema_extra={"enum": sorted(PARAMETER_SETS)}),
    BeforeValidator(lambda v: _params_name(v) if isinstance(v, str) else v),
]


def _vec(values: list[float]) -> tuple[float, float, float]:
    return (values[0], values[1], values[2])


def _merge_set_fields(base: _Model, override: _Model) -> Any:
    """``base`` with the fields given explicitly in ``override`` (recursively for sub-models of
    the same type)."""
    update: dict[str, Any] = {}
    for key in override.model_fields_set:
        new = getattr(override, key)
        old = getattr(base, key)
        if isinstance(new, _Model) and type(new) is type(old) and not hasattr(new, "kind"):
            new = _merge_set_fields(old, new)
        update[key] = new
    return base.model_copy(update=update)


# --- airframe ----------------------------------------------------------------------------------


class RotorSpec(_Model):
    """One rotor of a custom layout (replaces the preset's layout)."""

    arm_m: Pos = Field(description="arm length l_i [m]")
    angle_deg: float = Field(description="arm angle alpha_i from X_B [deg]")
    spin: Literal[1, -1] = Field(description="S_pi: +1 clockwise seen from above, -1 anticlockwise")
    b: Pos | None = Field(default=None, description="thrust coefficient of this rotor [N s^2]")
    d: Pos | None = Field(
        default=None, description="drag-torque coefficient of this rotor [N m s^2]"
    )

    def build(self) -> Rotor:
        return Rotor(self.arm_m, math.radians(self.angle_deg), self.spin, self.b, self.d)


class RotateOp(_Model):
    """Operation 1: rotate every arm about Z_B."""

    op: Literal["rotate"]
    angle_deg: float = Field(description="rotation angle about Z_B [deg]")

    def build(self) -> Operation:
        return Rotate(math.radians(self.angle_deg))


class CharacteristicAnglesOp(_Model):
    """Operation 2: angles between successive arms alpha_{i,i+1}, i = 1..Nr-1."""

    op: Literal["characteristic_angles"]
    angles_deg: list[Pos] = Field(min_length=1, description="Nr - 1 angles [deg]")

    def build(self) -> Operation:
        return CharacteristicAngles(tuple(math.radians(a) for a in self.angles_deg))


class ArmLengthsOp(_Model):
    """Operation 3: set every arm length (one per rotor, in layout order)."""

    op: Literal["arm_lengths"]
    lengths_m: list[Pos] = Field(min_length=4, description="arm lengths [m]")

    def build(self) -> Operation:
        return ArmLengths(tuple(self.lengths_m))


class ScaleArmsOp(_Model):
    """Operation 3, relative form: multiply every arm length by a factor."""

    op: Literal["scale_arms"]
    factors: list[Pos] = Field(min_length=4, description="one factor per rotor [-]")

    def build(self) -> Operation:
        return ScaleArms(tuple(self.factors))


class ArmAnglesOp(_Model):
    """Free placement: set every arm angle (one per rotor, in layout order)."""

    op: Literal["arm_angles"]
    angles_deg: list[float] = Field(min_length=4, description="arm angles from X_B [deg]")

    def build(self) -> Operation:
        return ArmAngles(tuple(math.radians(a) for a in self.angles_deg))


class AddCoaxialOp(_Model):
    """Operation 4: a counter-rotating rotor under each rotor."""

    op: Literal["add_coaxial"]
    lower_thrust_ratio: Pos = Field(
        default=1.0, description="b and d of the lower rotors / upper [-]"
    )

    def build(self) -> Operation:
        return AddCoaxial(self.lower_thrust_ratio)


class RotorPairsOp(_Model):
    """Operation 5: rebuild the main configuration with ``pairs`` rotor pairs."""

    op: Literal["rotor_pairs"]
    pairs: int = Field(ge=2, le=12, description="number of rotor pairs Nr [-]")

    def build(self) -> Operation:
        return RotorPairs(self.pairs)


OperationSpec = Annotated[
    RotateOp
    | CharacteristicAnglesOp
    | ArmLengthsOp
    | ScaleArmsOp
    | ArmAnglesOp
    | AddCoaxialOp
    | RotorPairsOp,
    Field(discriminator="op"),
]


class AeroOverrides(_Model):
    """Aerodynamic coefficients of the full model (None: the parameter set's)."""

    hub_force_coeff: NonNeg | None = Field(
        default=None, description="H_i / (Omega v) [N/((rad/s)(m/s))]"
    )
    rolling_moment_coeff: NonNeg | None = Field(
        default=None, description="B_i / (Omega v) [N m/((rad/s)(m/s))]"
    )
    frame_drag_area_m2: NonNegVec3 | None = Field(
        default=None, description="C_D A per body axis [m^2]"
    )
    air_density: Pos | None = Field(default=None, description="air density rho [kg/m^3]")


class AirframeOverrides(_Model):
    """Replacements of the parameter set's values (None: keep)."""

    mass_kg: Pos | None = Field(default=None, description="mass m [kg]")
    inertia_kgm2: Annotated[list[Pos], Field(min_length=3, max_length=3)] | None = Field(
        default=None, description="(Ix, Iy, Iz) [kg m^2]"
    )
    thrust_coeff: Pos | None = Field(default=None, description="thrust coefficient b [N s^2]")
    drag_coeff: Pos | None = Field(default=None, description="drag-torque coefficient d [N m s^2]")
    rotor_inertia_kgm2: NonNeg | None = Field(
        default=None, description="rotor inertia J_r [kg m^2]"
    )
    omega_min_rad_s: NonNeg | None = Field(default=None, description="minimum rotor speed [rad/s]")
    omega_max_rad_s: Pos | None = Field(default=None, description="maximum rotor speed [rad/s]")
    motor_time_constant_s: NonNeg | None = Field(
        default=None, description="first-order motor time constant [s] (0: ideal motor)"
    )
    arm_m: Pos | None = Field(
        default=None, description="arm length l_M of the main configuration [m]"
    )
    aero: AeroOverrides | None = Field(default=None, description="aerodynamic coefficients")

    def merged(self, other: AirframeOverrides) -> AirframeOverrides:
        """These overrides with ``other``'s non-None values on top."""
        update = {k: getattr(other, k) for k in other.model_fields_set}
        update = {k: v for k, v in update.items() if v is not None}
        if self.aero is not None and other.aero is not None:
            update["aero"] = _merge_set_fields(self.aero, other.aero)
        return self.model_copy(update=update)

    def as_kwargs(self, params: str) -> dict[str, Any]:
        """Keyword overrides for :func:`mfcbench.airframe.make_airframe`."""
        out: dict[str, Any] = {}
        for key in type(self).model_fields:
            value = getattr(self, key)
            if value is None or key == "aero":
                continue
            out[key] = tuple(value) if key == "inertia_kgm2" else value
        if self.aero is not None:
            aero = parameter_set(params).aero
            given = {k: getattr(self.aero, k) for k in self.aero.model_fields_set}
            given = {k: v for k, v in given.items() if v is not None}
            if "frame_drag_area_m2" in given:
                given["frame_drag_area_m2"] = _vec(given["frame_drag_area_m2"])
            out["aero"] = replace(aero, **given)
        return out


class AirframeSpec(_Model):
    """A preset shape (Fig. 2) with a parameter set, structural operations and overrides.

    ``rotors`` replaces the preset's layout (the preset then only names the airframe and picks
    the default parameter set); ``operations`` apply after the preset's own, in order.
    """

    preset: PresetName = Field(default="X4", description="airframe preset (mfcbench airframes)")
    params: ParamsName | None = Field(
        default=None, description="parameter set (default: the preset's)"
    )
    rotors: list[RotorSpec] | None = Field(default=None, min_length=4, description="custom layout")
    operations: list[OperationSpec] = Field(
        default_factory=list, description="structural operations, applied left to right"
    )
    overrides: AirframeOverrides = Field(
        default_factory=lambda: AirframeOverrides(), description="parameter replacements"
    )

    @property
    def params_name(self) -> str:
        return self.params or PRESETS[self.preset].default_params

    def build(
        self,
        factors: dict[str, float] | None = None,
        extra: AirframeOverrides | None = None,
    ) -> Airframe:
        """The airframe; ``extra`` overrides go on top of the file's; ``factors`` (keys of
        :data:`mfcbench.disturbances.FACTOR_KEYS`) multiply mass, inertia, b, d (also the
        per-rotor b, d) and every arm length (parametric uncertainty of the plant)."""
        overrides = self.overrides if extra is None else self.overrides.merged(extra)
        rotors = None if self.rotors is None else tuple(r.build() for r in self.rotors)
        airframe = make_airframe(
            self.preset,
            self.params_name,
            operations=tuple(op.build() for op in self.operations),
            rotors=rotors,
            **overrides.as_kwargs(self.params_name),
        )
        if factors is None:
            return airframe
        fb, fd, fa = factors["thrust_coeff"], factors["drag_coeff"], factors["arm"]
        layout = tuple(
            replace(
                r,
                arm_m=r.arm_m * fa,
                b=None if r.b is None else r.b * fb,
                d=None if r.d is None else r.d * fd,
            )
            for r in airframe.rotors
        )
        ix, iy, iz = airframe.inertia_kgm2
        return airframe.with_params(
            rotors=layout,
            mass_kg=airframe.mass_kg * factors["mass"],
            inertia_kgm2=(ix * factors["inertia_x"], iy * factors["inertia_y"],
                          iz * factors["inertia_z"]),
            thrust_coeff=airframe.thrust_coeff * fb,
            drag_coeff=airframe.drag_coeff * fd,
        )  # fmt: skip

    @model_validator(mode="after")
    def _check(self) -> AirframeSpec:
        kwargs = self.overrides.as_kwargs(self.params_name)
        rotors = None if self.rotors is None else tuple(r.build() for r in self.rotors)
        try:
            make_airframe(self.preset, self.params_name, rotors=rotors)
        except (ValueError, KeyError) as exc:
            raise RuleError.at(("rotors",) if rotors else (), _plain(exc)) from None
        try:
            base = make_airframe(self.preset, self.params_name, rotors=rotors, **kwargs)
        except (ValueError, KeyError) as exc:
            raise RuleError.at(("overrides",), _plain(exc)) from None
        layout = base.rotors
        for i, op in enumerate(self.operations):
            try:
                layout = op.build()(layout)
            except ValueError as exc:
                raise RuleError.at(("operations", i), _plain(exc)) from None
        try:
            airframe = self.build()
        except ValueError as exc:
            where: Loc = ("operations",) if self.operations else ()
            raise RuleError.at(where, _plain(exc)) from None
        try:
            Mixer(airframe)
        except AllocationError as exc:
            raise RuleError.at((), _plain(exc)) from None
        return self


def _plain(exc: BaseException) -> str:
    """The message of an exception, without the quotes KeyError adds."""
    if isinstance(exc, KeyError) and exc.args:
        return str(exc.args[0])
    return str(exc)


# --- plant and simulation ----------------------------------------------------------------------


class EffectsSpec(_Model):
    """Switches of the full model's effects (thrust and drag torque are always on)."""

    hub_force: bool = Field(default=True, description="rotor hub forces H (eqs. 5-6)")
    hub_moment: bool = Field(
        default=True, description="hub moment about Z_B (the paper's addition)"
    )
    gyroscopic: bool = Field(default=True, description="rotor gyroscopic moments (eq. 8)")
    flapping: bool = Field(default=True, description="blade flapping moments (eq. 9)")
    frame_drag: bool = Field(default=True, description="fuselage drag")
    motor_dynamics: bool = Field(default=True, description="first-order motor lag")

    def build(self) -> Effects:
        return Effects(**self.model_dump())


class PlantSpec(_Model):
    """Model choice of the simulated vehicle (the paper's simplified model first, the full one
    second). In a case, only the keys given replace the scenario's."""

    model: Literal["full", "simplified"] = Field(
        default="full",
        description="full: eqs. 1-10; simplified: eq. 19 (no aerodynamics, no motor lag)",
    )
    inputs: Literal["rotor_speeds", "u"] = Field(
        default="rotor_speeds",
        description="rotor_speeds: allocation + motors; u: u fed to the model",
    )
    effects: EffectsSpec = Field(
        default_factory=lambda: EffectsSpec(), description="effect switches"
    )
    gravity_m_s2: Pos = Field(default=GRAVITY, description="gravity g [m/s^2]")

    def merged(self, override: PlantSpec) -> PlantSpec:
        merged: PlantSpec = _merge_set_fields(self, override)
        return merged

    def build(self, airframe: Airframe) -> Plant:
        return Plant(
            airframe=airframe,
            model=self.model,
            effects=self.effects.build(),
            inputs=self.inputs,
            gravity=self.gravity_m_s2,
        )


def _is_multiple(value: float, step: float) -> bool:
    ratio = value / step
    return round(ratio) >= 1 and abs(ratio - round(ratio)) <= 1e-9 * ratio


class SimulationSpec(_Model):
    """Integration grid and divergence limits."""

    dt_s: Pos = Field(default=1e-3, description="RK4 integration step [s]")
    duration_s: Pos = Field(description="simulated time [s], a multiple of dt_s")
    history_stride: int = Field(
        default=10, ge=1, description="integration steps per history row [-]"
    )
    divergence_angle_deg: float = Field(
        default=85.0, gt=0, le=180, description="|phi| or |theta| beyond this: diverged [deg]"
    )
    divergence_position_m: Pos = Field(
        default=50.0, description="position error beyond this: diverged [m]"
    )

    @property
    def n_steps(self) -> int:
        return round(self.duration_s / self.dt_s)

    @model_validator(mode="after")
    def _check(self) -> SimulationSpec:
        if not _is_multiple(self.duration_s, self.dt_s):
            raise RuleError.at(
                ("duration_s",),
                f"must be a multiple of dt_s = {self.dt_s:g} s (got {self.duration_s:g} s = "
                f"{self.duration_s / self.dt_s:.6g} dt_s)",
            )
        return self


# --- reference ---------------------------------------------------------------------------------


class _Buildable(_Model):
    """A model whose ``build()`` may raise ValueError: refused at the model itself."""

    def build(self) -> Any:  # pragma: no cover - interface
        raise NotImplementedError

    @model_validator(mode="after")
    def _check_build(self) -> Any:
        try:
            self.build()
        except ValueError as exc:
            raise RuleError.at((), str(exc)) from None
        return self


class HoverRef(_Buildable):
    """Constant position setpoint."""

    kind: Literal["hover"]
    point_m: Vec3 = Field(default_factory=lambda: [0.0, 0.0, 1.0], description="setpoint [m]")

    def build(self) -> PositionReference:
        return Hover(self.point_m)


class StepRef(_Buildable):
    """One smooth (C^3) setpoint step from ``start_m`` to ``end_m``."""

    kind: Literal["step"]
    start_m: Vec3 = Field(description="initial setpoint [m]")
    end_m: Vec3 = Field(description="final setpoint [m]")
    t0_s: NonNeg = Field(default=1.0, description="start of the step [s]")
    duration_s: Pos = Field(default=2.0, description="duration of the step [s]")

    def build(self) -> PositionReference:
        return SmoothStep(self.start_m, self.end_m, self.t0_s, self.duration_s)


class StepsRef(_Buildable):
    """Successive smooth steps through ``points_m`` (initial setpoint then K targets)."""

    kind: Literal["steps"]
    points_m: list[Vec3] = Field(min_length=2, description="K + 1 setpoints [m]")
    times_s: list[NonNeg] = Field(min_length=1, description="K step start times [s]")
    duration_s: Annotated[
        list[Pos],
        BeforeValidator(
            lambda v: [v] if isinstance(v, int | float) and not isinstance(v, bool) else v
        ),
        WithJsonSchema(
            {
                "anyOf": [
                    {"type": "number", "exclusiveMinimum": 0},
                    {"type": "array", "items": {"type": "number", "exclusiveMinimum": 0}},
                ]
            }
        ),
    ] = Field(
        default_factory=lambda: [2.0],
        min_length=1,
        description="duration of each step (scalar: all) [s]",
    )

    def build(self) -> PositionReference:
        durations = self.duration_s[0] if len(self.duration_s) == 1 else self.duration_s
        return StepSequence(self.points_m, self.times_s, durations)


class _PeriodicMotion(_Buildable):
    """Timing shared by the periodic references: a smooth speed ramp, start time, duration."""

    period_s: Pos = Field(description="period at full speed [s]")
    ramp_time_s: Pos | None = Field(
        default=None, description="speed ramp duration [s] (default period)"
    )
    t0_s: NonNeg = Field(default=0.0, description="start time [s]")
    duration_s: Pos | None = Field(
        default=None, description="total motion time [s] (None: forever)"
    )


class CircleRef(_PeriodicMotion):
    """Horizontal circle, counter-clockwise seen from above, started and stopped at rest."""

    kind: Literal["circle"]
    center_m: Vec3 = Field(description="centre [m]")
    radius_m: Pos = Field(description="radius [m]")
    phase_deg: float = Field(default=0.0, description="start angle [deg]")

    def build(self) -> PositionReference:
        return Circle(
            self.center_m,
            self.radius_m,
            self.period_s,
            math.radians(self.phase_deg),
            self.ramp_time_s,
            t0=self.t0_s,
            duration=self.duration_s,
        )


class HelixRef(_PeriodicMotion):
    """Circle plus a constant climb rate after the ramp."""

    kind: Literal["helix"]
    center_m: Vec3 = Field(description="centre at the start [m]")
    radius_m: Pos = Field(description="radius [m]")
    climb_rate_m_s: float = Field(description="vertical speed at full speed [m/s]")
    phase_deg: float = Field(default=0.0, description="start angle [deg]")

    def build(self) -> PositionReference:
        return Helix(
            self.center_m,
            self.radius_m,
            self.period_s,
            self.climb_rate_m_s,
            self.ramp_time_s,
            phase=math.radians(self.phase_deg),
            t0=self.t0_s,
            duration=self.duration_s,
        )


class LemniscateRef(_PeriodicMotion):
    """Figure eight x = a sin(theta), y = b sin(2 theta) about ``center_m``."""

    kind: Literal["lemniscate"]
    center_m: Vec3 = Field(description="centre (crossing point) [m]")
    a_m: Pos = Field(description="half width along X_E [m]")
    b_m: Pos = Field(description="half width along Y_E [m]")

    def build(self) -> PositionReference:
        return Lemniscate(
            self.center_m,
            self.a_m,
            self.b_m,
            self.period_s,
            self.ramp_time_s,
            t0=self.t0_s,
            duration=self.duration_s,
        )


class WaypointsRef(_Buildable):
    """Rest-to-rest polynomial segments through ``points_m`` at ``times_s``."""

    kind: Literal["waypoints"]
    points_m: list[Vec3] = Field(min_length=2, description="waypoints [m]")
    times_s: list[NonNeg] = Field(min_length=2, description="one time per waypoint [s]")
    method: Literal["min_jerk", "min_snap"] = Field(
        default="min_snap", description="segment polynomial"
    )

    def build(self) -> PositionReference:
        return Waypoints(self.points_m, self.times_s, self.method)


PositionSpec = Annotated[
    HoverRef | StepRef | StepsRef | CircleRef | HelixRef | LemniscateRef | WaypointsRef,
    Field(discriminator="kind"),
]


class ConstantYawRef(_Buildable):
    """psi_r = psi_deg."""

    kind: Literal["constant"]
    psi_deg: float = Field(default=0.0, description="yaw [deg]")

    def build(self) -> YawProfile:
        return ConstantYaw(math.radians(self.psi_deg))


class YawStepRef(_Buildable):
    """Smooth yaw step from ``psi0_deg`` to ``psi1_deg`` (no wrapping)."""

    kind: Literal["step"]
    psi0_deg: float = Field(default=0.0, description="initial yaw [deg]")
    psi1_deg: float = Field(description="final yaw [deg]")
    t0_s: NonNeg = Field(default=1.0, description="start of the step [s]")
    duration_s: Pos = Field(default=2.0, description="duration of the step [s]")

    def build(self) -> YawProfile:
        return YawStep(
            math.radians(self.psi0_deg), math.radians(self.psi1_deg), self.t0_s, self.duration_s
        )


class YawRateRef(_Buildable):
    """Constant yaw rate after a smooth ramp."""

    kind: Literal["rate"]
    rate_deg_s: float = Field(description="yaw rate at full speed [deg/s]")
    ramp_time_s: Pos = Field(default=1.0, description="rate ramp duration [s]")
    psi0_deg: float = Field(default=0.0, description="initial yaw [deg]")
    t0_s: NonNeg = Field(default=0.0, description="start time [s]")
    duration_s: Pos | None = Field(
        default=None, description="total rotation time [s] (None: forever)"
    )

    def build(self) -> YawProfile:
        return YawRate(
            math.radians(self.rate_deg_s),
            self.ramp_time_s,
            psi0=math.radians(self.psi0_deg),
            t0=self.t0_s,
            duration=self.duration_s,
        )


YawSpec = Annotated[ConstantYawRef | YawStepRef | YawRateRef, Field(discriminator="kind")]


class ReferenceSpec(_Model):
    """Position reference and yaw profile (Earth frame, Z up)."""

    position: PositionSpec = Field(
        default_factory=lambda: HoverRef(kind="hover"), description="position reference"
    )
    yaw: YawSpec = Field(
        default_factory=lambda: ConstantYawRef(kind="constant"), description="yaw profile"
    )

    def build(self) -> Trajectory3D:
        return Trajectory3D(self.position.build(), self.yaw.build())


# --- controllers -------------------------------------------------------------------------------


class BandwidthGains(_Model):
    """Gains from one bandwidth: closed-loop poles at -w (triple, ChannelGains.from_bandwidth)."""

    bandwidth_rad_s: Pos = Field(description="closed-loop bandwidth w [rad/s]")
    integral: bool = Field(default=True, description="integral action (K_I = w^3)")
    integral_limit: Pos | None = Field(
        default=None, description="anti-windup limit on |int e| [y s]"
    )

    def build(self) -> ChannelGains:
        g = ChannelGains.from_bandwidth(self.bandwidth_rad_s, integral=self.integral)
        return g if self.integral_limit is None else replace(g, integral_limit=self.integral_limit)


class ExplicitGains(_Model):
    """Explicit gains of e'' + K_D e' + K_P e + K_I int e = 0 (eq. 28)."""

    kp: Pos = Field(description="K_P [1/s^2]")
    ki: NonNeg = Field(description="K_I [1/s^3]")
    kd: Pos = Field(description="K_D [1/s]")
    integral_limit: Pos | None = Field(
        default=None, description="anti-windup limit on |int e| [y s]"
    )

    def build(self) -> ChannelGains:
        limit = math.inf if self.integral_limit is None else self.integral_limit
        return ChannelGains(kp=self.kp, ki=self.ki, kd=self.kd, integral_limit=limit)


def _gain_tag(value: Any) -> str:
    """``{bandwidth_rad_s...}`` or ``{kp, ki, kd}``: a mapping with none of kp, ki, kd is taken
    as a bandwidth entry (so that a misspelt bandwidth_rad_s is reported as such)."""
    if isinstance(value, BandwidthGains):
        return "bandwidth"
    if isinstance(value, dict) and not {"kp", "ki", "kd"} & set(value):
        return "bandwidth"
    return "explicit"


GainEntry = Annotated[
    Annotated[BandwidthGains, Tag("bandwidth")] | Annotated[ExplicitGains, Tag("explicit")],
    Discriminator(_gain_tag),
]


class GainsSpec(_Model):
    """Tracking gains per channel: group entries (position = x, y, z; attitude = phi, theta;
    yaw = psi) and per-channel entries, which override their group. Each entry is either
    ``{bandwidth_rad_s}`` or ``{kp, ki, kd}``."""

    position: GainEntry | None = Field(default=None, description="x, y, z")
    attitude: GainEntry | None = Field(default=None, description="phi, theta")
    yaw: GainEntry | None = Field(default=None, description="psi")
    x: GainEntry | None = None
    y: GainEntry | None = None
    z: GainEntry | None = None
    phi: GainEntry | None = None
    theta: GainEntry | None = None
    psi: GainEntry | None = None

    def sources(self) -> dict[str, str]:
        """Channel -> the key its gains come from."""
        out = {}
        for ch in CL.CHANNEL_NAMES:
            if getattr(self, ch) is not None:
                out[ch] = ch
            elif getattr(self, _GROUP_OF[ch]) is not None:
                out[ch] = _GROUP_OF[ch]
        return out

    def resolve(self) -> dict[str, ChannelGains]:
        entries: dict[str, BandwidthGains | ExplicitGains] = {
            ch: getattr(self, key) for ch, key in self.sources().items()
        }
        return {ch: entry.build() for ch, entry in entries.items()}

    @model_validator(mode="after")
    def _check(self) -> GainsSpec:
        missing = [ch for ch in CL.CHANNEL_NAMES if ch not in self.sources()]
        if missing:
            groups = sorted({_GROUP_OF[ch] for ch in missing}, key=list(CHANNEL_GROUPS).index)
            raise RuleError.at(
                (),
                f"no gains for channel(s) {', '.join(missing)} (give {' or '.join(groups)}, "
                "or each channel)",
            )
        return self


class ChannelValues(_Model):
    """One positive value per channel: group values, optionally overridden per channel."""

    position: Pos = Field(description="x, y, z")
    attitude: Pos = Field(description="phi, theta")
    yaw: Pos = Field(description="psi")
    x: Pos | None = None
    y: Pos | None = None
    z: Pos | None = None
    phi: Pos | None = None
    theta: Pos | None = None
    psi: Pos | None = None

    def resolve(self) -> dict[str, tuple[float, str]]:
        """Channel -> (value, key it comes from)."""
        out = {}
        for ch in CL.CHANNEL_NAMES:
            value = getattr(self, ch)
            key = ch if value is not None else _GROUP_OF[ch]
            out[ch] = (float(getattr(self, key)), key)
        return out


class SlidingSpec(_Model):
    """Sliding-mode term K_s sat(s / Phi) (SMC, SMC-MFC)."""

    ks: ChannelValues = Field(description="sliding gain K_s [channel acceleration: m/s^2, rad/s^2]")
    boundary_layer: ChannelValues = Field(
        description="boundary layer Phi [units of the sliding variable: m/s, rad/s]"
    )


class ObserverSpec(_Model):
    """Linear extended state observer (ADRC), poles at -omega_o."""

    bandwidth_rad_s: ChannelValues = Field(description="observer bandwidth omega_o [rad/s]")


class FiniteDifferenceEstimator(_Model):
    """y'' by first difference of the measured rate, first-order low-pass filtered."""

    kind: Literal["finite_difference"]
    filter_tau_s: NonNeg = Field(default=0.01, description="low-pass time constant [s] (0: none)")


class AlgebraicEstimator(_Model):
    """Fliess-Join windowed algebraic estimator (Simpson quadrature)."""

    kind: Literal["algebraic"]
    window: int = Field(
        default=7, ge=3, le=101, description="window in controller samples (odd) [-]"
    )

    @model_validator(mode="after")
    def _check(self) -> AlgebraicEstimator:
        if self.window % 2 == 0:
            raise RuleError.at(("window",), f"must be odd (Simpson's rule), got {self.window}")
        return self


class ExactEstimator(_Model):
    """Oracle: the true acceleration (verification only)."""

    kind: Literal["exact"]


EstimatorSpec = Annotated[
    FiniteDifferenceEstimator | AlgebraicEstimator | ExactEstimator,
    Field(discriminator="kind"),
]


class LimitsSpec(_Model):
    """Outer-loop tilt limit and thrust limits."""

    tilt_max_deg: float = Field(
        default=35.0, gt=0, lt=90, description="limit on |phi_r|, |theta_r| [deg]"
    )
    thrust_min_ratio: NonNeg = Field(default=0.1, description="u_z >= ratio m g [-]")
    thrust_max_ratio: Pos = Field(
        default=2.5, description="u_z <= ratio m g [-] (and the rotors' max)"
    )

    @model_validator(mode="after")
    def _check(self) -> LimitsSpec:
        if self.thrust_min_ratio >= self.thrust_max_ratio:
            raise RuleError.at(
                ("thrust_min_ratio",),
                f"must be < thrust_max_ratio = {self.thrust_max_ratio:g} "
                f"(got {self.thrust_min_ratio:g})",
            )
        return self


_CONTROLLER_WHO = r"^controller .*? \((\w+)\)(?:, channel (\w+))?: (.*)$"


class _ControllerBase(_Model):
    """Fields shared by every controller kind."""

    kind: str
    name: str = Field(min_length=1, description="unique name (legends, run ids)")
    dt_s: Pos = Field(
        default=0.005, description="controller sample time [s], a multiple of sim dt_s"
    )
    gains: GainsSpec = Field(description="tracking gains (eq. 28)")
    limits: LimitsSpec = Field(
        default_factory=lambda: LimitsSpec(), description="tilt and thrust limits"
    )
    ref_filter_tau_s: NonNeg = Field(
        default=0.02, description="low-pass time constant of the phi_r, theta_r derivatives [s]"
    )

    def _extras(self) -> dict[str, Any]:
        """Per-channel extra gain fields (ks, phi, observer_bandwidth)."""
        return {}

    def _estimator(self) -> dict[str, Any]:
        return {}

    def config(self) -> ControllerConfig:
        """The kernel's :class:`ControllerConfig`."""
        gains = self.gains.resolve()
        extras = self._extras()
        for ch, extra in extras.items():
            gains[ch] = replace(gains[ch], **extra)
        return ControllerConfig(
            name=self.name,
            kind=self.kind,  # type: ignore[arg-type]
            gains=gains,
            dt_s=self.dt_s,
            tilt_max_rad=math.radians(self.limits.tilt_max_deg),
            thrust_min_ratio=self.limits.thrust_min_ratio,
            thrust_max_ratio=self.limits.thrust_max_ratio,
            ref_filter_tau_s=self.ref_filter_tau_s,
            **self._estimator(),
        )

    def _rule_checks(self) -> list[tuple[Loc, str]]:
        return []

    @model_validator(mode="after")
    def _check(self) -> Any:
        problems = self._rule_checks()
        if problems:
            raise RuleError(problems)
        try:
            self.config().validate()
        except ControllerConfigError as exc:
            m = re.match(_CONTROLLER_WHO, str(exc))
            if m is None:
                raise RuleError.at(("gains",), str(exc)) from None
            channel, reason = m.group(2), m.group(3)
            if channel is None:
                raise RuleError.at(("gains",), reason) from None
            source = self.gains.sources().get(channel, channel)
            raise RuleError.at(("gains", source), f"channel {channel}: {reason}") from None
        return self


class _MfcMixin(_Model):
    estimator: EstimatorSpec = Field(
        default_factory=lambda: FiniteDifferenceEstimator(kind="finite_difference"),
        description="estimator of y'' (model-free kinds)",
    )

    def _estimator(self) -> dict[str, Any]:
        est = self.estimator
        if isinstance(est, FiniteDifferenceEstimator):
            return {"differentiator": "finite_difference", "filter_tau_s": est.filter_tau_s}
        if isinstance(est, AlgebraicEstimator):
            return {"differentiator": "algebraic", "window": est.window}
        return {"differentiator": "exact"}


class _SlidingMixin(_Model):
    sliding: SlidingSpec = Field(description="sliding-mode term (smc, smc_mfc)")

    def _extras(self) -> dict[str, Any]:
        ks = self.sliding.ks.resolve()
        phi = self.sliding.boundary_layer.resolve()
        return {ch: {"ks": ks[ch][0], "phi": phi[ch][0]} for ch in CL.CHANNEL_NAMES}


class PidController(_ControllerBase):
    """PID with gravity and reference-acceleration feed-forward (baseline)."""

    kind: Literal["pid"]


class IpidController(_MfcMixin, _ControllerBase):
    """Intelligent PID: classical model-free control, eqs. (23)-(27)."""

    kind: Literal["ipid"]


class RmfcController(_MfcMixin, _ControllerBase):
    """Revisited model-free control, eqs. (29)-(33)."""

    kind: Literal["rmfc"]


class SmcController(_SlidingMixin, _ControllerBase):
    """Sliding-mode control on the nominal model, with boundary layer."""

    kind: Literal["smc"]


class SmcMfcController(_MfcMixin, _SlidingMixin, _ControllerBase):
    """Revisited MFC with a sliding-mode auxiliary term (the paper's SMC-MFC)."""

    kind: Literal["smc_mfc"]


class AdrcController(_ControllerBase):
    """Linear ESO-based active disturbance rejection control (Gao 2003)."""

    kind: Literal["adrc"]
    observer: ObserverSpec = Field(description="extended state observer (adrc)")

    def _extras(self) -> dict[str, Any]:
        w = self.observer.bandwidth_rad_s.resolve()
        return {ch: {"observer_bandwidth": w[ch][0]} for ch in CL.CHANNEL_NAMES}

    def _rule_checks(self) -> list[tuple[Loc, str]]:
        nyquist = math.pi / self.dt_s
        out: list[tuple[Loc, str]] = []
        seen: set[str] = set()
        for value, key in self.observer.bandwidth_rad_s.resolve().values():
            if value >= nyquist and key not in seen:
                seen.add(key)
                out.append(
                    (
                        ("observer", "bandwidth_rad_s", key),
                        f"must be < pi/dt_s = {nyquist:.4g} rad/s (Nyquist rate of dt_s = "
                        f"{self.dt_s:g} s), got {value:g}",
                    )
                )
        return out


ControllerSpec = Annotated[
    PidController
    | IpidController
    | RmfcController
    | SmcController
    | SmcMfcController
    | AdrcController,
    Field(discriminator="kind"),
]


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


# --- cases, Monte Carlo, scenario --------------------------------------------------------------


class NominalSpec(_Model):
    """The airframe the controllers believe: the scenario's (or case's) airframe before
    uncertainty, with these overrides on top."""

    overrides: AirframeOverrides = Field(
        default_factory=lambda: AirframeOverrides(), description="nominal parameter replacements"
    )


class CaseSpec(_Model):
    """One test condition. ``disturbances`` replaces the scenario's keys one by one; ``plant``
    replaces the keys given; ``airframe`` replaces the whole airframe (airframe gallery)."""

    name: str = Field(min_length=1, description="unique name")
    description: str = Field(default="", description="free text")
    disturbances: DisturbancesSpec | None = Field(
        default=None, description="disturbance replacements"
    )
    plant: PlantSpec | None = Field(default=None, description="plant replacements")
    airframe: AirframeSpec | None = Field(default=None, description="airframe replacement")


class MonteCarloSpec(_Model):
    """Monte Carlo repetitions per case and controller."""

    samples: int = Field(default=1, ge=1, description="samples per case [-]")


class OutputSpec(_Model):
    """What the runner stores."""

    history_samples: int = Field(
        default=1, ge=0, description="time histories kept for the first N samples of each case [-]"
    )
    history_cases: list[str] | None = Field(
        default=None,
        description="cases whose time histories are kept (default: every case); the others keep "
        "their metrics only (smaller folders and reports)",
    )

    def keeps_history(self, case: str, sample: int) -> bool:
        return sample < self.history_samples and (
            self.history_cases is None or case in self.history_cases
        )


@dataclass(frozen=True)
class ResolvedCase:
    """A case with the scenario's defaults filled in."""

    index: int
    name: str
    airframe: AirframeSpec
    plant: PlantSpec
    disturbances: DisturbancesSpec


def _default_cases() -> list[CaseSpec]:
    return [CaseSpec(name="nominal")]


class Scenario(_Model):
    """A benchmark scenario: a vehicle, a reference, controllers and test cases.

    Runs: every case x every controller x ``monte_carlo.samples``. Top-level keys starting with
    ``x-`` are ignored (a place for YAML anchors shared by several controllers).
    """

    model_config = ConfigDict(
        **_Model.model_config, json_schema_extra={"patternProperties": {"^x-": {}}}
    )

    name: str = Field(min_length=1, description="title")
    description: str = Field(default="", description="free text")
    seed: int = Field(default=0, ge=0, description="base seed of every random draw [-]")
    airframe: AirframeSpec = Field(
        default_factory=lambda: AirframeSpec(), description="simulated vehicle"
    )
    plant: PlantSpec = Field(default_factory=lambda: PlantSpec(), description="model choice")
    simulation: SimulationSpec = Field(description="integration grid")
    reference: ReferenceSpec = Field(
        default_factory=lambda: ReferenceSpec(), description="reference"
    )
    nominal: NominalSpec = Field(
        default_factory=lambda: NominalSpec(), description="controllers' model"
    )
    controllers: list[ControllerSpec] = Field(min_length=1, description="controllers compared")
    disturbances: DisturbancesSpec = Field(
        default_factory=lambda: DisturbancesSpec(), description="shared by every case"
    )
    cases: list[CaseSpec] = Field(
        default_factory=_default_cases, min_length=1, description="default: one case 'nominal'"
    )
    monte_carlo: MonteCarloSpec = Field(
        default_factory=lambda: MonteCarloSpec(), description="repetitions"
    )
    output: OutputSpec = Field(default_factory=lambda: OutputSpec(), description="stored results")

    @model_validator(mode="before")
    @classmethod
    def _drop_extensions(cls, data: Any) -> Any:
        """Top-level keys starting with ``x-`` are ignored: a place for YAML anchors."""
        if isinstance(data, dict):
            return {
                k: v for k, v in data.items() if not (isinstance(k, str) and k.startswith("x-"))
            }
        return data

    def case(self, index: int) -> ResolvedCase:
        """Case ``index`` with the scenario's airframe, plant and disturbances filled in."""
        c = self.cases[index]
        plant = self.plant if c.plant is None else self.plant.merged(c.plant)
        dist = (
            self.disturbances
            if c.disturbances is None
            else self.disturbances.merged(c.disturbances)
        )
        return ResolvedCase(index, c.name, c.airframe or self.airframe, plant, dist)

    def n_runs(self, samples: int | None = None) -> int:
        n = self.monte_carlo.samples if samples is None else samples
        return len(self.cases) * len(self.controllers) * n

    def controller_steps(self) -> list[int]:
        """Simulation steps per controller sample, per controller."""
        return [round(c.dt_s / self.simulation.dt_s) for c in self.controllers]

    @model_validator(mode="after")
    def _check(self) -> Scenario:
        problems: list[tuple[Loc, str]] = []
        for field, items in (("controllers", self.controllers), ("cases", self.cases)):
            first: dict[str, int] = {}
            for i, item in enumerate(items):
                if item.name in first:
                    problems.append(
                        (
                            (field, i, "name"),
                            f"duplicate name {item.name!r} (also {field}[{first[item.name]}])",
                        )
                    )
                first.setdefault(item.name, i)
        names = [c.name for c in self.cases]
        for i, name in enumerate(self.output.history_cases or []):
            if name not in names:
                problems.append(
                    (("output", "history_cases", i), f"unknown case {name!r} (cases: {names})")
                )
        dt = self.simulation.dt_s
        for i, c in enumerate(self.controllers):
            if not _is_multiple(c.dt_s, dt):
                problems.append(
                    (
                        ("controllers", i, "dt_s"),
                        f"must be a multiple of simulation.dt_s = {dt:g} s (got {c.dt_s:g} s "
                        f"= {c.dt_s / dt:.6g} dt_s)",
                    )
                )
            elif c.dt_s > self.simulation.duration_s:
                problems.append(
                    (
                        ("controllers", i, "dt_s"),
                        f"must be <= simulation.duration_s = {self.simulation.duration_s:g} s",
                    )
                )
        seen: set[Loc] = set()
        for i, raw in enumerate(self.cases):
            case = self.case(i)
            for loc, msg in self._case_problems(i, raw, case):
                if loc not in seen:
                    seen.add(loc)
                    problems.append((loc, msg))
        if problems:
            raise RuleError(problems)
        return self

    def _case_problems(self, i: int, raw: CaseSpec, case: ResolvedCase) -> list[tuple[Loc, str]]:
        out: list[tuple[Loc, str]] = []
        in_case = raw.disturbances is not None and "fault" in raw.disturbances.model_fields_set
        fault_loc: Loc = (
            ("cases", i, "disturbances", "fault")
            if in_case
            else (
                "disturbances",
                "fault",
            )
        )
        air_loc: Loc = ("cases", i, "airframe") if raw.airframe is not None else ("airframe",)
        try:
            nominal = case.airframe.build(extra=self.nominal.overrides)
        except (ValueError, KeyError) as exc:
            where = ("nominal", "overrides") if raw.airframe is None else air_loc
            return [(where, f"nominal airframe of case {case.name!r}: {_plain(exc)}")]
        fault = case.disturbances.fault
        if fault is not None:
            n = nominal.n_rotors
            if fault.rotor > n:
                out.append(
                    (
                        (*fault_loc, "rotor"),
                        f"must be <= {n}: case {case.name!r} flies {case.airframe.preset} with "
                        f"{n} rotors (got {fault.rotor})",
                    )
                )
            elif fault.reallocate:
                try:
                    Mixer(nominal, np.array(fault.effectiveness_vector(n)))
                except AllocationError as exc:
                    out.append(
                        (
                            fault_loc,
                            f"case {case.name!r}: {exc}; set reallocate: false to keep the "
                            "healthy allocation",
                        )
                    )
        return out


#: Discriminator values of every tagged union (skipped when a pydantic location is mapped back
#: to the YAML document).
UNION_TAGS: frozenset[str] = frozenset(
    {
        "hover", "step", "steps", "circle", "helix", "lemniscate", "waypoints", "constant", "rate",
        "pid", "ipid", "rmfc", "smc", "smc_mfc", "adrc", "finite_difference", "algebraic",
        "exact", "gust", "dryden", "sinusoid", "bandwidth", "explicit", "rotate",
        "characteristic_angles", "arm_lengths", "scale_arms", "arm_angles", "add_coaxial",
        "rotor_pairs",
    }
)  # fmt: skip
