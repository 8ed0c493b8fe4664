"""The commands that read a scenario file without simulating it: ``validate`` (the checks and a
summary), ``warm-up`` (compile the kernels its runs need) and ``schema`` (the JSON Schema of
scenario files), with the check of its plug-in controllers that ``run`` shares."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer

from .terminal import fail


def validate(
    scenario: Annotated[Path, typer.Argument(help="Scenario YAML file.")],
    allow_large: Annotated[
        bool, typer.Option("--allow-large", help="Accept a scenario beyond the size limits.")
    ] = False,
) -> None:
    """Check a scenario file and print a one-screen summary (exit 2 on any error)."""
    from ..scenario import ScenarioError, check_budget, load_scenario, scenario_summary

    try:
        scn = load_scenario(scenario)
        size = check_budget(scn, str(scenario), allow_large=allow_large)
    except ScenarioError as exc:
        raise fail(str(exc)) from None
    compile_plugins(scenario, scn)
    typer.echo(scenario_summary(scn))
    typer.echo(f"size: {size.describe()}")


def warm_up(
    scenario: Annotated[
        Path | None,
        typer.Argument(help="Scenario YAML file (default: an X4 with ideal sensing and an EKF)."),
    ] = None,
) -> None:
    """Compile the closed-loop kernels that the scenario's runs need, once per machine (numba
    caches them; later runs and their workers load them): for cluster nodes and CI images."""
    from ..run.warm import WarmedUp, warm_up_scenario
    from ..scenario import ScenarioError, load_scenario

    scn = None
    if scenario is not None:
        try:
            scn = load_scenario(scenario)
        except ScenarioError as exc:
            raise fail(str(exc)) from None
        compile_plugins(scenario, scn)

    def said(w: WarmedUp) -> None:
        how = "loaded from the cache" if w.cached else "compiled"
        typer.echo(f"{how} in {w.seconds:.1f} s: {'; '.join(w.kernels)}")

    done = warm_up_scenario(scn, progress=said)
    typer.echo(f"{len(done)} warm-up(s), {sum(w.seconds for w in done):.1f} s")


def compile_plugins(path: Path, scn: Any) -> None:
    """Compile the scenario's plug-in controllers (exit 2 naming the first that fails)."""
    from ..control.registry import PluginError, compile_plugin
    from ..scenario.models import PluginController

    for i, c in enumerate(scn.controllers):
        if isinstance(c, PluginController):
            try:
                compile_plugin(c.entry)
            except PluginError as exc:
                raise fail(f"{path}: controllers[{i}] ({c.name}): {exc}") from None


def schema(
    plugins: Annotated[
        bool,
        typer.Option(
            "--plugins",
            help="Merge the parameters of the installed controller plug-ins (mfcbench "
            "controllers); the committed schema/scenario.schema.json is without them.",
        ),
    ] = False,
) -> None:
    """Print the JSON Schema of scenario files (for editor completion)."""
    from ..scenario import scenario_json_schema

    typer.echo(json.dumps(scenario_json_schema(plugins=plugins), indent=2, sort_keys=True))
