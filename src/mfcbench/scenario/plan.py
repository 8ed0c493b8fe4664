"""From a validated scenario to run tasks, and from a task to the kernel's :class:`RunSpec`.

Runs: every case x every controller x every Monte Carlo sample, in that nesting order.

Seeds (common random numbers). Each (case, sample) gets one 32-bit seed,
``SeedSequence(entropy=scenario.seed, spawn_key=(case_index, sample))``, THE SAME for every
controller: all controllers of a case and sample face the same uncertainty draw, the same wind
realization and the same sensor-noise sequence, so that their differences come from the
controllers only (a paired comparison, with much less Monte Carlo variance). Seeds differ across
cases and samples. :func:`build_spec` derives three independent child streams from the task's
seed, ``SeedSequence(task.seed).spawn(3)``: parametric uncertainty, wind, and the seed of the
kernel's sensor-noise generator.

The wind is sampled once per (case, sample) on the grid of the greatest common divisor of the
controllers' sample times, and every controller takes its own samples from it, so controllers
with different sample times still see the same realization.
"""

from __future__ import annotations

import math
import re
import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..airframe.geometry import Airframe
from ..disturbances import CompositeWind, DrydenTurbulence, SumProfile
from ..disturbances.wind import PreparedWind
from ..dynamics import indices as ix
from ..dynamics.plant import Plant
from ..sim.run_spec import RunSpec
from .models import Scenario

if TYPE_CHECKING:
    from ..control.stepper import ControllerStepper

__all__ = ["RunTask", "build_spec", "dist_times", "plan_tasks", "stepper_for", "task_seed"]


def _slug(name: str, limit: int = 32) -> str:
    slug = re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-")
    return slug[:limit].rstrip("-") or "x"


@dataclass(frozen=True)
class RunTask:
    """One run of a scenario: case and controller (names and indices), Monte Carlo sample and
    the seed of that (case, sample)."""

    case: str
    case_index: int
    controller: str
    controller_index: int
    sample: int
    seed: int

    @property
    def run_id(self) -> str:
        """Filesystem-safe and unique within a scenario: ``c00-nominal__k02-smc-mfc__s0003``."""
        return (
            f"c{self.case_index:02d}-{_slug(self.case)}__k{self.controller_index:02d}-"
            f"{_slug(self.controller)}__s{self.sample:04d}"
        )


def task_seed(base_seed: int, case_index: int, sample: int) -> int:
    """The 32-bit seed of (case, sample), shared by every controller."""
    ss = np.random.SeedSequence(entropy=base_seed, spawn_key=(case_index, sample))
    return int(ss.generate_state(1, dtype=np.uint32)[0])


def plan_tasks(
    scenario: Scenario, *, samples: int | None = None, seed: int | None = None
) -> list[RunTask]:
    """Every run: cases x controllers x samples (``samples``, ``seed``: override the file's)."""
    n = scenario.monte_carlo.samples if samples is None else int(samples)
    base = scenario.seed if seed is None else int(seed)
    if n < 1:
        raise ValueError(f"samples must be >= 1 (got {n})")
    if base < 0:
        raise ValueError(f"seed must be >= 0 (got {base})")
    tasks = []
    for ci, case in enumerate(scenario.cases):
        seeds = [task_seed(base, ci, k) for k in range(n)]
        for ki, ctrl in enumerate(scenario.controllers):
            for k in range(n):
                tasks.append(RunTask(case.name, ci, ctrl.name, ki, k, seeds[k]))
    return tasks


def dist_times(scenario: Scenario, controller_index: int) -> NDArray[np.float64]:
    """Controller sample times k dt_c [s], k = 0..ceil(n_steps / ctrl_steps) - 1: the rows of
    ``RunSpec.dist``."""
    sim = scenario.simulation
    steps = scenario.controller_steps()[controller_index]
    k = np.arange(math.ceil(sim.n_steps / steps))
    return np.round(k * steps * sim.dt_s, 12)


#: Bytes of sampled wind :func:`build_spec` keeps per scenario for the other controllers of the
#: same (case, sample) (tasks come controller by controller: a whole sample set is kept).
WIND_MEMO_BYTES = 64 * 2**20


