"""A closed-loop run described in plain Python objects, and its result: :class:`RunSpec` (the
plant, the controller and the nominal airframe it believes, the reference, disturbances,
sensing and the run's seed) and :class:`RunResult` (its metric vector and time history). What
:func:`mfcbench.sim.batch.simulate_runs` takes and returns; they know nothing of arrays."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..airframe.geometry import Airframe
from ..control.config import ControllerConfig
from ..control.plugin_config import PluginControllerConfig
from ..dynamics.plant import Plant
from ..estimation.config import EstimatorConfig
from ..references.base import Reference
from ..sensors.config import SensorSuite
from . import contracts as C

__all__ = ["RunResult", "RunSpec", "history_columns"]


@dataclass
class RunSpec:
    """One closed-loop run.

    dist: (K, 9) wind [m/s, R_E], force [N, R_E], torque [N m, R_B] per controller sample, or
    None for none. noise_std / noise_bias: (12,) on the measured state (x y z, v, euler, rates).
    fault_time_s and fault_effectiveness: a rotor loss of effectiveness at that time;
    reallocate: the allocation switches to the weakened mixer at the fault (detection assumed).
    compute_delay_s: the controller's command is applied this long after its sample;
    actuator_delay_s: the rotor commands reach the motors this long after the allocation (both
    multiples of dt_s). sensors: the realistic sensors (IMU, position, heading, barometer), flown
    when ``estimation`` is a filter; estimation: the estimator every controller flies on (kind
    "ideal": the true state plus noise_std / noise_bias, at the controller rate, as always).
    steady_state_from_s: start of the steady-state window of the *_ss metrics (None: the
    reference's default, mfcbench.metrics.default_steady_state_from); settling_band: fraction
    of the step size for the settling time of step references (docs/metrics.md).
    """

    plant: Plant
    controller: ControllerConfig | PluginControllerConfig
    reference: Reference
    duration_s: float
    dt_s: float = 1e-3
    nominal: Airframe | None = None
    dist: NDArray[np.float64] | None = None
    noise_std: NDArray[np.float64] | None = None
    noise_bias: NDArray[np.float64] | None = None
    seed: int = 0
    fault_time_s: float = math.inf
    fault_effectiveness: tuple[float, ...] | None = None
    reallocate: bool = True
    history_stride: int = 10
    divergence_angle_rad: float = math.radians(85.0)
    divergence_position_m: float = 50.0
    x0: NDArray[np.float64] | None = None
    compute_delay_s: float = 0.0
    actuator_delay_s: float = 0.0
    sensors: SensorSuite | None = None
    estimation: EstimatorConfig = field(default_factory=EstimatorConfig)
    steady_state_from_s: float | None = None
    settling_band: float = 0.02
    label: dict[str, str] = field(default_factory=dict)

    @property
    def n_steps(self) -> int:
        return round(self.duration_s / self.dt_s)

    @property
    def ctrl_steps(self) -> int:
        return round(self.controller.dt_s / self.dt_s)

    def delay_steps(self, name: str) -> int:
        """A delay [s] (``compute_delay_s`` or ``actuator_delay_s``) in simulation steps; it must
        be a non-negative multiple of dt_s."""
        value = float(getattr(self, name))
        steps = round(value / self.dt_s)
        if (
            value < 0
            or not math.isfinite(value)
            or abs(steps * self.dt_s - value) > 1e-9 * max(1.0, value)
        ):
            raise ValueError(
                f"{name} must be a non-negative multiple of dt_s = {self.dt_s:g} s (got {value:g})"
            )
        return steps


@dataclass
class RunResult:
    """One run's metrics and history (and why a plug-in stopped it, if it did)."""

    spec: RunSpec
    metrics: NDArray[np.float64]  # (NM,) see mfcbench.metrics
    history: NDArray[np.float64]  # (rows, columns) see history_columns(n_rotors)
    failure: str | None = None  # why a controller plug-in stopped the run (it is diverged)


def history_columns(n_rotors: int) -> list[str]:
    """Names of the time-history columns written by the loop (contracts.H_*)."""
    return [*C.HISTORY_FIXED_COLUMNS, *(f"omega_{i + 1}" for i in range(n_rotors))]
