"""The ``mfcbench`` command line: a thin layer over the library API."""

from __future__ import annotations

import gc
import json
import math
import shlex
import signal
from enum import Enum
from pathlib import Path
from types import FrameType
from typing import Annotated, Any

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from . import __version__
from .airframe import PARAMETER_SETS, PRESETS, AllocationError, Mixer, make_airframe


class _Program(typer.Typer):
    """The ``mfcbench`` program (the console script, ``python -m mfcbench``): the typer app,
    with Python's cyclic garbage collector kept off the objects that start-up creates.

    A run's imports (numba, scipy, pydantic and the scenario models) and numba's loading of
    the kernels leave about 150,000 long-lived container objects that hold no garbage.
    Collecting while they are created traverses them again and again, and the interpreter's
    collections at exit traverse them all several times more (0.25-0.3 s of CPU alone):
    about 0.4 s of the warm six-controller study's CPU in all. So start-up runs with the
    collector off; :func:`_started` (once the command has imported and loaded what it needs)
    moves what exists to the permanent generation (``gc.freeze``) and turns collection on for
    the work itself; and at exit everything is frozen, so that the final collections are
    short (memory is still freed by reference counting, and nothing is left unclosed: results
    are written by context managers). Tests call the app through typer's CliRunner, which
    does not come here: their collector is untouched."""

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        global _AS_PROGRAM
        _AS_PROGRAM = True
        gc.disable()
        try:
            return super().__call__(*args, **kwargs)
        finally:
            gc.freeze()


_AS_PROGRAM = False


def _started() -> None:
    """The command has imported what it needs: collect garbage from now on, never through
    what start-up created (see :class:`_Program`)."""
    if _AS_PROGRAM and not gc.isenabled():
        gc.freeze()
        gc.enable()


