"""`mfcbench run`: one scenario file in, one complete results folder out.

The work is split into batches of runs (controller variants x cases x samples), executed by any
executor (:mod:`mfcbench.run.executors`). As each batch finishes its per-run metrics and
histories are written atomically under ``parts/`` and ``histories/``; ``metrics.csv`` and
``manifest.json`` are written last, so a folder with a manifest is complete. ``resume=True``
skips the runs already in ``parts/`` (after checking that the scenario, seed and sample count
are the same; damaged parts are recomputed). One run at a time writes a folder
(:mod:`mfcbench.run.lock`).
"""

from __future__ import annotations

import datetime as _dt
import math
import os
import platform
import re
import shutil
import socket
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from .. import __version__
from ..metrics import M_DIVERGED, M_DIVERGED_AT, NM, tidy_rows
from ..sim.batch import history_columns
from .executors import (
    BatchOutput,
    ExecutorError,
    ExecutorName,
    batch_layout,
    choose_executor,
    remember_scenario,
    run_batches,
)
from .lock import LOCK_NAME, FolderLock, FolderLocked
from .results import (
    SCHEMA_VERSION,
    ResultsError,
    RunDir,
    check_manifest,
    check_part,
    history_ok,
    metrics_csv_lines,
    read_json_file,
    write_history,
    write_json,
    write_metrics_lines,
)

if TYPE_CHECKING:
    import pandas as pd

DEFAULT_RESULTS_ROOT = Path("results")
STATE_FILE = "run-state.json"
#: Pause after each finished batch (seconds): lets the kill-and-resume test stop a run midway.
THROTTLE_S = float(os.environ.get("MFCBENCH_BATCH_DELAY_S", "0") or 0)

__all__ = ["DEFAULT_RESULTS_ROOT", "RunError", "RunSummary", "latest_run", "run_scenario"]


class RunError(RuntimeError):
    """A run that cannot start (output folder in the way, resume of another scenario...)."""


@dataclass
class RunSummary:
    run_dir: RunDir
    n_runs: int
    n_simulated: int
    wall_s: float
    simulate_s: float
    n_repaired: int = 0
    #: the rows of metrics.csv when this call wrote it (for :func:`ranked_rows`), else empty
    rows: list[tuple[str, str, int, str, str, float]] = field(default_factory=list)
    cases: list[str] = field(default_factory=list)


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "-", text).strip("-").lower()[:40] or "run"


def default_out_dir(name: str, root: Path = DEFAULT_RESULTS_ROOT) -> Path:
    """A new time-stamped results folder name under ``root``: <YYYYmmdd-HHMMSS>-<name>."""
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    out_dir = root / f"{stamp}-{_slug(name)}"
    k = 1
    while out_dir.exists():
        out_dir = root / f"{stamp}-{_slug(name)}-{k}"
        k += 1
    return out_dir


def _created(folder: Path) -> tuple[float, str] | None:
    """(creation time, name) of a complete results folder from its manifest, None otherwise."""
    if not (folder / "metrics.csv").is_file():
        return None
    try:
        man = check_manifest(read_json_file(folder / "manifest.json"), folder / "manifest.json")
        stamp = _dt.datetime.fromisoformat(str(man["created_utc"])).timestamp()
    except (ResultsError, KeyError, ValueError, OverflowError):
        return None
    return stamp, folder.name


def latest_run(root: Path = DEFAULT_RESULTS_ROOT) -> Path | None:
    """The most recently created complete results folder under ``root`` (by the manifest's
    ``created_utc``, not by name: ``--out`` folders may be named anything)."""
    if not root.is_dir():
        return None
    found = []
    for p in root.iterdir():
        if p.is_dir():
            key = _created(p)
            if key is not None:
                found.append((key, p))
    return max(found)[1] if found else None


def _packages() -> dict[str, str]:
    out = {"python": sys.version.split()[0]}
    for name in ("numpy", "numba", "scipy", "pandas", "pydantic", "matplotlib", "distributed"):
        try:
            out[name] = _version(name)
        except metadata.PackageNotFoundError:
            pass
    return out


