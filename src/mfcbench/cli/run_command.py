"""The ``run`` command: a scenario's runs with a progress bar that appears only once the results
folder is ready, SIGTERM handled like Ctrl-C (the finished runs kept, with the command that
completes them), and the ranking printed at the end."""

from __future__ import annotations

import shlex
import signal
from pathlib import Path
from types import FrameType
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from .executor_options import AddressOption, ExecutorChoice, ExecutorOption, WorkersOption
from .program import startup_done
from .scenario_commands import compile_plugins
from .terminal import console, fail


def run(
    scenario: Annotated[Path, typer.Argument(help="Scenario YAML file.")],
    out: Annotated[
        Path | None, typer.Option(help="Results folder (default: results/<time>-<name>).")
    ] = None,
    samples: Annotated[int | None, typer.Option(min=1, help="Monte Carlo samples.")] = None,
    seed: Annotated[
        int | None, typer.Option(min=0, help="Base seed (default: the file's).")
    ] = None,
    executor: ExecutorOption = ExecutorChoice.auto,
    workers: WorkersOption = None,
    address: AddressOption = None,
    resume: Annotated[bool, typer.Option(help="Complete an interrupted run in --out.")] = False,
    batch_size: Annotated[int | None, typer.Option(min=1, help="Runs per batch.")] = None,
    allow_large: Annotated[
        bool,
        typer.Option(
            "--allow-large",
            help="Run a scenario beyond the size limits (steps, memory, disk) on purpose.",
        ),
    ] = False,
) -> None:
    """Simulate every controller, case and sample of a scenario; write the results folder."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from ..run import RunError, ranked_table, run_scenario
    from ..run.locations import default_out_dir
    from ..run.ranking import ranked_rows
    from ..scenario import ScenarioError, check_budget, load_scenario_sources

    if address is not None and executor is not ExecutorChoice.dask:
        raise fail("--address: only with --executor dask")
    try:
        loaded = load_scenario_sources(scenario)  # errors before any output, progress bar too
        scn = loaded[0]
        check_budget(scn, str(scenario), samples, allow_large=allow_large)
    except ScenarioError as exc:
        raise fail(str(exc)) from None
    compile_plugins(scenario, scn)
    if out is None:
        out = default_out_dir(scn.name)
    progress = Progress(
        "[progress.description]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        transient=False,
    )
    first: list[int] = []
    resume_cmd = _resume_command(scenario, out, samples, seed, executor, allow_large)

    def terminated(signum: int, frame: FrameType | None) -> None:
        raise KeyboardInterrupt  # SIGTERM ends like Ctrl-C: workers stopped, folder kept

    previous = signal.signal(signal.SIGTERM, terminated)
    phase = _starting_phase(executor)
    bar = progress.add_task(phase, total=None)

    def report(done: int, total: int) -> None:
        if not first:  # the folder is ready: only now any output
            first.append(done)  # runs already done (resume)
            if phase.startswith("compiling") and not progress.console.is_terminal:
                progress.console.print(f"{phase}...", highlight=False)  # a log: no live bar
            progress.start()
        elif done > first[0] and len(first) == 1:
            first.append(done)
            progress.update(bar, description="runs")
            startup_done()  # the kernels are loaded (numba's start-up objects are frozen too)
        progress.update(bar, completed=done, total=total)

    try:
        try:
            summary = run_scenario(
                scenario,
                out=out,
                samples=samples,
                seed=seed,
                executor=executor.value,
                workers=workers,
                address=address,
                resume=resume,
                batch_size=batch_size,
                progress=report,
                allow_large=allow_large,
                preloaded=loaded,
            )
        except BaseException:
            if first:  # the error message alone, no half bar above it
                progress.live.transient = True
                progress.stop()
            raise
        if first:
            progress.stop()
    except (ScenarioError, RunError) as exc:
        raise fail(str(exc)) from None
    except KeyboardInterrupt:
        kept = (
            f"finished runs are kept in {out}; complete them with `{resume_cmd}`"
            if Path(out).is_dir()
            else "nothing was written"
        )
        raise fail(f"interrupted: {kept}", 130) from None
    finally:
        signal.signal(signal.SIGTERM, previous)
        startup_done()
    rd = summary.run_dir
    repaired = f", {summary.n_repaired} damaged part(s) recomputed" if summary.n_repaired else ""
    console.print(
        f"results: {rd.path}  ({summary.n_runs} runs, {summary.n_simulated} simulated"
        f"{repaired}, {summary.wall_s:.1f} s)",
        highlight=False,
    )
    if summary.rows:  # this call wrote the table: no pandas needed to rank it
        _print_ranked(ranked_rows(summary.rows, summary.cases))
    else:
        _print_ranked(ranked_table(rd))


def _resume_command(
    scenario: Path,
    out: Path,
    samples: int | None,
    seed: int | None,
    executor: ExecutorChoice,
    allow_large: bool,
) -> str:
    """The command that completes an interrupted run: the same options that change results."""
    words = ["mfcbench", "run", str(scenario), "--out", str(out), "--resume"]
    if samples is not None:
        words += ["--samples", str(samples)]
    if seed is not None:
        words += ["--seed", str(seed)]
    if executor is not ExecutorChoice.auto:
        words += ["--executor", executor.value]
    if allow_large:
        words.append("--allow-large")
    return shlex.join(words)


def _starting_phase(executor: ExecutorChoice) -> str:
    """What the progress bar says until the first batch returns: numba compiles the kernels
    on the first run on a machine, once (the runner compiles before any worker starts); later
    runs load them from its cache."""
    from ..sim.warmup import COMPILING_MESSAGE, kernels_cached

    if not kernels_cached():
        return COMPILING_MESSAGE
    return (
        "starting workers"
        if executor in (ExecutorChoice.process, ExecutorChoice.dask)
        else "starting"
    )


def _print_ranked(frame: Any) -> None:
    table = Table(title="ranking by 3-D position ISE (mean over samples)")
    for col in ("case", "rank", "controller", "pos3d ISE m^2 s", "diverged"):
        table.add_column(col)
    rows = frame.itertuples(index=False) if hasattr(frame, "itertuples") else frame
    for row in rows:
        ise = "DIVERGED" if row.ise != row.ise else f"{row.ise:.4g}"
        table.add_row(
            str(row.case), str(row.rank), str(row.controller), ise, str(int(row.diverged))
        )
    console.print(table)