class _Memo:
    """What every task of one scenario object shares, computed once: the reference (one
    object, so that the loop samples it once), its samples on the wind grid, the wind and the
    plant of each (case, sample) (the same realization for every controller: common random
    numbers), and per case the parts no draw changes (the resolved case, the nominal airframe,
    the noise levels, the sensors, the estimator, the wind models prepared for the
    reference's flight: every sample flies the same reference, so its Dryden filters are the
    same and the samples differ in the draws only) and each controller's configuration on
    that nominal airframe. Only a cache: the numbers are those of computing everything per
    task. Tasks share these objects (all immutable), so that the packing of a batch, which
    packs each distinct object once, packs them once (one mixer per nominal airframe, one
    controller packing per configuration)."""

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario  # held: the memo is keyed by id(scenario)
        self.lock = threading.Lock()
        self.reference: Any = None
        self.ref_samples: Any = None
        self.wind: OrderedDict[tuple[int, int], NDArray[np.float64]] = OrderedDict()
        self.wind_bytes = 0
        self.plants: OrderedDict[tuple[int, int], Plant] = OrderedDict()
        self.cases: dict[int, _CaseParts] = {}
        self.winds: dict[tuple[int, int], PreparedWind] = {}
        self.controllers: dict[tuple[int, int], Any] = {}

    def keep_wind(self, key: tuple[int, int], wind: NDArray[np.float64]) -> None:
        with self.lock:
            if key in self.wind:
                return
            self.wind[key] = wind
            self.wind_bytes += wind.nbytes
            while self.wind_bytes > WIND_MEMO_BYTES and len(self.wind) > 1:
                _, old = self.wind.popitem(last=False)
                self.wind_bytes -= old.nbytes

    def keep_plant(self, key: tuple[int, int], plant: Plant) -> Plant:
        """The plant kept for ``key`` (the first one kept when two threads built it)."""
        with self.lock:
            kept = self.plants.setdefault(key, plant)
            while len(self.plants) > PLANT_MEMO_RUNS:
                self.plants.popitem(last=False)
            return kept


#: Plants of (case, sample) :func:`build_spec` keeps for the other controllers (like the wind).
PLANT_MEMO_RUNS = 4096


@dataclass(frozen=True)
class _CaseParts:
    """The parts of a case's runs that depend on the case only (see :class:`_Memo`)."""

    case: Any  # ResolvedCase
    nominal: Airframe
    uncertainty: Any  # ParametricUncertainty | None
    noise_std: NDArray[np.float64] | None
    noise_bias: NDArray[np.float64] | None
    sensors: Any  # SensorSuite | None
    estimation: Any  # EstimatorConfig


def _read_only(a: NDArray[np.float64]) -> NDArray[np.float64]:
    a = np.array(a, dtype=np.float64)
    a.flags.writeable = False  # shared by every run of the case
    return a


def _case_parts(scenario: Scenario, memo: _Memo, index: int) -> _CaseParts:
    parts = memo.cases.get(index)
    if parts is not None:
        return parts
    case = scenario.case(index)
    unc = case.disturbances.uncertainty
    noise_std = noise_bias = None
    if case.disturbances.noise is not None:
        noise = case.disturbances.noise.build()
        noise_std, noise_bias = _read_only(noise.std), _read_only(noise.bias)
    parts = _CaseParts(
        case=case,
        nominal=case.airframe.build(extra=scenario.nominal.overrides),
        uncertainty=None if unc is None else unc.build(),
        noise_std=noise_std,
        noise_bias=noise_bias,
        sensors=None if case.sensors is None else case.sensors.build(),
        estimation=case.estimation.build(),
    )
    with memo.lock:
        return memo.cases.setdefault(index, parts)


def _controller_config(scenario: Scenario, memo: _Memo, task: RunTask, nominal: Airframe) -> Any:
    key = (task.case_index, task.controller_index)
    cfg = memo.controllers.get(key)
    if cfg is None:
        cfg = scenario.controllers[task.controller_index].config(nominal)
        with memo.lock:
            cfg = memo.controllers.setdefault(key, cfg)
    return cfg


_MEMOS: OrderedDict[int, _Memo] = OrderedDict()
_MEMOS_LOCK = threading.Lock()


