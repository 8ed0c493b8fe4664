"""What the tuning writes: the tuned scenario (``<stem>-tuned.yaml``: it extends the original
with the tuned controllers and flies the held-out set) and the tuning record
(``<stem>-tuning.json``: settings, search spaces, every evaluation, best values); and, for an
update with ``only``, the previous files it starts from, refused when they were made with
other settings."""

from __future__ import annotations

import datetime as _dt
import json
import os
import time
from pathlib import Path
from typing import Any

import yaml

from .. import __version__
from ..scenario.models import Scenario, TuningSpec
from .errors import TuneError
from .evaluation import Evaluator
from .optimizer import OPTIMIZER

#: the settings a controller's search depends on besides its own entry (an update with
#: ``only`` must find them unchanged in the record)
_SEARCH_SETTINGS = ("objective", "budget", "population", "train", "seed", "bounds", "space")
#: the value of a setting in a record written before the setting existed
_SETTING_DEFAULTS = {"space": "absolute"}


def previous_tuning(
    path: Path, tuned_path: Path, record_path: Path, spec: TuningSpec
) -> tuple[dict[str, dict[str, Any]], dict[str, Any]]:
    """The tuned entries (by name) and the record an update with ``only`` starts from."""
    if not (tuned_path.exists() and record_path.exists()):
        raise TuneError(
            f"{path}: --only updates {tuned_path.name} and {record_path.name}, which are not "
            "there: tune every controller first (without --only)"
        )
    try:
        record = json.loads(record_path.read_text())
        tuned = yaml.safe_load(tuned_path.read_text())
        entries = {c["name"]: c for c in tuned["controllers"]}
        settings = record["tuning"]
    except (ValueError, KeyError, TypeError) as exc:
        raise TuneError(f"{record_path}: not a tuning record and tuned file ({exc})") from None
    now = spec.model_dump(mode="json")
    changed = [k for k in _SEARCH_SETTINGS if settings.get(k, _SETTING_DEFAULTS.get(k)) != now[k]]
    if changed:
        raise TuneError(
            f"{record_path}: tuned with other settings ({', '.join(changed)} differ from the "
            "tuning: block): the other controllers would not be tuned by the same procedure; "
            "tune every controller (without --only)"
        )
    return entries, record


def relative_path(target: Path, start: Path) -> str:
    """``target`` relative to the folder ``start`` (what ``extends`` of the tuned file says)."""
    return os.path.relpath(target.resolve(), start.resolve())


def tuned_scenario_text(
    *,
    path: Path,
    out: Path,
    record_path: Path,
    scenario: Scenario,
    base: dict[str, Any],
    spec: TuningSpec,
    tuned_entries: list[dict[str, Any]],
) -> str:
    """The tuned scenario file: a header, then ``extends`` of the original (``path``, relative
    to ``out``) with the tuned entries and the held-out set."""
    tuned: dict[str, Any] = {
        "extends": relative_path(path, out),
        # ignored by the loader (x- key), kept in every run's manifest: where the record is
        "x-tuning": {
            "record": record_path.name,
            "optimizer": OPTIMIZER["name"],
            "seed": spec.seed,
            "budget": spec.budget,
            "train": spec.train.model_dump(mode="json"),
        },
        "name": f"{scenario.name} (tuned by mfcbench tune, held-out samples)",
        "seed": spec.holdout.seed,
        "monte_carlo": {"samples": spec.holdout.samples},
    }
    if spec.holdout.cases is not None:
        tuned["cases"] = [c for c in base.get("cases", []) if c["name"] in spec.holdout.cases]
        output = base.get("output") or {}
        if output.get("history_cases") is not None:  # only cases the held-out set flies
            keep = [c for c in output["history_cases"] if c in spec.holdout.cases]
            tuned["output"] = {**output, "history_cases": keep}
    tuned["controllers"] = tuned_entries
    tuned["tuning"] = None  # done: the verdict file is not tuned again (its cases may differ)
    header = (
        "# yaml-language-server: $schema=../schema/scenario.schema.json\n"
        f"# Tuned by `mfcbench tune {path.name}` (mfcbench {__version__}): differential "
        f"evolution, seed {spec.seed},\n# {spec.budget} evaluations per controller on the "
        f"training set; record: {record_path.name}.\n# Run it for the verdict on the held-out "
        f"samples (seed {spec.holdout.seed}).\n"
    )
    return header + yaml.safe_dump(tuned, sort_keys=False, allow_unicode=True)


def tuning_record(
    *,
    path: Path,
    tuned_path: Path,
    scenario: Scenario,
    sources_sha256: str,
    spec: TuningSpec,
    evaluator: Evaluator,
    results: dict[str, Any],
    derived: dict[str, list[str]],
    skipped: dict[str, str],
    names: list[str],
    previous: tuple[dict[str, dict[str, Any]], dict[str, Any]] | None,
    executor: str,
    t0: float,
) -> dict[str, Any]:
    """The tuning record; for an update with ``only``, the previous record with this update's
    controllers replaced and the update listed."""
    record: dict[str, Any] = {
        "mfcbench_version": __version__,
        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "scenario": {"file": path.name, "name": scenario.name, "sha256": sources_sha256},
        "tuned_file": tuned_path.name,
        "optimizer": OPTIMIZER,
        "tuning": spec.model_dump(mode="json"),
        "diverged_cost": evaluator.diverged_cost,
        "train_runs_per_evaluation": len(evaluator.train["cases"]) * spec.train.samples,
        "controllers": results,
        "derived": derived,
        "skipped": {k: v for k, v in skipped.items() if k in names},
        "executor": executor,
        "wall_s": round(time.perf_counter() - t0, 3),
    }
    if previous is not None:
        old = previous[1]
        record["created_utc"] = old.get("created_utc", record["created_utc"])
        record["skipped"] = {
            k: v for k, v in {**old.get("skipped", {}), **skipped}.items() if k not in results
        }
        record["executor"] = old.get("executor", executor)
        record["wall_s"] = old.get("wall_s", record["wall_s"])
        update = {
            "controllers": names,
            "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "scenario_sha256": record["scenario"]["sha256"],
            "executor": executor,
            "wall_s": round(time.perf_counter() - t0, 3),
        }
        record["updates"] = [*old.get("updates", []), update]
        for key, value in old.items():  # what else the record says (a note) is kept
            record.setdefault(key, value)
    return record
