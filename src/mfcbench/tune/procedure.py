"""`mfcbench tune`: one automatic tuning procedure, applied identically to every controller.

For each controller of the scenario (or of ``tuning.controllers``), independently and with the
same settings: scipy's differential evolution (Storn and Price 1997,
``scipy.optimize.differential_evolution``, strategy best1bin, mutation (0.5, 1), crossover
0.7, ``updating="deferred"``, no gradient polish) over the controller's search space
(:mod:`mfcbench.tune.space`), with

- the same objective (``tuning.objective``): per training run, the metric plus the weighted
  penalties, or ``diverged_cost`` for a diverged run; aggregated (mean, median or geometric
  mean, :func:`mfcbench.tune.objective.aggregate`) over the training runs, every candidate
  flying the same samples (the seeds of ``tuning.train``);
- the same budget: ``budget`` evaluations (one evaluation = one candidate flown on the whole
  training set), as ``population`` candidates per generation: a Latin hypercube (seeded) whose
  first member is the scenario's own values, then ``budget // population - 1`` generations
  (the optimiser stops earlier only if every candidate of a generation costs the same);
- the same seed: the Latin hypercube and the optimiser's random draws come from
  ``SeedSequence(tuning.seed)``, identical for every controller, so the result is a function of
  the scenario alone: the same on any executor, any number of workers (each generation is one
  batch of runs through :func:`mfcbench.run.executors.run_batches`, results re-ordered by
  candidate).

Why differential evolution: derivative-free, bounded, robust to the non-smooth and noisy costs
of closed-loop runs (saturation, divergence), deterministic given its seed, and it evaluates a
whole generation at once (``updating="deferred"``), which is what spreading runs over
processes or a Dask cluster needs; it is in scipy (no new dependency).

Output: a scenario that ``extends:`` the original with the tuned controllers and the held-out
set (``tuning.holdout``: its seed, samples and cases) for the verdict (``mfcbench run``), and a
tuning record (JSON: settings, search space, every evaluation, best values, budget used).

``only``: tune just the named controllers and update the existing tuned file and record in
place, the other controllers keeping their tuned entries and records. Each controller's search
depends on nothing but its own entry, its space and the shared settings (its own optimiser,
seeded alike, its own costs), so a controller tuned alone gets what it gets beside the others;
the update is refused when the record was made with other settings (objective, budget,
population, training set, optimiser seed).

The parts: :mod:`~mfcbench.tune.objective`, :mod:`~mfcbench.tune.evaluation` (flying the
candidates), :mod:`~mfcbench.tune.optimizer`, :mod:`~mfcbench.tune.search_setup` (each
search's start and space) and :mod:`~mfcbench.tune.outputs` (the files written); this module
runs them for every controller.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from ..control.registry import PluginError
from ..run.executors import ExecutorName
from ..run.results import atomic_write, write_json
from ..scenario import flat_text, load_scenario_sources, loads_scenario, sources_hash
from .errors import TuneError
from .evaluation import Evaluator, Lockstep
from .optimizer import tune_one
from .outputs import previous_tuning, tuned_scenario_text, tuning_record
from .search_setup import complete_entries, controller_space
from .space import Parameter, SpaceError

__all__ = ["TuneError", "TuneResult", "tune_scenario"]


@dataclass
class TuneResult:
    """The files a tuning wrote and its record."""

    tuned_path: Path
    record_path: Path
    record: dict[str, Any]


def tune_scenario(
    path: str | Path,
    *,
    out_dir: str | Path | None = None,
    executor: ExecutorName = "auto",
    workers: int | None = None,
    address: str | None = None,
    progress: Callable[[str, int, int], None] | None = None,
    only: Sequence[str] | None = None,
) -> TuneResult:
    """Tune every controller of a scenario file by its ``tuning:`` block; write
    ``<stem>-tuned.yaml`` and ``<stem>-tuning.json`` in ``out_dir`` (default: beside the file).
    ``only``: tune just these controllers and update those two files in place (the others
    keep their tuned entries and records)."""
    t0 = time.perf_counter()
    path = Path(path)
    scenario, sources = load_scenario_sources(path)  # ScenarioError with file:line:col
    spec = scenario.tuning
    if spec is None:
        raise TuneError(f"{path}: no tuning: block (docs/tuning.md)")
    base = yaml.safe_load(flat_text(sources))
    base.pop("extends", None)
    evaluator = Evaluator(base, scenario, executor, workers, address)
    all_names = [c.name for c in scenario.controllers]
    names = spec.controllers or all_names
    out = path.parent if out_dir is None else Path(out_dir)
    tuned_path = out / f"{path.stem}-tuned.yaml"
    record_path = out / f"{path.stem}-tuning.json"
    previous: tuple[dict[str, dict[str, Any]], dict[str, Any]] | None = None
    if only is not None:
        unknown = [n for n in only if n not in all_names]
        if unknown or not only:
            raise TuneError(
                f"{path}: --only: unknown controller {', '.join(map(repr, unknown))} "
                f"(known: {', '.join(all_names)})"
            )
        names = list(dict.fromkeys(only))
        previous = previous_tuning(path, tuned_path, record_path, spec)
    try:
        entries, derived, skipped = complete_entries(scenario, spec)
    except PluginError as exc:
        raise TuneError(f"{path}: {exc}") from None
    results: dict[str, Any] = {}
    todo = []
    for i, e in enumerate(entries):
        if e["name"] not in names or e["name"] in skipped:
            continue
        try:
            space = controller_space(e, spec)
        except SpaceError as exc:
            raise TuneError(f"{path}: controller {e['name']!r}: {exc}") from None
        todo.append((i, e, space))
    if not todo:
        raise TuneError(f"{path}: no controller to tune ({'; '.join(skipped.values())})")
    for _, e, space in todo:
        if not space:
            raise TuneError(f"{path}: controller {e['name']!r} has no tunable parameter")
    lockstep = Lockstep(evaluator, len(todo))
    found: dict[int, dict[str, Any] | BaseException] = {}

    def work(k: int, entry: dict[str, Any], space: list[Parameter]) -> None:
        try:
            found[k] = tune_one(
                entry, space, lambda c: lockstep.costs(k, c), spec, progress, entry["name"]
            )
        except BaseException as exc:
            found[k] = exc
        finally:
            lockstep.leave()

    threads = [
        threading.Thread(target=work, args=(k, e, sp), name=f"tune-{e['name']}", daemon=True)
        for k, (_, e, sp) in enumerate(todo)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k, (_, e, _sp) in enumerate(todo):
        r = found[k]
        if isinstance(r, BaseException):
            raise r
        entries[todo[k][0]] = r.pop("tuned")
        results[e["name"]] = r
    if previous is not None:  # the others: as the last tuning left them
        kept, old = previous
        entries = [
            entries[i] if c.name in names or c.name not in kept else kept[c.name]
            for i, c in enumerate(scenario.controllers)
        ]
        results = {
            n: results[n] if n in results else old["controllers"][n]
            for n in all_names
            if n in results or n in old.get("controllers", {})
        }
        was: dict[str, list[str]] = old.get("derived", {})
        derived = {
            n: parts for n in all_names if (parts := (derived if n in names else was).get(n) or [])
        }
    tuned_entries = entries

    out.mkdir(parents=True, exist_ok=True)
    text = tuned_scenario_text(
        path=path,
        out=out,
        record_path=record_path,
        scenario=scenario,
        base=base,
        spec=spec,
        tuned_entries=tuned_entries,
    )
    record = tuning_record(
        path=path,
        tuned_path=tuned_path,
        scenario=scenario,
        sources_sha256=sources_hash(sources),
        spec=spec,
        evaluator=evaluator,
        results=results,
        derived=derived,
        skipped=skipped,
        names=names,
        previous=previous,
        executor=executor,
        t0=t0,
    )
    loads_scenario(text, str(tuned_path))  # the output must be a valid scenario
    with atomic_write(tuned_path) as fh:
        fh.write(text)
    write_json(record_path, record)
    return TuneResult(tuned_path, record_path, record)
