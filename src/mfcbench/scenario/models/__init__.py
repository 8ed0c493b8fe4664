"""Pydantic v2 models of a scenario file: what to fly, with what, against what.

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
    cases:        [{name, description, disturbances, plant, airframe, latency, sensors,
                    estimation}]
    monte_carlo:  samples
    output:       history_samples, history_cases
    report:       reference_controller
    latency:      compute_s, actuator_s (the control path's delays)
    sensors:      imu, position, heading, baro (presets or fields)
    estimation:   kind: ideal|complementary|ekf, filter settings
    metrics:      steady_state_from_s, settling_band
    tuning:       objective {metric, penalties, aggregate, diverged_cost}, budget, population,
                  train {cases, samples, seed}, holdout {...}, seed, bounds, controllers

Cross-field rules (raised as :class:`~mfcbench.scenario.errors.RuleError` with the location of
the offending field): controller dt_s a multiple of the simulation dt_s, duration a multiple of
dt_s, unique controller and case names, gains that pass ``ControllerConfig.validate``, ADRC
observer bandwidths below pi/dt_s, latencies and sensor periods multiples of dt_s, fault rotor
index within the rotor count of every case's airframe, airframes whose mixer has full rank, a
report reference controller that is flown.

One module per part of the file: base (shared field types), airframe, plant (and the
integration grid), references, controllers, disturbances, sensing (sensors and estimation),
latency, metrics, report, tuning, scenario (cases and the cross-field rules); the controller
entries in controllers (the union), builtin_controllers, plugin_controller, gains,
estimators, limits and rule_scale.
"""

from .airframe import (
    AddCoaxialOp,
    AeroOverrides,
    AirframeOverrides,
    AirframeSpec,
    ArmAnglesOp,
    ArmLengthsOp,
    CharacteristicAnglesOp,
    OperationSpec,
    RotateOp,
    RotorPairsOp,
    RotorSpec,
    ScaleArmsOp,
)
from .base import (
    UNION_TAGS,
    NonNeg,
    NonNegScalarOrVec3,
    NonNegVec3,
    ParamsName,
    Pos,
    PresetName,
    ScalarOrVec3,
    Vec3,
)
from .builtin_controllers import (
    AdrcController,
    IpidController,
    PidController,
    RmfcController,
    SlidingSpec,
    SmcController,
    SmcMfcController,
)
from .controllers import ControllerSpec
from .disturbances import (
    ConstantProfileSpec,
    ConstantWindSpec,
    DisturbancesSpec,
    DrydenSpec,
    FaultSpec,
    GustSpec,
    NoiseSpec,
    ProfileSpec,
    SinusoidProfileSpec,
    StepProfileSpec,
    UncertaintySpec,
    WindSpec,
    WindStepsSpec,
)
from .estimators import (
    AlgebraicEstimator,
    EstimatorSpec,
    ExactEstimator,
    FiniteDifferenceEstimator,
    ObserverSpec,
)
from .gains import (
    CHANNEL_GROUPS,
    BandwidthGains,
    ChannelValues,
    ExplicitGains,
    GainEntry,
    GainsSpec,
)
from .latency import LatencySpec
from .limits import LimitsSpec
from .metrics import MetricsSpec
from .plant import EffectsSpec, PlantSpec, SimulationSpec
from .plugin_controller import PluginController
from .references import (
    CircleRef,
    ConstantYawRef,
    HelixRef,
    HoverRef,
    LemniscateRef,
    PositionSpec,
    ReferenceSpec,
    StepRef,
    StepsRef,
    WaypointsRef,
    YawRateRef,
    YawSpec,
    YawStepRef,
)
from .report import ReportSpec
from .scenario import CaseSpec, MonteCarloSpec, NominalSpec, OutputSpec, ResolvedCase, Scenario
from .sensing import (
    BaroModel,
    EstimationSpec,
    HeadingModel,
    ImuModel,
    PositionModel,
    SensorsSpec,
    sensing_rules,
)
from .tuning import ObjectiveSpec, PenaltySpec, SampleSetSpec, TuningSpec

__all__ = [
    "CHANNEL_GROUPS",
    "UNION_TAGS",
    "AddCoaxialOp",
    "AdrcController",
    "AeroOverrides",
    "AirframeOverrides",
    "AirframeSpec",
    "AlgebraicEstimator",
    "ArmAnglesOp",
    "ArmLengthsOp",
    "BandwidthGains",
    "BaroModel",
    "CaseSpec",
    "ChannelValues",
    "CharacteristicAnglesOp",
    "CircleRef",
    "ConstantProfileSpec",
    "ConstantWindSpec",
    "ConstantYawRef",
    "ControllerSpec",
    "DisturbancesSpec",
    "DrydenSpec",
    "EffectsSpec",
    "EstimationSpec",
    "EstimatorSpec",
    "ExactEstimator",
    "ExplicitGains",
    "FaultSpec",
    "FiniteDifferenceEstimator",
    "GainEntry",
    "GainsSpec",
    "GustSpec",
    "HeadingModel",
    "HelixRef",
    "HoverRef",
    "ImuModel",
    "IpidController",
    "LatencySpec",
    "LemniscateRef",
    "LimitsSpec",
    "MetricsSpec",
    "MonteCarloSpec",
    "NoiseSpec",
    "NominalSpec",
    "NonNeg",
    "NonNegScalarOrVec3",
    "NonNegVec3",
    "ObjectiveSpec",
    "ObserverSpec",
    "OperationSpec",
    "OutputSpec",
    "ParamsName",
    "PenaltySpec",
    "PidController",
    "PlantSpec",
    "PluginController",
    "Pos",
    "PositionModel",
    "PositionSpec",
    "PresetName",
    "ProfileSpec",
    "ReferenceSpec",
    "ReportSpec",
    "ResolvedCase",
    "RmfcController",
    "RotateOp",
    "RotorPairsOp",
    "RotorSpec",
    "SampleSetSpec",
    "ScalarOrVec3",
    "ScaleArmsOp",
    "Scenario",
    "SensorsSpec",
    "SimulationSpec",
    "SinusoidProfileSpec",
    "SlidingSpec",
    "SmcController",
    "SmcMfcController",
    "StepProfileSpec",
    "StepRef",
    "StepsRef",
    "TuningSpec",
    "UncertaintySpec",
    "Vec3",
    "WaypointsRef",
    "WindSpec",
    "WindStepsSpec",
    "YawRateRef",
    "YawSpec",
    "YawStepRef",
    "sensing_rules",
]
