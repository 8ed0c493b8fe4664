"""The catalogue commands: what the package offers before any scenario is written, the Fig. 2
airframe presets and parameter sets (``airframes``) and the control laws, built-in and
installed as plug-ins (``controllers``)."""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
import typer
from rich.table import Table

from ..airframe import PARAMETER_SETS, PRESETS, AllocationError, Mixer, make_airframe
from .terminal import console, fail


def airframes(
    show: Annotated[
        str | None, typer.Option(help="Print this preset's rotor table and mixer.")
    ] = None,
    params: Annotated[
        str | None, typer.Option(help="Parameter set (default: the preset's).")
    ] = None,
) -> None:
    """List the Fig. 2 airframe presets and parameter sets, or show one preset in detail."""
    if show is None:
        table = Table(title="airframe presets (Fig. 2)")
        for col in ("name", "figure", "rotors", "default params", "shape"):
            table.add_column(col)
        for p in PRESETS.values():
            n = make_airframe(p.name).n_rotors
            table.add_row(p.name, p.figure, str(n), p.default_params, p.description)
        console.print(table)
        sets = Table(title="parameter sets (aerodynamic terms: docs/aerodynamics.md)")
        for col in ("name", "mass kg", "arm m", "b N s^2", "d N m s^2", "J_r kg m^2"):
            sets.add_column(col)
        sets.add_column("source")
        sets.add_column("assumed (no source gives these)")
        for s in PARAMETER_SETS.values():
            sets.add_row(
                s.name,
                f"{s.mass_kg:g}",
                f"{s.arm_m:g}",
                f"{s.thrust_coeff:.4g}",
                f"{s.drag_coeff:.4g}",
                f"{s.rotor_inertia_kgm2:.3g}",
                s.source,
                s.assumed,
            )
        console.print(sets)
        return
    if show not in PRESETS:
        raise fail(f"--show: unknown preset {show!r} (known: {', '.join(PRESETS)})")
    if params is not None and params not in PARAMETER_SETS:
        raise fail(
            f"--params: unknown parameter set {params!r} (known: {', '.join(PARAMETER_SETS)})"
        )
    af = make_airframe(show, params)
    console.print(f"[bold]{show}[/bold]: {PRESETS[show].description}")
    console.print(
        f"operations: main configuration, {PRESETS[show].pairs} pairs"
        + "".join(f"; {op.describe()}" for op in PRESETS[show].operations)
    )
    console.print(
        f"m = {af.mass_kg:g} kg, I = {af.inertia_kgm2} kg m^2, hover "
        f"{af.hover_speed_rad_s():.1f} rad/s; {af.source}",
        highlight=False,
    )
    rotors = Table(title="rotors")
    for col in ("i", "arm l_i m", "alpha_i deg", "S_p", "x m", "y m"):
        rotors.add_column(col, justify="right")
    for i, r in enumerate(af.rotors):
        x, y = r.position_m
        rotors.add_row(
            str(i + 1),
            f"{r.arm_m:.4f}",
            f"{math.degrees(r.angle_rad):.2f}",
            f"{r.spin:+d}",
            f"{x:+.4f}",
            f"{y:+.4f}",
        )
    console.print(rotors)
    try:
        mixer = Mixer(af)
    except AllocationError as exc:
        raise fail(str(exc)) from None
    mix = Table(title=f"mixer Theta, eq. (18) (condition {mixer.condition:.3g})")
    mix.add_column("row")
    for i in range(af.n_rotors):
        mix.add_column(f"rotor {i + 1}", justify="right")
    for name, row in zip(("u_z", "u_phi", "u_theta", "u_psi"), mixer.theta, strict=True):
        mix.add_row(name, *(f"{v:.4e}" for v in np.asarray(row)))
    console.print(mix)


def controllers(
    show: Annotated[
        str | None, typer.Option(help="Print this plug-in's parameters (name or entry).")
    ] = None,
) -> None:
    """List the built-in control laws and the installed controller plug-ins."""
    from importlib.metadata import PackageNotFoundError, version

    from ..control.registry import (
        BUILTIN_DESCRIPTIONS,
        ENTRY_POINT_GROUP,
        PluginError,
        installed_plugins,
        load_plugin,
    )

    if show is not None:
        try:
            plugin = load_plugin(show)
        except PluginError as exc:
            raise fail(str(exc)) from None
        console.print(f"{plugin.name}: {plugin.description} (level {plugin.level})")
        if plugin.source:
            console.print(f"source: {plugin.source}")
        params = Table(title=f"params of {plugin.name} ({plugin.params.__name__})")
        for col in ("field", "default", "description"):
            params.add_column(col)
        for name, info in plugin.params.model_fields.items():
            default = "required" if info.is_required() else repr(info.get_default())
            params.add_row(name, default, info.description or "")
        console.print(params)
        return
    table = Table(title="controllers (scenario kind, or kind: plugin with entry)")
    for col in ("kind / entry", "level", "from", "description"):
        table.add_column(col)
    for kind, text in BUILTIN_DESCRIPTIONS.items():
        table.add_row(kind, "u", "built-in", text)
    for name, ep in sorted(installed_plugins().items()):
        dist = ep.dist.name if ep.dist is not None else "?"
        try:
            dist += f" {version(dist)}"
        except (PackageNotFoundError, ValueError):
            pass
        try:
            plugin = load_plugin(name)
            table.add_row(name, plugin.level, f"{dist} ({ep.value})", plugin.description)
        except PluginError as exc:
            table.add_row(name, "-", f"{dist} ({ep.value})", f"[red]broken[/red]: {exc}")
    console.print(table)
    if not installed_plugins():
        console.print(f"no plug-ins installed (entry-point group {ENTRY_POINT_GROUP!r})")