def _version(name: str) -> str:
    """``metadata.version(name)`` read from the Version line of the metadata's header, without
    parsing all of it as e-mail (numpy's and scipy's carry their licences): 20 -> 7 ms for
    the manifest's packages."""
    dist = metadata.distribution(name)
    for line in (dist.read_text("METADATA") or "").splitlines():
        if line.startswith("Version:"):
            return line[len("Version:") :].strip()
        if not line:  # end of the header
            break
    return dist.version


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


def _controller_info(c: Any) -> dict[str, Any]:
    """Name, kind and period of a controller; a plug-in also gives its entry and the version
    of the distribution that provides it."""
    info: dict[str, Any] = {"name": c.name, "kind": c.kind, "dt_s": c.dt_s}
    entry = getattr(c, "entry", None)
    if entry is not None:
        from ..control.registry import plugin_distribution

        info["entry"] = entry
        dist = plugin_distribution(entry)
        if dist is not None:
            info["package"] = dist
    return info


def _case_info(scenario: Any, tasks: list[Any]) -> dict[str, Any]:
    """Airframe geometry, plant and disturbance summary of each case (for reports)."""
    from ..scenario import build_spec, describe_disturbances

    info: dict[str, Any] = {}
    for t in tasks:
        if t.case in info:
            continue
        spec = build_spec(scenario, t)
        af = spec.plant.airframe
        info[t.case] = {
            "airframe": af.name,
            "rotors": [[*r.position_m, r.spin] for r in af.rotors],
            "mass_kg": af.mass_kg,
            "model": spec.plant.model,
            "effects": spec.plant.effects.enabled() if spec.plant.model == "full" else [],
            "fault_time_s": spec.fault_time_s if math.isfinite(spec.fault_time_s) else None,
            "dt_s": spec.dt_s,
            "duration_s": spec.duration_s,
            "disturbances": describe_disturbances(scenario.case(t.case_index).disturbances),
            "limits": _limits(af),
            "history_period_s": spec.dt_s * scenario.simulation.history_stride,
        }
    return info


def _limits(af: Any) -> dict[str, Any]:
    """Saturation limits for the report's plots: rotor speeds [rad/s] and, per input of eq.
    (18), the range u = Theta Omega^2 can reach on that axis alone (every rotor at its speed
    limit on the side that helps): u_z [N], u_phi, u_theta, u_psi [N m]."""
    from ..airframe.allocation import mixer_matrix

    theta = mixer_matrix(af, np.ones(af.n_rotors))
    lo2, hi2 = af.omega_min_rad_s**2, af.omega_max_rad_s**2
    reach = np.stack([theta * lo2, theta * hi2])
    u_lo, u_hi = reach.min(axis=0).sum(axis=1), reach.max(axis=0).sum(axis=1)
    return {
        "omega_min_rad_s": af.omega_min_rad_s,
        "omega_max_rad_s": af.omega_max_rad_s,
        "u_min": [float(v) for v in u_lo],
        "u_max": [float(v) for v in u_hi],
    }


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
    made_dir = _make_folder(out_dir)
    lock = FolderLock(out_dir)
    try:
        lock.acquire()
    except FolderLocked as exc:
        raise RunError(str(exc)) from None
    except OSError as exc:
        raise RunError(f"{out_dir}: cannot write in the folder ({exc.strerror or exc})") from None
    made: list[Path] = []  # what this call created in a folder it did not create
    try:
        prior = _prepare(out_dir, resume, state, digest, parsed, tasks, scenario, made)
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
        _tidy_after_failure(out_dir, made_dir, made)
        lock.release()
        raise
    lock.release()
    return summary


def _make_folder(out_dir: Path) -> bool:
    """Create ``out_dir`` if needed (True when this call made it); RunError when impossible."""
    if out_dir.exists() or out_dir.is_symlink():
        if not out_dir.is_dir():
            raise RunError(f"{out_dir}: --out is a file, not a folder")
        return False
    try:
        out_dir.mkdir(parents=True)
    except OSError as exc:
        raise RunError(
            f"{out_dir}: cannot create the results folder ({exc.strerror or exc})"
        ) from None
    return True


def _tidy_after_failure(out_dir: Path, made_dir: bool, made: list[Path]) -> None:
    """A run that failed before any result: leave the place as it was (a folder this run made
    is removed, a user's empty folder is kept and emptied of what this run wrote)."""
    parts = out_dir / "parts"
    if parts.is_dir() and any(parts.glob("*.json")):
        return  # finished runs are kept for --resume
    if made_dir:
        shutil.rmtree(out_dir, ignore_errors=True)
        return
    for p in reversed(made):
        try:
            if p.is_dir():
                shutil.rmtree(p, ignore_errors=True)
            else:
                p.unlink(missing_ok=True)
        except OSError:
            pass


