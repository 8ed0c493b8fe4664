"""The ``mfcbench`` command line: a thin layer over the library API.

This package builds the typer app and registers the commands, one module per group of
commands that read the same thing (the catalogue, a scenario file, a results folder) or that
carry their own machinery (``run``, ``tune``)."""

from __future__ import annotations

from typing import Annotated

import typer

from .. import __version__
from .catalogue import airframes, controllers
from .program import Program, startup_done
from .results_commands import baseline, compare, findings, report, table
from .run_command import run
from .scenario_commands import schema, validate, warm_up
from .terminal import console
from .tune_command import tune

app = Program(
    name="mfcbench",
    help="Generic multirotor models and model-free control benchmarks (Bouzid et al., ICUAS 2018).",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)


@app.callback(invoke_without_command=True)
def main(
    ctx: typer.Context,
    version: Annotated[bool, typer.Option("--version", help="Print the version and exit.")] = False,
) -> None:
    if ctx.invoked_subcommand != "run":
        startup_done()  # `run` starts collecting once its scenario is loaded
    if version:
        console.print(f"mfcbench {__version__}")
        raise typer.Exit(0)


app.command()(airframes)
app.command()(validate)
app.command("warm-up")(warm_up)
app.command()(controllers)
app.command()(schema)
app.command()(run)
app.command()(report)
app.command()(table)
app.command()(findings)
app.command()(tune)
app.command()(compare)
app.command()(baseline)

__all__ = ["app"]
