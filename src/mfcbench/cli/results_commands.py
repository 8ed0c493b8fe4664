"""The commands that read a results folder: ``report`` (HTML or PDF), ``table`` (wide or paired
against a reference), ``findings`` (the facts in markdown), ``compare`` (regression check
against a baseline) and ``baseline`` (write one), with the check of the folder they share."""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated

import typer

from .terminal import fail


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


def resolve_run_dir(run_dir: Path | None) -> Path:
    """The results folder a command reads: the given one if it is complete and its manifest
    readable, else the latest complete run (exit 2 with the reason otherwise)."""
    from ..run import DEFAULT_RESULTS_ROOT, latest_run
    from ..run.results import ResultsError, RunDir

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
    from ..report import write_html, write_pdf
    from ..run.results import ResultsError, RunDir

    path = resolve_run_dir(run_dir)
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
    from ..report import UnknownMetricError, format_table, wide_table
    from ..report.stats import paired_table, paired_wide
    from ..run.results import ResultsError, RunDir

    path = resolve_run_dir(run_dir)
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
    from ..report.findings import findings_markdown
    from ..run.results import ResultsError, RunDir, atomic_write

    path = resolve_run_dir(run_dir)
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
    from ..report import CompareError, compare_runs, format_comparison
    from ..run.results import RunDir

    try:
        result = compare_runs(
            RunDir(baseline), RunDir(candidate), rtol=rtol, atol=atol, scale_tol=scale_tol
        )
    except CompareError as exc:
        raise fail(str(exc)) from None
    typer.echo(format_comparison(result, fmt.value))
    raise typer.Exit(result.exit_code)


def baseline(
    run_dir: Annotated[Path, typer.Argument(help="Results folder to accept as the baseline.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Baseline folder to write.")],
) -> None:
    """Write a results folder's baseline for `mfcbench compare`: its manifest and the mean
    metrics over its samples (metrics.csv.gz)."""
    from ..report import CompareError, write_baseline
    from ..run.results import RunDir

    try:
        typer.echo(write_baseline(RunDir(run_dir), out))
    except CompareError as exc:
        raise fail(str(exc)) from None
