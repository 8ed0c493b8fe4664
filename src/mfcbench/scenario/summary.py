"""The one-screen text summary of a scenario (``mfcbench validate``, the report): its airframe,
plant, controllers with their gains, cases with their disturbances, and the runs it plans."""

from __future__ import annotations

import json
import textwrap
from collections.abc import Sequence
from typing import Any

from ..airframe import AllocationError
from ..control import layout as CL
from .models import BandwidthGains, DisturbancesSpec, PluginController, Scenario
from .models.base import _Model
from .value_text import format_number, show_value


def _compact(model: _Model, skip: Sequence[str] = ()) -> str:
    """``kind(key=value, ...)`` with the fields given in the file."""
    parts = []
    for key in sorted(model.model_fields_set, key=list(type(model).model_fields).index):
        if key in ("kind", "op", *skip):
            continue
        value = getattr(model, key)
        if isinstance(value, BandwidthGains):
            parts.append(f"{key}={value.bandwidth_rad_s:g} rad/s")
        elif isinstance(value, _Model):
            inner = _compact(value)
            parts.append(f"{key}={inner}" if hasattr(value, "kind") else f"{key}=({inner})")
        elif isinstance(value, list):
            parts.append(f"{key}={json.dumps(value, separators=(',', ':'))}")
        else:
            parts.append(f"{key}={format_number(value)}")
    head = getattr(model, "kind", None) or getattr(model, "op", None) or ""
    return f"{head}({', '.join(parts)})" if head else ", ".join(parts)


def describe_disturbances(d: DisturbancesSpec) -> str:
    """One line: every wind part, force and torque profile, noise, uncertainty and fault."""
    if d.is_empty:
        return "none"
    parts = []
    for label, items in (("wind", d.wind), ("force", d.force), ("torque", d.torque)):
        if items:
            parts.append(f"{label} " + " + ".join(_compact(w) for w in items))
    if d.noise is not None:
        parts.append(f"noise({_compact(d.noise)})")
    if d.uncertainty is not None:
        parts.append(f"uncertainty({_compact(d.uncertainty)})")
    if d.fault is not None:
        f = d.fault
        parts.append(
            f"fault(rotor {f.rotor} at {format_number(f.effectiveness)} from t = "
            f"{format_number(f.time_s)} s{', reallocated' if f.reallocate else ''})"
        )
    return "; ".join(parts)


def _derived_bandwidths(s: Scenario, c: Any) -> str:
    """``derived: position 1.8, attitude 9, yaw 4.5 rad/s`` on the scenario's nominal airframe."""
    try:
        cfg = c.config(s.airframe.build(extra=s.nominal.overrides))
    except ValueError as exc:
        return f"derived: none ({exc})"
    bw = [f"{g} {cfg.gains[ch].kd / 3:.2g}" for g, ch in
          (("position", "x"), ("attitude", "phi"), ("yaw", "psi"))]  # fmt: skip
    return "derived: " + ", ".join(bw) + " rad/s"


def scenario_summary(scenario: Scenario, *, samples: int | None = None) -> str:
    """A one-screen text summary of the scenario and of the runs it plans."""
    s = scenario
    lines = [f"scenario: {s.name}"]
    if s.description:
        lines += textwrap.wrap(s.description, 96, initial_indent="  ", subsequent_indent="  ")

    def airframe_line(label: str, spec: Any) -> str:
        try:
            a = spec.build()
        except (ValueError, KeyError, AllocationError):  # pragma: no cover - validated
            return f"{label}: {spec.preset} (invalid)"
        text = (
            f"{label}: {spec.preset} ({spec.params_name}), {a.n_rotors} rotors, "
            f"m = {a.mass_kg:g} kg, I = ({', '.join(f'{v:.4g}' for v in a.inertia_kgm2)}) kg m^2"
        )
        if spec.operations:
            text += "; operations " + ", ".join(_compact(op) for op in spec.operations)
        given = _compact(spec.overrides)
        if given:
            text += f"; overrides {given}"
        return text

    lines.append(airframe_line("airframe", s.airframe))
    nominal = _compact(s.nominal.overrides)
    lines.append(f"nominal: {'file airframe + ' + nominal if nominal else 'file airframe'}")
    p = s.plant
    effects = [k for k, v in p.effects.model_dump().items() if v]
    lines.append(
        f"plant: {p.model} model, inputs {p.inputs}; effects: "
        + (", ".join(effects) if p.model == "full" and effects else "none")
    )
    sim = s.simulation
    lines.append(
        f"simulation: dt {sim.dt_s:g} s, duration {sim.duration_s:g} s ({sim.n_steps} steps), "
        f"history every {sim.history_stride} steps"
    )
    lines.append(
        f"reference: position {_compact(s.reference.position)}, yaw {_compact(s.reference.yaw)}"
    )
    lines.append(f"controllers ({len(s.controllers)}):")
    for i, c in enumerate(s.controllers):
        if isinstance(c, PluginController):
            params = ", ".join(f"{k}={show_value(v)}" for k, v in c.params.items()) or "defaults"
            lines.append(f"  [{i}] {c.name}: plug-in {c.entry}, dt {c.dt_s:g} s; params {params}")
            continue
        gains = []
        for key in ("position", "attitude", "yaw", *CL.CHANNEL_NAMES):
            entry = getattr(c.gains, key) if c.gains is not None else None
            if isinstance(entry, BandwidthGains):
                gains.append(f"{key} {entry.bandwidth_rad_s:g} rad/s")
            elif entry is not None:
                gains.append(f"{key} ({_compact(entry)})")
        if c.gains is None:
            gains.append(_derived_bandwidths(s, c))
        extra = ""
        for name in ("sliding", "observer", "estimator", "alpha"):
            value = getattr(c, name, None)
            if value is not None and _compact(value):
                extra += f"; {name} {_compact(value)}"
        lines.append(
            f"  [{i}] {c.name}: {c.kind}, dt {c.dt_s:g} s; gains {', '.join(gains)}{extra}"
        )
    lines.append(f"cases ({len(s.cases)}):")
    for i, raw in enumerate(s.cases):
        case = s.case(i)
        text = f"  [{i}] {case.name}: disturbances {describe_disturbances(case.disturbances)}"
        if raw.plant is not None:
            text += f"; plant {_compact(raw.plant)}"
        if raw.airframe is not None:
            text += "; " + airframe_line("airframe", raw.airframe)
        lines.append(text)
    n = s.monte_carlo.samples if samples is None else samples
    lines.append(f"monte carlo: {n} sample(s), seed {s.seed}")
    lines.append(
        f"runs: {len(s.cases)} case(s) x {len(s.controllers)} controller(s) x {n} sample(s) "
        f"= {s.n_runs(n)}"
    )
    return "\n".join(lines)
