"""The output folder of a run: made if needed, checked against this run before anything is
simulated (an empty folder is started; a folder of an interrupted run of the same scenario,
seed and sample count is resumed, its sound parts kept and damaged ones deleted to be
recomputed; a complete folder of this very run is returned as it is), and left as it was
found when the run fails before any result."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

from ..metrics import NM
from .lock import LOCK_NAME
from .outcome import RunError, RunSummary
from .results import (
    ResultsError,
    RunDir,
    check_manifest,
    check_part,
    history_ok,
    read_json_file,
    write_json,
)

STATE_FILE = "run-state.json"


def make_folder(out_dir: Path) -> bool:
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


def tidy_after_failure(out_dir: Path, made_dir: bool, made: list[Path]) -> None:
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
    """The run state of an interrupted run (scenario hash, samples, seed); RunError if not."""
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


def prepare_folder(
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
