"""The ``tune`` command: the scenario's one tuning procedure for every controller (or those of
``--only``), its progress on stderr and each controller's start and best parameters."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from .executor_options import AddressOption, ExecutorChoice, ExecutorOption, WorkersOption
from .terminal import fail


def tune(
    scenario: Annotated[Path, typer.Argument(help="Scenario YAML file with a tuning: block.")],
    out: Annotated[
        Path | None, typer.Option(help="Folder of the tuned scenario and record (default: beside).")
    ] = None,
    executor: ExecutorOption = ExecutorChoice.auto,
    workers: WorkersOption = None,
    address: AddressOption = None,
    only: Annotated[
        list[str] | None,
        typer.Option(
            "--only",
            help="Tune only this controller (repeatable) and update the existing "
            "<stem>-tuned.yaml and <stem>-tuning.json in place, the others kept.",
        ),
    ] = None,
) -> None:
    """Tune every controller by the scenario's one procedure (differential evolution, same
    objective, budget, training samples and seed for each); write <stem>-tuned.yaml (extends
    the scenario, held-out samples) and <stem>-tuning.json (the record). With --only, tune
    just the named controllers and update both files, the others' entries and records kept."""
    from ..run.executors import ExecutorError
    from ..scenario import ScenarioError
    from ..tune import TuneError, tune_scenario

    if address is not None and executor is not ExecutorChoice.dask:
        raise fail("--address: only with --executor dask")

    def report(name: str, done: int, total: int) -> None:
        typer.echo(f"{name}: {done}/{total} evaluations", err=True)

    try:
        res = tune_scenario(
            scenario,
            out_dir=out,
            executor=executor.value,
            workers=workers,
            address=address,
            progress=report,
            only=only or None,
        )
    except (ScenarioError, TuneError, ExecutorError) as exc:
        raise fail(str(exc)) from None
    except KeyboardInterrupt:  # the files are written only at the end
        raise fail("interrupted: nothing was written", 130) from None
    metric = res.record["tuning"]["objective"]["metric"]
    for name, c in res.record["controllers"].items():
        if only and name not in only:
            continue
        typer.echo(
            f"{name}: objective ({metric}, training set) {c['start_cost']:.4g} -> "
            f"{c['best_cost']:.4g} in {c['evaluations']} evaluations"
        )
        for p in c["parameters"]:
            typer.echo(
                f"  {p['path']}: {p['start']:.4g} -> {p['best']:.4g}  [{p['lo']:g}, {p['hi']:g}]"
            )
    for name, parts in res.record.get("derived", {}).items():
        if only and name not in only:
            continue
        typer.echo(f"{name}: started from the derived {', '.join(parts)} (docs/tuning.md)")
    for why in res.record.get("skipped", {}).values():
        typer.echo(f"skipped: {why}")
    typer.echo(str(res.tuned_path))
    typer.echo(str(res.record_path))
