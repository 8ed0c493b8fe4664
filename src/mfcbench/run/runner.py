"""`mfcbench run`: one scenario file in, one complete results folder out.

The work is split into batches of runs (controller variants x cases x samples), executed by any
executor (:mod:`mfcbench.run.executors`). As each batch finishes its per-run metrics and
histories are written atomically under ``parts/`` and ``histories/``; ``metrics.csv`` and
``manifest.json`` are written last, so a folder with a manifest is complete. ``resume=True``
skips the runs already in ``parts/`` (after checking that the scenario, seed and sample count
are the same; damaged parts are recomputed). One run at a time writes a folder
(:mod:`mfcbench.run.lock`).

The folder's preparation and resume checks are :mod:`mfcbench.run.output_folder`, its manifest
:mod:`mfcbench.run.manifest`; this module plans the batches, writes each run's part as it comes
back and assembles metrics.csv.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from ..metrics import M_DIVERGED, M_DIVERGED_AT, NM, tidy_rows
from ..sim.run_spec import history_columns
from .executors import (
    BatchOutput,
    ExecutorError,
    ExecutorName,
    batch_layout,
    choose_executor,
    remember_scenario,
    run_batches,
)
from .locations import default_out_dir
from .lock import FolderLock, FolderLocked
from .manifest import build_manifest
from .outcome import RunError, RunSummary
from .output_folder import STATE_FILE, make_folder, prepare_folder, tidy_after_failure
from .results import (
    RunDir,
    check_part,
    metrics_csv_lines,
    read_json_file,
    write_history,
    write_json,
    write_metrics_lines,
)

#: Pause after each finished batch (seconds): lets the kill-and-resume test stop a run midway.
THROTTLE_S = float(os.environ.get("MFCBENCH_BATCH_DELAY_S", "0") or 0)

__all__ = ["run_scenario"]


def _compile_plugins(path: Path, scenario: Any) -> None:
    """Compile every plug-in controller here first: one clear error before any output."""
    from ..control.registry import PluginError, compile_plugin

    for i, c in enumerate(scenario.controllers):
        if getattr(c, "entry", None) is not None:
            try:
                compile_plugin(c.entry)
            except PluginError as exc:
                raise RunError(f"{path}: controllers[{i}] ({c.name}): {exc}") from None


def _compile_here(scenario: Any) -> None:
    """On a machine whose kernel cache lacks some of the kernels the scenario's runs call
    (every case's variant: a case with realistic sensors and an EKF flies other kernels than
    one with ideal sensing), compile them once here before local worker processes start:
    otherwise each of them compiles the missing ones, at the same time."""
    from .warm import warm_up_scenario

    warm_up_scenario(scenario, missing_only=True)


def run_scenario(
    path: str | Path,
    *,
    out: str | Path | None = None,
    samples: int | None = None,
    seed: int | None = None,
    executor: ExecutorName = "auto",
    workers: int | None = None,
    address: str | None = None,
    resume: bool = False,
    batch_size: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    allow_large: bool = False,
    preloaded: tuple[Any, list[tuple[str, str]]] | None = None,
) -> RunSummary:
    """Simulate every run of a scenario file and write its results folder.

    Raises ScenarioError (the file), RunError (the folder, the executor) before anything is
    written where possible; a scenario beyond :mod:`mfcbench.scenario.budget` is refused unless
    ``allow_large``. ``preloaded``: what ``load_scenario_sources(path)`` returned, when the
    caller has just read the file (the CLI, to report errors before any output)."""
    from ..scenario import (
        check_budget,
        flat_text,
        load_scenario_sources,
        parsed_hash,
        plan_tasks,
        sources_hash,
    )

    t_start = time.perf_counter()
    path = Path(path)
    # raises ScenarioError with file:line:col; sources: the file and any base it extends
    scenario, sources = preloaded if preloaded is not None else load_scenario_sources(path)
    if samples is not None and samples < 1:
        raise RunError(f"--samples: must be >= 1 (got {samples})")
    if seed is not None and seed < 0:
        raise RunError(f"--seed: must be >= 0 (got {seed})")
    check_budget(scenario, str(path), samples, allow_large=allow_large)  # before any allocation
    try:
        batch_layout()
    except ValueError as exc:
        raise RunError(str(exc)) from None
    _compile_plugins(path, scenario)
    text = sources[0][1]
    digest = sources_hash(sources)
    parsed = parsed_hash(scenario)
    worker_text = flat_text(sources)  # self-contained: remote workers need no other file
    tasks = plan_tasks(scenario, samples=samples, seed=seed)
    n_samples = max(t.sample for t in tasks) + 1 if tasks else 0
    used_seed = scenario.seed if seed is None else seed

    out_dir = default_out_dir(scenario.name) if out is None else Path(out)
    state = {"scenario_sha256": parsed, "samples": n_samples, "seed": used_seed}
    made_dir = make_folder(out_dir)
    lock = FolderLock(out_dir)
    try:
        lock.acquire()
    except FolderLocked as exc:
        raise RunError(str(exc)) from None
    except OSError as exc:
        raise RunError(f"{out_dir}: cannot write in the folder ({exc.strerror or exc})") from None
    made: list[Path] = []  # what this call created in a folder it did not create
    try:
        prior = prepare_folder(out_dir, resume, state, digest, parsed, tasks, scenario, made)
        if isinstance(prior, RunSummary):
            lock.release()
            return prior
        summary = _simulate_and_assemble(
            repaired=prior[1],
            scenario=scenario,
            path=path,
            out_dir=out_dir,
            tasks=tasks,
            done=prior[0],
            text=text,
            sources=sources,
            digest=digest,
            parsed=parsed,
            worker_text=worker_text,
            n_samples=n_samples,
            used_seed=used_seed,
            executor=executor,
            workers=workers,
            address=address,
            batch_size=batch_size,
            progress=progress,
            t_start=t_start,
        )
    except BaseException:
        tidy_after_failure(out_dir, made_dir, made)
        lock.release()
        raise
    lock.release()
    return summary


class _Tidy(NamedTuple):
    """A run's part (as written or read), its metric vector (None: damaged) and its rows of
    metrics.csv, as tuples and as the file's lines."""

    part: Any
    metrics: NDArray[np.float64] | None
    rows: list[tuple[str, str, int, str, str, float]]
    lines: str