def _memo(scenario: Scenario) -> _Memo:
    with _MEMOS_LOCK:
        memo = _MEMOS.get(id(scenario))
        if memo is None or memo.scenario is not scenario:
            memo = _MEMOS[id(scenario)] = _Memo(scenario)
            while len(_MEMOS) > 4:
                _MEMOS.popitem(last=False)
        else:
            _MEMOS.move_to_end(id(scenario))
        return memo


def _check_task(scenario: Scenario, task: RunTask) -> None:
    if not 0 <= task.case_index < len(scenario.cases):
        raise ValueError(f"task case index {task.case_index} out of range")
    if not 0 <= task.controller_index < len(scenario.controllers):
        raise ValueError(f"task controller index {task.controller_index} out of range")
    if scenario.cases[task.case_index].name != task.case:
        raise ValueError(f"task case {task.case!r} is not case {task.case_index} of the scenario")
    if scenario.controllers[task.controller_index].name != task.controller:
        raise ValueError(
            f"task controller {task.controller!r} is not controller {task.controller_index}"
        )


def build_spec(scenario: Scenario, task: RunTask, *, history: bool | None = None) -> RunSpec:
    """The :class:`RunSpec` of one task; deterministic given (scenario, task).

    Plant: the case's airframe with the uncertainty factors (mass, inertia, b, d, arms);
    nominal: the same airframe without uncertainty, plus ``nominal.overrides``. ``dist``
    (K, 9): wind (Dryden driven by the airspeed |v_r - steady wind| and altitude z_r), force
    [N, Earth frame], torque [N m, body frame] at the controller sample times. ``history``:
    keep the time history (None: for the first ``output.history_samples`` samples only).
    Latency: the case's ``latency`` (computation and actuator delays); sensing: the case's
    ``sensors`` and ``estimation`` (every controller of the case flies on the same estimate).
    """
    _check_task(scenario, task)
    memo = _memo(scenario)
    parts = _case_parts(scenario, memo, task.case_index)
    case = parts.case
    sim = scenario.simulation
    dist_spec = case.disturbances
    unc_ss, wind_ss, noise_ss = np.random.SeedSequence(task.seed).spawn(3)

    plant = memo.plants.get((task.case_index, task.seed))
    if plant is None:
        factors = None
        unc = dist_spec.uncertainty
        if unc is not None:
            model = parts.uncertainty
            if unc.mode == "sampled":
                factors = model.sample(np.random.default_rng(unc_ss))
            else:
                factors = model.fixed(unc.corner_z())
        plant = memo.keep_plant(
            (task.case_index, task.seed), case.plant.build(case.airframe.build(factors=factors))
        )
    nominal = parts.nominal
    if memo.reference is None:
        memo.reference = scenario.reference.build()
    reference = memo.reference

    dist = None
    if dist_spec.wind or dist_spec.force or dist_spec.torque:
        times = dist_times(scenario, task.controller_index)
        dist = np.zeros((times.size, ix.ND))
        if dist_spec.wind:
            steps = scenario.controller_steps()
            g = math.gcd(*steps)
            wind = memo.wind.get((task.case_index, task.seed))
            if wind is None:
                wind = _sample_wind(scenario, memo, task.case_index, dist_spec.wind, g, wind_ss)
                memo.keep_wind((task.case_index, task.seed), wind)
            pick = np.arange(times.size) * (steps[task.controller_index] // g)
            dist[:, ix.D_WIND : ix.D_WIND + 3] = wind[pick]
        if dist_spec.force:
            force = SumProfile([f.build() for f in dist_spec.force]).sample(times)
            dist[:, ix.D_FORCE : ix.D_FORCE + 3] = force
        if dist_spec.torque:
            torque = SumProfile([f.build() for f in dist_spec.torque]).sample(times)
            dist[:, ix.D_TORQUE : ix.D_TORQUE + 3] = torque

    fault_time = math.inf
    fault_eff = None
    reallocate = True
    if dist_spec.fault is not None:
        fault_time = dist_spec.fault.time_s
        fault_eff = dist_spec.fault.effectiveness_vector(plant.airframe.n_rotors)
        reallocate = dist_spec.fault.reallocate

    if history is None:
        history = scenario.output.keeps_history(task.case, task.sample)
    return RunSpec(
        plant=plant,
        controller=_controller_config(scenario, memo, task, nominal),
        reference=reference,
        duration_s=sim.duration_s,
        dt_s=sim.dt_s,
        nominal=nominal,
        dist=dist,
        noise_std=parts.noise_std,
        noise_bias=parts.noise_bias,
        seed=int(noise_ss.generate_state(1, dtype=np.uint32)[0]),
        fault_time_s=fault_time,
        fault_effectiveness=fault_eff,
        reallocate=reallocate,
        history_stride=sim.history_stride if history else sim.n_steps,
        divergence_angle_rad=math.radians(sim.divergence_angle_deg),
        divergence_position_m=sim.divergence_position_m,
        compute_delay_s=case.latency.compute_s,
        actuator_delay_s=case.latency.actuator_s,
        sensors=parts.sensors,
        estimation=parts.estimation,
        steady_state_from_s=scenario.metrics.steady_state_from_s,
        settling_band=scenario.metrics.settling_band,
        label={"case": task.case, "controller": task.controller, "sample": str(task.sample)},
    )


def _sample_wind(
    scenario: Scenario,
    memo: _Memo,
    case_index: int,
    wind_spec: Any,
    g: int,
    wind_ss: np.random.SeedSequence,
) -> NDArray[np.float64]:
    """The wind of one (case, sample) on the grid of g simulation steps [m/s], (K, 3)."""
    prepared = memo.winds.get((case_index, g))
    if prepared is None:
        prepared = _prepare_wind(scenario, memo, wind_spec, g)
        with memo.lock:
            prepared = memo.winds.setdefault((case_index, g), prepared)
    wind: NDArray[np.float64] = prepared.sample(np.random.default_rng(wind_ss))
    return wind


def _prepare_wind(scenario: Scenario, memo: _Memo, wind_spec: Any, g: int) -> PreparedWind:
    """A case's wind models on the grid of g simulation steps, prepared for the reference's
    flight (what every sample shares: the deterministic parts and the Dryden filters)."""
    sim = scenario.simulation
    base_k = np.arange(math.ceil(sim.n_steps / g))
    base_t = np.round(base_k * g * sim.dt_s, 12)
    if memo.ref_samples is None or memo.ref_samples[0] != g:
        memo.ref_samples = (g, memo.reference.sample(base_t))
    samples = memo.ref_samples[1]
    parts = [w.build() for w in wind_spec]
    # Dryden scales with the airspeed: the reference's velocity relative to the steady
    # part of the wind (constant, steps, gusts are deterministic: no draws)
    steady = [w for w in parts if not isinstance(w, DrydenTurbulence)]
    mean = np.zeros((base_t.size, 3))
    if steady:
        mean = CompositeWind(steady).sample(
            base_t, np.random.default_rng(0), airspeed_m_s=1.0, altitude_m=1.0
        )
    return CompositeWind(parts).prepare(
        base_t,
        airspeed_m_s=np.linalg.norm(samples.vel - mean, axis=1),
        altitude_m=samples.pos[:, 2],
    )


def stepper_for(scenario: Scenario, controller: str, case: int | str = 0) -> ControllerStepper:
    """A :class:`~mfcbench.control.stepper.ControllerStepper` of the scenario's controller
    named ``controller``, believing the nominal airframe of ``case`` (index or name: its
    airframe without uncertainty, plus ``nominal.overrides``) and the case's gravity: the
    configuration a study flies, to fly in another simulator."""
    from ..control.stepper import ControllerStepper

    names = [c.name for c in scenario.controllers]
    if controller not in names:
        raise ValueError(f"no controller {controller!r} in the scenario (controllers: {names})")
    cases = [c.name for c in scenario.cases]
    index = case if isinstance(case, int) else cases.index(case) if case in cases else -1
    if not 0 <= index < len(cases):
        raise ValueError(f"no case {case!r} in the scenario (cases: {cases})")
    resolved = scenario.case(index)
    nominal = resolved.airframe.build(extra=scenario.nominal.overrides)
    gravity = resolved.plant.gravity_m_s2
    cfg = scenario.controllers[names.index(controller)].config()
    return ControllerStepper(cfg, nominal, gravity=gravity)
