"""The whole scenario: cases, Monte Carlo, output, and the cross-field rules."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import (
    ConfigDict,
    Field,
    model_validator,
)

from ...airframe import (
    AllocationError,
    Mixer,
)
from ...airframe.geometry import Airframe
from ...control.config import ControllerConfigError
from ..errors import Loc, RuleError
from .airframe import AirframeOverrides, AirframeSpec
from .base import _is_multiple, _merge_set_fields, _Model, _plain
from .controllers import ControllerSpec
from .disturbances import DisturbancesSpec
from .latency import LatencySpec
from .metrics import MetricsSpec
from .plant import PlantSpec, SimulationSpec
from .references import ReferenceSpec
from .report import ReportSpec
from .sensing import EstimationSpec, SensorsSpec, sensing_rules
from .tuning import TuningSpec

_LOOP_CACHE: dict[str, list[tuple[str, str]]] = {}

# --- cases, Monte Carlo, scenario --------------------------------------------------------------


class NominalSpec(_Model):
    """The airframe the controllers believe: the scenario's (or case's) airframe before
    uncertainty, with these overrides on top."""

    overrides: AirframeOverrides = Field(
        default_factory=lambda: AirframeOverrides(), description="nominal parameter replacements"
    )


class CaseSpec(_Model):
    """One test condition. ``disturbances`` replaces the scenario's keys one by one; ``plant``,
    ``latency``, ``sensors`` and ``estimation`` replace the keys given; ``airframe`` replaces the
    whole airframe (airframe gallery)."""

    name: str = Field(min_length=1, description="unique name")
    description: str = Field(default="", description="free text")
    disturbances: DisturbancesSpec | None = Field(
        default=None, description="disturbance replacements"
    )
    plant: PlantSpec | None = Field(default=None, description="plant replacements")
    airframe: AirframeSpec | None = Field(default=None, description="airframe replacement")
    latency: LatencySpec | None = Field(default=None, description="latency replacements")
    sensors: SensorsSpec | None = Field(default=None, description="sensor replacements")
    estimation: EstimationSpec | None = Field(default=None, description="estimator replacement")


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
    latency: LatencySpec
    sensors: SensorsSpec | None
    estimation: EstimationSpec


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
    report: ReportSpec = Field(default_factory=lambda: ReportSpec(), description="report choices")
    latency: LatencySpec = Field(
        default_factory=lambda: LatencySpec(), description="delays of the control path"
    )
    sensors: SensorsSpec | None = Field(
        default=None, description="realistic sensors (flown when estimation is a filter)"
    )
    estimation: EstimationSpec = Field(
        default_factory=lambda: EstimationSpec(),
        description="the state estimator every controller flies on",
    )
    metrics: MetricsSpec = Field(
        default_factory=lambda: MetricsSpec(), description="steady-state window, settling band"
    )
    tuning: TuningSpec | None = Field(
        default=None, description="the tuning procedure of `mfcbench tune` (docs/tuning.md)"
    )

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
        latency = self.latency if c.latency is None else self.latency.merged(c.latency)
        sensors = self.sensors
        if c.sensors is not None:
            sensors = c.sensors if sensors is None else _merge_set_fields(sensors, c.sensors)
        estimation = (
            self.estimation
            if c.estimation is None
            else _merge_set_fields(self.estimation, c.estimation)
        )
        return ResolvedCase(
            index, c.name, c.airframe or self.airframe, plant, dist, latency, sensors, estimation
        )

    def n_runs(self, samples: int | None = None) -> int:
        n = self.monte_carlo.samples if samples is None else samples
        return len(self.cases) * len(self.controllers) * n

    def reference_controller(self) -> str:
        """The controller the reports compare against (``report.reference_controller``, or
        the first controller)."""
        return self.report.reference_controller or self.controllers[0].name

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
        ref = self.report.reference_controller
        ctrl_names = [c.name for c in self.controllers]
        if ref is not None and ref not in ctrl_names:
            problems.append(
                (
                    ("report", "reference_controller"),
                    f"unknown controller {ref!r} (controllers: {ctrl_names})",
                )
            )
        names = [c.name for c in self.cases]
        for i, name in enumerate(self.output.history_cases or []):
            if name not in names:
                problems.append(
                    (("output", "history_cases", i), f"unknown case {name!r} (cases: {names})")
                )
        t_ss = self.metrics.steady_state_from_s
        if t_ss is not None and t_ss >= self.simulation.duration_s:
            problems.append(
                (
                    ("metrics", "steady_state_from_s"),
                    f"must be < simulation.duration_s = {self.simulation.duration_s:g} s "
                    f"(got {t_ss:g} s)",
                )
            )
        if self.tuning is not None:
            problems += self._tuning_problems(self.tuning)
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
        if not problems:
            # the loops only once everything else holds (they need a valid airframe and plant)
            for i in range(len(self.cases)):
                case = self.case(i)
                nominal = case.airframe.build(extra=self.nominal.overrides)
                for loc, msg in self._loop_problems(case, nominal):
                    if loc not in seen:
                        seen.add(loc)
                        problems.append((loc, msg))
        if problems:
            raise RuleError(problems)
        return self

    def _loop_problems(self, case: ResolvedCase, nominal: Airframe) -> list[tuple[Loc, str]]:
        """Derive what each controller leaves out (control.tuning) and check every loop's
        margins (control.loop_checks) on the plant this case simulates: motor lag of the full
        model with rotor-speed inputs, none otherwise."""
        from ...control.loop_checks import refusals
        from ...control.tuning import TuningError, alpha_ratios

        plant = case.plant
        motor = plant.model == "full" and plant.inputs == "rotor_speeds"
        motor = motor and plant.effects.motor_dynamics
        tau = case.airframe.build().motor_time_constant_s if motor else 0.0
        out: list[tuple[Loc, str]] = []
        many = len({repr(c.airframe) for c in self.cases}) > 1 or len(self.cases) > 1
        where = f" (case {case.name!r})" if many else ""
        for i, c in enumerate(self.controllers):
            if c.kind == "plugin":
                continue  # a plug-in's law is its own: no linear model of it to check
            try:
                cfg = c.config(nominal)
            except TuningError as exc:
                out.append((("controllers", i), f"{exc}{where}"))
                continue
            except ControllerConfigError as exc:
                out.append((("controllers", i), f"{exc}{where}"))
                continue
            steps = round(c.dt_s / self.simulation.dt_s)
            ratios = alpha_ratios(cfg, nominal)  # iPID's alpha / beta: the nominal airframe's
            key = repr((cfg, tau, steps, sorted(ratios.items())))
            if key not in _LOOP_CACHE:
                _LOOP_CACHE[key] = refusals(cfg, tau, substeps=steps, alpha_ratios=ratios)
            for group, msg in _LOOP_CACHE[key]:
                loc: Loc = (
                    ("controllers", i, "gains", group)
                    if c.gains is not None
                    else ("controllers", i)
                )
                out.append((loc, f"{msg}{where}"))
        return out

    def _controller_bounds_problems(self, tuning: TuningSpec) -> list[tuple[Loc, str]]:
        """tuning.controller_bounds: known controllers, parameters each one has, bounds valid
        on the parameter's axis (a plug-in's declared space: control.plugin.Tunable)."""
        from ...control.registry import PluginError, load_plugin
        from .tuning import UNKNOWN_BOUND, known_bound_key, pair_problem

        out: list[tuple[Loc, str]] = []
        by_name = {c.name: c for c in self.controllers}
        for name, per in tuning.controller_bounds.items():
            c = by_name.get(name)
            if c is None:
                out.append(
                    (
                        ("tuning", "controller_bounds", name),
                        f"unknown controller {name!r} (known: {list(by_name)})",
                    )
                )
                continue
            declared: dict[str, bool] = {}  # path -> log axis
            if c.kind == "plugin":
                try:
                    declared = {
                        f"params.{t.path}": t.scale == "log" for t in load_plugin(c.entry).tunable
                    }
                except PluginError:
                    continue  # reported at the controller's entry
            for key, pair in per.items():
                loc: Loc = ("tuning", "controller_bounds", name, key)
                if c.kind == "plugin":
                    base = key.rsplit(".", 1)[0] if key.rsplit(".", 1)[-1].isdigit() else key
                    if base not in declared:
                        known = ", ".join(declared) or "none: the plug-in declares no tunable"
                        out.append((loc, f"not a tunable parameter of {name!r} ({known})"))
                        continue
                    log = declared[base]
                else:
                    if not known_bound_key(key):
                        out.append((loc, UNKNOWN_BOUND))
                        continue
                    log = True
                problem = pair_problem(pair, log=log)
                if problem:
                    out.append((loc, problem))
        return out

    def _tuning_problems(self, tuning: TuningSpec) -> list[tuple[Loc, str]]:
        from ...metrics import metric_names

        out: list[tuple[Loc, str]] = []
        cases = [c.name for c in self.cases]
        for part, spec in (("train", tuning.train), ("holdout", tuning.holdout)):
            for i, name in enumerate(spec.cases or []):
                if name not in cases:
                    out.append(
                        (("tuning", part, "cases", i), f"unknown case {name!r} (cases: {cases})")
                    )
        names = [c.name for c in self.controllers]
        for i, name in enumerate(tuning.controllers or []):
            if name not in names:
                out.append(
                    (("tuning", "controllers", i), f"unknown controller {name!r} (known: {names})")
                )
        out += self._controller_bounds_problems(tuning)
        known = [m for m in metric_names() if not m.startswith("run.diverged")]
        wanted: list[tuple[Loc, str]] = [
            (("tuning", "objective", "metric"), tuning.objective.metric)
        ]
        wanted += [
            (("tuning", "objective", "penalties", i, "metric"), p.metric)
            for i, p in enumerate(tuning.objective.penalties)
        ]
        for loc, metric in wanted:
            if metric not in known:
                out.append(
                    (
                        loc,
                        f"unknown metric {metric!r} (e.g. pos3d.rmse_ss, pos3d.rmse, "
                        "run.energy_j, u_phi.chattering, run.saturation_fraction)",
                    )
                )
        return out

    def _case_problems(self, i: int, raw: CaseSpec, case: ResolvedCase) -> list[tuple[Loc, str]]:
        out: list[tuple[Loc, str]] = []
        dt = self.simulation.dt_s
        for where, msg in sensing_rules(case.sensors, case.estimation, dt):
            from_case = (where[0] == "sensors" and raw.sensors is not None) or (
                where[0] == "estimation" and raw.estimation is not None
            )
            out.append(((("cases", i, *where) if from_case else where), msg))
        for key in ("compute_s", "actuator_s"):
            value = getattr(case.latency, key)
            in_case = raw.latency is not None and key in raw.latency.model_fields_set
            if value > 0 and not _is_multiple(value, dt):
                loc: Loc = ("cases", i, "latency", key) if in_case else ("latency", key)
                out.append(
                    (
                        loc,
                        f"must be a multiple of simulation.dt_s = {dt:g} s (got {value:g} s "
                        f"= {value / dt:.6g} dt_s)",
                    )
                )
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
