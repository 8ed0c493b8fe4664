"""The ``mfcbench`` command line: a thin layer over the library API."""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from . import __version__
from .airframe import PARAMETER_SETS, PRESETS, AllocationError, Mixer, make_airframe

app = typer.Typer(
    name="mfcbench",
    help="Generic multirotor models and model-free control benchmarks (Bouzid et al., ICUAS 2018).",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
console = Console()


def fail(message: str, code: int = 2) -> typer.Exit:
    """Print a one-line error and return the Exit to raise (no traceback)."""
    typer.echo(f"error: {message}", err=True)
    return typer.Exit(code)


@app.callback(invoke_without_command=True)
def main(
    version: Annotated[bool, typer.Option("--version", help="Print the version and exit.")] = False,
) -> None:
    if version:
        console.print(f"mfcbench {__version__}")
        raise typer.Exit(0)


@app.command()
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
        sets = Table(title="parameter sets")
        for col in ("name", "mass kg", "arm m", "b N s^2", "d N m s^2", "source"):
            sets.add_column(col)
        for s in PARAMETER_SETS.values():
            sets.add_row(
                s.name,
                f"{s.mass_kg:g}",
                f"{s.arm_m:g}",
                f"{s.thrust_coeff:.4g}",
                f"{s.drag_coeff:.4g}",
                s.source,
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