def _read_state(path: Path) -> dict[str, Any]:
    try:
        data = read_json_file(path)
    except ResultsError as exc:
        raise RunError(f"{exc}; not a run state of mfcbench, cannot resume") from None
    keys = {"scenario_sha256": str, "samples": int, "seed": int}
    if not isinstance(data, dict) or any(not isinstance(data.get(k), t) for k, t in keys.items()):
        raise RunError(
            f"{path}: not a run state of mfcbench (needs {', '.join(keys)}); cannot resume"
        )
    return data


def _remove_temporaries(out_dir: Path) -> None:
    """Half-written ``.*.tmp`` files of a run killed in the middle of a write."""
    for sub in (out_dir, out_dir / "parts", out_dir / "histories"):
        for tmp in sub.glob(".*.tmp"):
            tmp.unlink(missing_ok=True)


def _valid_parts(out_dir: Path, tasks: list[Any], scenario: Any) -> tuple[set[str], int]:
    """Run ids whose part (and kept history) is sound; damaged ones are deleted to be
    recomputed. Returns (sound ids, number deleted)."""
    wanted = {t.run_id: t for t in tasks}
    done: set[str] = set()
    bad = 0
    for part in sorted((out_dir / "parts").glob("*.json")):
        t = wanted.get(part.stem)
        if t is None:
            continue  # not a run of this plan: left alone, never read
        try:
            ok = check_part(read_json_file(part), NM) is not None
        except ResultsError:
            ok = False
        hist = out_dir / "histories" / f"{t.run_id}.npz"
        if ok and scenario.output.keeps_history(t.case, t.sample):
            ok = history_ok(hist)
        if ok:
            done.add(t.run_id)
        else:
            bad += 1
            part.unlink(missing_ok=True)
            hist.unlink(missing_ok=True)
    return done, bad


def _prepare(
    out_dir: Path,
    resume: bool,
    state: dict[str, Any],
    digest: str,
    parsed: str,
    tasks: list[Any],
    scenario: Any,
    made: list[Path],
) -> tuple[set[str], int] | RunSummary:
    """Check the folder against this run: (the ids already done, the number of damaged parts
    deleted to be recomputed), or the summary of a complete folder of this very run."""
    entries = [p for p in out_dir.iterdir() if p.name != LOCK_NAME]
    if not entries:
        made.extend(out_dir / n for n in (STATE_FILE, "parts", "histories"))
        try:
            write_json(out_dir / STATE_FILE, state)
        except OSError as exc:
            raise RunError(
                f"{out_dir}: cannot write in the folder ({exc.strerror or exc})"
            ) from None
        return set(), 0
    if not resume:
        raise RunError(
            f"{out_dir}: output folder exists and is not empty (use --resume or another --out)"
        )
    state_path = out_dir / STATE_FILE
    manifest_path = out_dir / "manifest.json"
    if not state_path.exists() and manifest_path.exists():
        try:
            old = check_manifest(read_json_file(manifest_path), manifest_path)
        except ResultsError as exc:
            raise RunError(f"{exc}; cannot resume") from None
        old_hash = old["scenario"].get("parsed_sha256")
        if (old_hash or old["scenario"]["sha256"]) != (parsed if old_hash else digest):
            raise RunError(f"{out_dir}: holds results of another scenario (hash differs)")
        asked = (state["seed"], state["samples"])
        if (old.get("seed"), old.get("samples")) != asked:
            raise RunError(
                f"{out_dir}: holds a complete run with seed {old.get('seed')} and "
                f"{old.get('samples')} sample(s), not seed {asked[0]} and {asked[1]} sample(s) "
                "(use another --out)"
            )
        try:
            RunDir(out_dir).metrics  # noqa: B018 - read to check
            return RunSummary(RunDir(out_dir), len(tasks), 0, 0.0, 0.0)
        except ResultsError:
            pass  # metrics.csv lost or damaged: assembled again from the parts
        write_json(state_path, state)
    if not state_path.exists():
        raise RunError(f"{out_dir}: not a results folder of mfcbench (no {STATE_FILE})")
    old_state = _read_state(state_path)
    if old_state != state:
        names = {"scenario_sha256": "scenario", "seed": "seed", "samples": "sample count"}
        why = " and ".join(v for k, v in names.items() if old_state[k] != state[k])
        raise RunError(
            f"{out_dir}: was started with another {why} (seed {old_state['seed']}, "
            f"{old_state['samples']} sample(s)); cannot resume"
        )
    _remove_temporaries(out_dir)
    return _valid_parts(out_dir, tasks, scenario)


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
    manifest: dict[str, Any] = {
        "schema_version": SCHEMA_VERSION,
        "mfcbench_version": __version__,
        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "scenario": {
            "name": scenario.name,
            "file": path.name,
            "sha256": digest,
            "parsed_sha256": parsed,
            "text": text,
            "sources": [{"file": n, "text": t} for n, t in sources[1:]],
        },
        "seed": used_seed,
        "samples": n_samples,
        "cases": list(dict.fromkeys(t.case for t in tasks)),
        "controllers": [_controller_info(c) for c in scenario.controllers],
        "case_info": _case_info(scenario, tasks),
        "report": {"reference_controller": scenario.reference_controller()},
        "runs": runs,
        "executor": executor,
        "workers": n_workers,
        "packages": _packages(),
        "host": {
            "hostname": socket.gethostname(),
            "platform": platform.platform(),
            "machine": platform.machine(),
            "cpu_count": os.cpu_count(),
        },
        "timings": {
            "wall_s": wall_s,
            "simulate_s": round(simulate_s, 3),
            "resumed": bool(done_ids),
        },
    }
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