def _tidy(t: Any, part: Any) -> _Tidy:
    values = check_part(part, NM)
    if values is None:
        return _Tidy(part, None, [], "")
    m = np.array(values)
    rows = [(t.case, t.controller, t.sample, ch, name, v) for ch, name, v in tidy_rows(m)]
    return _Tidy(part, m, rows, metrics_csv_lines(rows))


#: Most runs in one batch (bounds a batch's memory and the work lost to a killed worker).
MAX_BATCH_RUNS = 32


def _batch_size(n_runs: int, n_workers: int) -> int:
    """Runs per batch: two batches per worker for a small study (the second evens out runs that
    stop early), else the fewest rounds of batches of at most MAX_BATCH_RUNS with the same
    number of batches for every worker (600 runs on 2 workers: 20 batches of 30, not 19 of
    32 of which the last runs alone on one worker while the other is idle)."""
    per_worker = max(2, math.ceil(n_runs / (max(1, n_workers) * MAX_BATCH_RUNS)))
    return max(1, math.ceil(n_runs / (max(1, n_workers) * per_worker)))


def _simulate_and_assemble(
    *,
    scenario: Any,
    path: Path,
    out_dir: Path,
    tasks: list[Any],
    done: set[str],
    text: str,
    sources: list[tuple[str, str]],
    digest: str,
    parsed: str,
    worker_text: str,
    n_samples: int,
    used_seed: int,
    executor: ExecutorName,
    workers: int | None,
    address: str | None,
    batch_size: int | None,
    progress: Callable[[int, int], None] | None,
    t_start: float,
    repaired: int,
) -> RunSummary:
    done_ids = done
    todo = [t for t in tasks if t.run_id not in done_ids]
    if executor == "auto":
        executor = choose_executor(len(todo), workers, scenario.simulation.n_steps * len(todo))
    # batches: same airframe size and case together (equal padding), bounded size
    n_workers = 1 if executor == "serial" else (workers or os.cpu_count() or 1)
    size = batch_size or _batch_size(len(todo), n_workers)
    groups: dict[str, list[Any]] = {}
    for t in todo:
        groups.setdefault(t.case, []).append(t)
    jobs: list[tuple[int, list[Any], list[bool]]] = []
    for group in groups.values():
        for i in range(0, len(group), size):
            chunk = group[i : i + size]
            keep = [scenario.output.keeps_history(t.case, t.sample) for t in chunk]
            jobs.append((len(jobs), chunk, keep))

    simulate_s = 0.0
    finished = len(done_ids)
    if progress:
        progress(finished, len(tasks))
    if todo and (executor == "process" or (executor == "dask" and address is None)):
        _compile_here(scenario)

    fresh: dict[str, _Tidy] = {}  # the parts this call wrote, as written, and their rows
    by_id = {t.run_id: t for t in todo}

    def on_result(outp: BatchOutput) -> None:
        nonlocal simulate_s, finished
        simulate_s += outp.seconds
        failures = outp.failures or [None] * len(outp.run_ids)
        for run_id, m, hist, why in zip(
            outp.run_ids, outp.metrics, outp.histories, failures, strict=True
        ):
            part: dict[str, Any] = {"metrics": m}
            if why is not None:
                part["failure"] = why
            # the rows and lines of metrics.csv now, while the other batches fly
            fresh[run_id] = _tidy(by_id[run_id], part)
            try:
                if hist is not None:
                    n_rot = hist.shape[1] - len(history_columns(0))
                    cols = history_columns(n_rot)
                    hist_path = out_dir / "histories" / f"{run_id}.npz"
                    write_history(hist_path, cols, hist, durable=False)
                write_json(out_dir / "parts" / f"{run_id}.json", part, durable=False)
            except OSError as exc:
                raise RunError(f"{out_dir}: cannot write results ({exc.strerror or exc})") from None
            finished += 1
        if progress:
            progress(finished, len(tasks))
        if THROTTLE_S:
            time.sleep(THROTTLE_S)

    if executor in ("serial", "threads"):
        remember_scenario(worker_text, path.name, scenario)  # parsed already: not again
    try:
        run_batches(
            worker_text,
            path.name,
            jobs,
            executor=executor,
            workers=workers,
            address=address,
            on_result=on_result,
        )
    except ExecutorError as exc:
        raise RunError(str(exc)) from None

    # ---- assemble metrics.csv and the manifest --------------------------------------------------
    rows = []
    lines = []
    runs = []
    for t in tasks:
        part_path = out_dir / "parts" / f"{t.run_id}.json"
        # parts of earlier calls (resume) are read back; this call's are still in memory
        tidy = fresh[t.run_id] if t.run_id in fresh else _tidy(t, read_json_file(part_path))
        if tidy.metrics is None:
            raise RunError(f"{part_path}: damaged while the run was going on (run --resume again)")
        m = tidy.metrics
        data = tidy.part
        failure = data.get("failure") if isinstance(data, dict) else None
        rows += tidy.rows
        lines.append(tidy.lines)
        runs.append(
            {
                "run_id": t.run_id,
                "case": t.case,
                "controller": t.controller,
                "sample": t.sample,
                "seed": t.seed,
                "diverged": bool(m[M_DIVERGED] > 0.5),
                "diverged_at_s": None if math.isnan(m[M_DIVERGED_AT]) else float(m[M_DIVERGED_AT]),
                "history": (out_dir / "histories" / f"{t.run_id}.npz").exists(),
            }
        )
        if isinstance(failure, str):
            runs[-1]["failure"] = failure
    wall_s = round(time.perf_counter() - t_start, 3)
    manifest = build_manifest(
        scenario=scenario,
        path=path,
        tasks=tasks,
        text=text,
        sources=sources,
        digest=digest,
        parsed=parsed,
        used_seed=used_seed,
        n_samples=n_samples,
        runs=runs,
        executor=executor,
        n_workers=n_workers,
        wall_s=wall_s,
        simulate_s=simulate_s,
        resumed=bool(done_ids),
    )
    try:
        write_metrics_lines(out_dir / "metrics.csv", lines)
        write_json(out_dir / "manifest.json", manifest)
    except OSError as exc:
        raise RunError(f"{out_dir}: cannot write results ({exc.strerror or exc})") from None
    (out_dir / STATE_FILE).unlink(missing_ok=True)
    return RunSummary(
        RunDir(out_dir),
        len(tasks),
        len(todo),
        wall_s,
        simulate_s,
        repaired,
        rows=rows,
        cases=manifest["cases"],
    )