app = _Program(
    name="mfcbench",
    help="Generic multirotor models and model-free control benchmarks (Bouzid et al., ICUAS 2018).",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
console = Console()


class ExecutorChoice(str, Enum):
    auto = "auto"
    serial = "serial"
    threads = "threads"
    process = "process"
    dask = "dask"


# the options of the commands that simulate (run, tune)
ExecutorOption = Annotated[
    ExecutorChoice,
    typer.Option(
        help="Where batches run (auto: threads in this process, or local processes when "
        "they pay off; docs/architecture.md)."
    ),
]
WorkersOption = Annotated[
    int | None, typer.Option(min=1, help="Threads or worker processes (default: CPU count).")
]
AddressOption = Annotated[
    str | None, typer.Option(help="Dask scheduler address (default: a LocalCluster).")
]


class ReportFormat(str, Enum):
    html = "html"
    pdf = "pdf"


class TableFormatChoice(str, Enum):
    md = "md"
    csv = "csv"
    json = "json"


class CompareFormat(str, Enum):
    md = "md"
    json = "json"


def fail(message: str, code: int = 2) -> typer.Exit:
    """Print a one-line error and return the Exit to raise (no traceback)."""
    typer.echo(f"error: {message}", err=True)
    return typer.Exit(code)


@app.callback(invoke_without_command=True)
def main(
    ctx: typer.Context,
    version: Annotated[bool, typer.Option("--version", help="Print the version and exit.")] = False,
) -> None:
    if ctx.invoked_subcommand != "run":
        _started()  # `run` starts collecting once its scenario is loaded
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


@app.command()
def validate(
    scenario: Annotated[Path, typer.Argument(help="Scenario YAML file.")],
    allow_large: Annotated[
        bool, typer.Option("--allow-large", help="Accept a scenario beyond the size limits.")
    ] = False,
) -> None:
    """Check a scenario file and print a one-screen summary (exit 2 on any error)."""
    from .scenario import ScenarioError, check_budget, load_scenario, scenario_summary

    try:
        scn = load_scenario(scenario)
        size = check_budget(scn, str(scenario), allow_large=allow_large)
    except ScenarioError as exc:
        raise fail(str(exc)) from None
    _compile_plugins(scenario, scn)
    typer.echo(scenario_summary(scn))
    typer.echo(f"size: {size.describe()}")


@app.command("warm-up")
def warm_up(
    scenario: Annotated[
        Path | None,
        typer.Argument(help="Scenario YAML file (default: an X4 with ideal sensing and an EKF)."),
    ] = None,
) -> None:
    """Compile the closed-loop kernels that the scenario's runs need, once per machine (numba
    caches them; later runs and their workers load them): for cluster nodes and CI images."""
    from .run.warm import WarmedUp, warm_up_scenario
    from .scenario import ScenarioError, load_scenario

    scn = None
    if scenario is not None:
        try:
            scn = load_scenario(scenario)
        except ScenarioError as exc:
            raise fail(str(exc)) from None
        _compile_plugins(scenario, scn)

    def said(w: WarmedUp) -> None:
        how = "loaded from the cache" if w.cached else "compiled"
        typer.echo(f"{how} in {w.seconds:.1f} s: {'; '.join(w.kernels)}")

    done = warm_up_scenario(scn, progress=said)
    typer.echo(f"{len(done)} warm-up(s), {sum(w.seconds for w in done):.1f} s")


def _compile_plugins(path: Path, scn: Any) -> None:
    """Compile the scenario's plug-in controllers (exit 2 naming the first that fails)."""
    from .control.registry import PluginError, compile_plugin
    from .scenario.models import PluginController

    for i, c in enumerate(scn.controllers):
        if isinstance(c, PluginController):
            try:
                compile_plugin(c.entry)
            except PluginError as exc:
                raise fail(f"{path}: controllers[{i}] ({c.name}): {exc}") from None


@app.command()
def controllers(
    show: Annotated[
        str | None, typer.Option(help="Print this plug-in's parameters (name or entry).")
    ] = None,
) -> None:
    """List the built-in control laws and the installed controller plug-ins."""
    from importlib.metadata import PackageNotFoundError, version

    from .control.registry import (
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


@app.command()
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
    from .scenario import scenario_json_schema

    typer.echo(json.dumps(scenario_json_schema(plugins=plugins), indent=2, sort_keys=True))


@app.command()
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

    from .run import RunError, ranked_table, run_scenario
    from .run.runner import default_out_dir, ranked_rows
    from .scenario import ScenarioError, check_budget, load_scenario_sources

    if address is not None and executor is not ExecutorChoice.dask:
        raise fail("--address: only with --executor dask")
    try:
        loaded = load_scenario_sources(scenario)  # errors before any output, progress bar too
        scn = loaded[0]
        check_budget(scn, str(scenario), samples, allow_large=allow_large)
    except ScenarioError as exc:
        raise fail(str(exc)) from None
    _compile_plugins(scenario, scn)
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
            _started()  # the kernels are loaded (numba's start-up objects are frozen too)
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
        _started()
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
    from .sim.warmup import COMPILING_MESSAGE, kernels_cached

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


def _resolve_run_dir(run_dir: Path | None) -> Path:
    from .run import DEFAULT_RESULTS_ROOT, latest_run
    from .run.results import ResultsError, RunDir

    if run_dir is None:
        found = latest_run()
        if found is None:
            raise fail(
                f"no complete run under {DEFAULT_RESULTS_ROOT}/ (run `mfcbench run` first "
                "or give RUN_DIR)"
            )
        return found
    if not run_dir.is_dir():
        raise fail(f"{run_dir}: no such results folder")
    if not RunDir(run_dir).complete():
        raise fail(f"{run_dir}: not a complete results folder (no manifest.json/metrics.csv[.gz])")
    try:
        RunDir(run_dir).manifest  # noqa: B018 - read to check
    except ResultsError as exc:
        raise fail(str(exc)) from None
    return run_dir


@app.command()
def report(
    run_dir: Annotated[
        Path | None, typer.Argument(help="Results folder (default: the latest run).")
    ] = None,
    fmt: Annotated[ReportFormat, typer.Option("--format", help="Report format.")] = (
        ReportFormat.html
    ),
    output: Annotated[Path | None, typer.Option("-o", "--output", help="Report file.")] = None,
) -> None:
    """Write a self-contained HTML or a multi-page PDF comparison report."""
    from .report import write_html, write_pdf
    from .run.results import ResultsError, RunDir

    path = _resolve_run_dir(run_dir)
    target = output or path / f"report.{fmt.value}"
    if target.is_dir():
        raise fail(f"-o {target}: is a folder; give a file name (e.g. {target / 'report.html'})")
    try:
        (write_html if fmt is ReportFormat.html else write_pdf)(RunDir(path), target)
    except ResultsError as exc:
        raise fail(str(exc)) from None
    except OSError as exc:
        raise fail(f"{target}: cannot write the report ({exc.strerror or exc})") from None
    typer.echo(str(target))


@app.command()
def table(
    run_dir: Annotated[Path, typer.Argument(help="Results folder.")],
    fmt: Annotated[TableFormatChoice, typer.Option("--format", help="Table format.")] = (
        TableFormatChoice.md
    ),
    metrics: Annotated[
        list[str] | None,
        typer.Option(
            "--metrics",
            help="channel.metric, repeated or comma-separated: "
            "--metrics pos3d.ise --metrics run.energy_j, or --metrics pos3d.ise,run.energy_j",
        ),
    ] = None,
    against: Annotated[
        str | None,
        typer.Option(
            "--against",
            help="Reference controller: paired statistics over the samples (median ratio, "
            "bootstrap 95 % CI, win rate, Wilcoxon p) instead of means.",
        ),
    ] = None,
    boot_seed: Annotated[
        int, typer.Option("--boot-seed", min=0, help="Seed of the bootstrap (with --against).")
    ] = 0,
) -> None:
    """A wide table: one row per case and controller, one column per metric.

    With --against REF: one row per case and controller other than REF, per metric the median
    of the per-sample ratios to REF (sqrt-ratio for ISE and effort, difference for saturation),
    its bootstrap 95 % CI, the win rate and the Wilcoxon signed-rank p-value (docs/metrics.md).
    """
    from .report import UnknownMetricError, format_table, wide_table
    from .report.stats import paired_table, paired_wide
    from .run.results import ResultsError, RunDir

    path = _resolve_run_dir(run_dir)
    names = [n.strip() for m in metrics or [] for n in m.split(",") if n.strip()]
    try:
        if against is None:
            frame = wide_table(RunDir(path), names or None)
        else:
            frame = paired_wide(paired_table(RunDir(path), against, names or None, seed=boot_seed))
    except UnknownMetricError as exc:
        raise fail(f"--metrics: {exc}") from None
    except ResultsError as exc:
        raise fail(str(exc)) from None
    except (KeyError, ValueError) as exc:
        msg = str(exc.args[0])
        where = {"unknown reference": "--against", "unknown metric": "--metrics"}
        option = next((o for k, o in where.items() if msg.startswith(k)), str(path))
        raise fail(f"{option}: {msg}") from None
    typer.echo(format_table(frame, fmt.value))


@app.command()
def findings(
    run_dir: Annotated[
        Path | None, typer.Argument(help="Results folder (default: the latest run).")
    ] = None,
    metric: Annotated[
        str | None,
        typer.Option(help="Ranking metric (default pos3d.rmse_ss if present, else pos3d.rmse)."),
    ] = None,
    against: Annotated[
        str | None,
        typer.Option("--against", help="Reference of the cost comparisons (default: the first)."),
    ] = None,
    output: Annotated[Path | None, typer.Option("-o", "--output", help="Markdown file.")] = None,
    boot_seed: Annotated[int, typer.Option("--boot-seed", min=0, help="Bootstrap seed.")] = 0,
) -> None:
    """The facts of a run in markdown, each sentence with its numbers: ranking per case with
    intervals, order changes between cases, divergences, saturation, energy and chattering."""
    from .report.findings import findings_markdown
    from .run.results import ResultsError, RunDir, atomic_write

    path = _resolve_run_dir(run_dir)
    try:
        text = findings_markdown(RunDir(path), metric=metric, reference=against, seed=boot_seed)
    except ResultsError as exc:
        raise fail(str(exc)) from None
    except KeyError as exc:
        msg = str(exc.args[0])
        raise fail(f"{'--against' if 'reference' in msg else '--metric'}: {msg}") from None
    if output is None:
        typer.echo(text)
    else:
        with atomic_write(output) as fh:
            fh.write(text + "\n")
        typer.echo(str(output))


@app.command()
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
    from .run.executors import ExecutorError
    from .scenario import ScenarioError
    from .tune import TuneError, tune_scenario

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


@app.command()
def compare(
    baseline: Annotated[Path, typer.Argument(help="Baseline results folder.")],
    candidate: Annotated[Path, typer.Argument(help="Candidate results folder.")],
    rtol: Annotated[float, typer.Option(min=0.0, help="Relative tolerance.")] = 0.05,
    atol: Annotated[float, typer.Option(min=0.0, help="Absolute tolerance.")] = 1e-12,
    scale_tol: Annotated[
        float,
        typer.Option(
            min=0.0,
            help="Absolute tolerance of each metric as a fraction of its largest |value| in the "
            "baseline (its scale across cases and controllers).",
        ),
    ] = 1e-3,
    fmt: Annotated[CompareFormat, typer.Option("--format", help="Output format.")] = (
        CompareFormat.md
    ),
) -> None:
    """Compare two results folders metric by metric: exit 0 (no regression), 1 (worse), 2."""
    from .report import CompareError, compare_runs, format_comparison
    from .run.results import RunDir

    try:
        result = compare_runs(
            RunDir(baseline), RunDir(candidate), rtol=rtol, atol=atol, scale_tol=scale_tol
        )
    except CompareError as exc:
        raise fail(str(exc)) from None
    typer.echo(format_comparison(result, fmt.value))
    raise typer.Exit(result.exit_code)


@app.command()
def baseline(
    run_dir: Annotated[Path, typer.Argument(help="Results folder to accept as the baseline.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Baseline folder to write.")],
) -> None:
    """Write a results folder's baseline for `mfcbench compare`: its manifest and the mean
    metrics over its samples (metrics.csv.gz)."""
    from .report import CompareError, write_baseline
    from .run.results import RunDir

    try:
        typer.echo(write_baseline(RunDir(run_dir), out))
    except CompareError as exc:
        raise fail(str(exc)) from None


if __name__ == "__main__":
    app()