class RankedRow(NamedTuple):
    case: str
    controller: str
    ise: float
    diverged: float
    rank: int


def ranked_rows(
    rows: list[tuple[str, str, int, str, str, float]],
    cases: list[str],
    metric: str = "ise",
    channel: str = "pos3d",
) -> list[RankedRow]:
    """:func:`ranked_table` from the rows of metrics.csv, without pandas (the ``run`` command
    prints it): the mean over samples of the non-NaN values (NaN when all are), the number of
    diverged runs, the rank within the case (1 = best, ties share the lowest, NaN last)."""
    values: dict[tuple[str, str], list[float]] = {}
    diverged: dict[tuple[str, str], float] = {}
    for case, ctrl, _, ch, name, value in rows:
        if ch == channel and name == metric:
            values.setdefault((case, ctrl), []).append(value)
        elif ch == "run" and name == "diverged":
            diverged[case, ctrl] = diverged.get((case, ctrl), 0.0) + value
    means = {}
    for key, vals in values.items():
        ok = [v for v in vals if v == v]
        means[key] = math.fsum(ok) / len(ok) if ok else math.nan
    out = []
    for key, mean in means.items():
        peers = [m for (c, _), m in means.items() if c == key[0] and m == m]
        rank = 1 + (sum(m < mean for m in peers) if mean == mean else len(peers))
        out.append(RankedRow(key[0], key[1], mean, diverged.get(key, 0.0), rank))
    order = {c: i for i, c in enumerate(cases)}
    return sorted(out, key=lambda r: (order[r.case], r.rank))


def ranked_table(run_dir: RunDir, metric: str = "ise", channel: str = "pos3d") -> pd.DataFrame:
    """Mean of one metric per case and controller, ranked within each case (1 = best)."""
    import pandas as pd

    m = run_dir.metrics
    sel = m[(m.metric == metric) & (m.channel == channel)]
    div = m[(m.metric == "diverged") & (m.channel == "run")]
    table = sel.groupby(["case", "controller"], sort=False)["value"].mean().rename(metric)
    diverged = div.groupby(["case", "controller"], sort=False)["value"].sum().rename("diverged")
    out = pd.concat([table, diverged], axis=1).reset_index()
    out["rank"] = out.groupby("case")[metric].rank(method="min", na_option="bottom").astype(int)
    order = {c: i for i, c in enumerate(run_dir.manifest["cases"])}
    out["_case"] = out["case"].map(order)
    out = out.sort_values(["_case", "rank"], kind="stable").drop(columns="_case")
    return out.reset_index(drop=True)
