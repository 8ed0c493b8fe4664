"""`mfcbench tune`: one automatic tuning procedure, applied identically to every controller.

For each controller of the scenario (or of ``tuning.controllers``), independently and with the
same settings: scipy's differential evolution (Storn and Price 1997,
``scipy.optimize.differential_evolution``, strategy best1bin, mutation (0.5, 1), crossover
0.7, ``updating="deferred"``, no gradient polish) over the controller's search space
(:mod:`mfcbench.tune.space`), with

- the same objective (``tuning.objective``): per training run, the metric plus the weighted
  penalties, or ``diverged_cost`` for a diverged run; aggregated (mean, median or geometric
  mean, :func:`aggregate`) over the training runs, every candidate flying the same samples
  (the seeds of ``tuning.train``);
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
"""

from __future__ import annotations

import datetime as _dt
import math
import os
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydantic import TypeAdapter, ValidationError
from scipy.optimize import differential_evolution
from scipy.stats import qmc

from .. import __version__
from ..control.registry import PluginError, load_plugin
from ..metrics import tidy_rows
from ..run.executors import BatchOutput, ExecutorName, run_batches
from ..run.results import atomic_write, write_json
from ..scenario import flat_text, load_scenario_sources, loads_scenario, plan_tasks, sources_hash
from ..scenario.models import ControllerSpec, Scenario, TuningSpec
from .space import (
    Parameter,
    SpaceError,
    apply,
    plugin_space,
    search_space,
    with_derived,
    with_rule_scale,
)

__all__ = ["TuneError", "TuneResult", "aggregate", "tune_scenario"]

OPTIMIZER = {
    "name": "scipy.optimize.differential_evolution",
    "strategy": "best1bin",
    "mutation": [0.5, 1.0],
    "recombination": 0.7,
    "updating": "deferred",
    "polish": False,
    "init": "latin hypercube (scipy.stats.qmc), first member = the scenario's values",
}
_ADAPTER: TypeAdapter[Any] = TypeAdapter(ControllerSpec)


class TuneError(ValueError):
    """A scenario that cannot be tuned (no tuning block, nothing to tune...)."""


@dataclass
class TuneResult:
    tuned_path: Path
    record_path: Path
    record: dict[str, Any]


def aggregate(costs: Sequence[float], how: str) -> float:
    """The objective of one candidate from its per-run costs: their mean, median, or geometric
    mean exp(mean(log c)) (costs are errors and penalties, > 0; floored at 1e-300). The
    geometric mean is scale-free: with training cases whose errors differ by orders of
    magnitude (motion capture: millimetres, GNSS: metres) each run counts by its relative
    change, where the mean would tune the largest case alone."""
    vals = np.asarray(costs, dtype=float)
    if how == "median":
        return float(np.median(vals))
    if how == "geomean":
        return float(np.exp(np.mean(np.log(np.maximum(vals, 1e-300)))))
    return float(np.mean(vals))


def _run_cost(rows: dict[str, float], spec: TuningSpec, diverged_cost: float) -> float:
    if rows["run.diverged"] > 0.5:
        return diverged_cost
    obj = spec.objective
    cost = rows[obj.metric]
    for p in obj.penalties:
        cost += p.weight * rows[p.metric]
    return float(cost) if math.isfinite(cost) else diverged_cost


class _Evaluator:
    """Flies candidate controller entries on the training set, one generation per call."""

    def __init__(
        self,
        base: dict[str, Any],
        scenario: Scenario,
        executor: ExecutorName,
        workers: int | None,
        address: str | None,
    ) -> None:
        spec = scenario.tuning
        assert spec is not None
        self.spec = spec
        self.executor: ExecutorName = executor
        self.workers = workers
        self.address = address
        cases = base.get("cases") or [{"name": "nominal"}]
        chosen = spec.train.cases
        train = dict(base)
        train.pop("tuning", None)
        train.pop("report", None)  # names a controller of the file, not a candidate
        train["cases"] = [c for c in cases if chosen is None or c["name"] in chosen]
        train["seed"] = spec.train.seed
        train["monte_carlo"] = {"samples": spec.train.samples}
        train["output"] = {"history_samples": 0}
        self.train = train
        self.diverged_cost = (
            spec.objective.diverged_cost
            if spec.objective.diverged_cost is not None
            else scenario.simulation.divergence_position_m
        )
        self.calls = 0

    def _accepted(self, ctrl: dict[str, Any]) -> bool:
        """The training scenario with this one candidate passes every rule of the loader."""
        text = yaml.safe_dump({**self.train, "controllers": [ctrl]}, sort_keys=False)
        try:
            loads_scenario(text, "tuning-candidates.yaml")
        except ValueError:
            return False
        return True

    def costs(self, entries: Sequence[dict[str, Any]]) -> list[float]:
        """Objective of each candidate entry (invalid entries cost ``diverged_cost``)."""
        self.calls += 1
        valid: list[int] = []
        ctrls = []
        for k, e in enumerate(entries):
            try:
                _ADAPTER.validate_python(e)
            except (ValidationError, ValueError):
                continue
            valid.append(k)
            ctrls.append({**e, "name": f"candidate {k}"})
        out = [self.diverged_cost] * len(entries)
        if len(ctrls) > 1:
            # the cross-field rules (the loop margins) refuse a candidate before anything
            # flies: check each one alone (no simulation, the margins are cached) and fly the
            # others in one batch, instead of one batch (one pool start) per candidate
            kept = [(k, c) for k, c in zip(valid, ctrls, strict=True) if self._accepted(c)]
            valid = [k for k, _ in kept]
            ctrls = [c for _, c in kept]
        if not ctrls:
            return out
        text = yaml.safe_dump({**self.train, "controllers": ctrls}, sort_keys=False)
        try:
            scn = loads_scenario(text, "tuning-candidates.yaml")
        except ValueError:  # a cross-field rule refused a candidate: evaluate one by one
            if len(valid) == 1:
                return out  # that one: it costs as if every run diverged
            for k in valid:
                out[k] = self.costs([entries[k]])[0]
            return out
        tasks = plan_tasks(scn)
        n_workers = 1 if self.executor == "serial" else (self.workers or os.cpu_count() or 1)
        size = max(1, min(32, math.ceil(len(tasks) / max(1, 2 * n_workers))))
        jobs: list[tuple[int, list[Any], list[bool]]] = []
        for i in range(0, len(tasks), size):
            chunk = tasks[i : i + size]
            jobs.append((len(jobs), chunk, [False] * len(chunk)))
        by_id = {t.run_id: t for t in tasks}
        per_ctrl: dict[int, list[tuple[int, int, float]]] = {i: [] for i in range(len(ctrls))}

        def on_result(res: BatchOutput) -> None:
            for run_id, m in zip(res.run_ids, res.metrics, strict=True):
                rows = {f"{c}.{k}": v for c, k, v in tidy_rows(np.asarray(m))}
                t = by_id[run_id]
                cost = _run_cost(rows, self.spec, self.diverged_cost)
                per_ctrl[t.controller_index].append((t.case_index, t.sample, cost))

        run_batches(
            text,
            "tuning-candidates.yaml",
            jobs,
            executor=self.executor,
            workers=self.workers,
            address=self.address,
            on_result=on_result,
        )
        for i, k in enumerate(valid):
            vals = [c for _, _, c in sorted(per_ctrl[i])]  # fixed order: case, sample
            out[k] = aggregate(vals, self.spec.objective.aggregate)
        return out


class _Lockstep:
    """Runs the controllers' optimisers side by side: each generation of every optimiser still
    running is flown in ONE batch of runs (fewer pool starts, fuller workers). Each optimiser
    sees only its own costs, so its result does not depend on the others."""

    def __init__(self, evaluator: _Evaluator, n: int) -> None:
        self.evaluator = evaluator
        self.active = n
        self.cv = threading.Condition()
        self.pending: dict[int, list[dict[str, Any]]] = {}
        self.done: dict[int, list[float] | BaseException] = {}

    def _flush(self) -> None:
        """Evaluate every pending population (called with the lock held, all present)."""
        who = sorted(self.pending)
        batch = [e for w in who for e in self.pending[w]]
        try:
            costs: list[float] | BaseException = self.evaluator.costs(batch)
        except BaseException as exc:  # every waiting optimiser gets the error
            costs = exc
        start = 0
        for w in who:
            n = len(self.pending[w])
            self.done[w] = costs if isinstance(costs, BaseException) else costs[start : start + n]
            start += n
        self.pending.clear()
        self.cv.notify_all()

    def costs(self, who: int, entries: list[dict[str, Any]]) -> list[float]:
        with self.cv:
            self.pending[who] = entries
            if len(self.pending) == self.active:
                self._flush()
            while who not in self.done:
                self.cv.wait()
            out = self.done.pop(who)
        if isinstance(out, BaseException):
            raise out
        return out

    def leave(self) -> None:
        with self.cv:
            self.active -= 1
            if self.pending and len(self.pending) == self.active:
                self._flush()


def _tune_one(
    entry: dict[str, Any],
    space: list[Parameter],
    evaluator: Callable[[list[dict[str, Any]]], list[float]],
    spec: TuningSpec,
    progress: Callable[[str, int, int], None] | None,
    name: str,
) -> dict[str, Any]:
    n = len(space)
    bounds = [p.bounds for p in space]
    lhs_ss, de_ss = np.random.SeedSequence(spec.seed).spawn(2)
    unit = qmc.LatinHypercube(d=n, rng=np.random.default_rng(lhs_ss)).random(spec.population)
    lo = np.array([b[0] for b in bounds])
    hi = np.array([b[1] for b in bounds])
    init = lo + unit * (hi - lo)
    x0 = np.array([p.encode(p.start) for p in space])
    init[0] = x0
    generations = spec.budget // spec.population - 1
    history: list[dict[str, Any]] = []

    def mapper(_func: Any, population: Any) -> list[float]:
        pop = [np.asarray(u, dtype=float) for u in population]
        costs = evaluator([apply(entry, space, u) for u in pop])
        gen = len(history) // spec.population
        for u, c in zip(pop, costs, strict=True):
            history.append(
                {
                    "evaluation": len(history),
                    "generation": gen,
                    "values": {p.path: p.decode(ui) for p, ui in zip(space, u, strict=True)},
                    "cost": c,
                }
            )
        if progress:
            progress(name, len(history), spec.budget)
        return costs

    res = differential_evolution(
        lambda u: 0.0,  # never called: every evaluation goes through ``mapper``
        bounds,
        strategy="best1bin",
        maxiter=generations,
        popsize=spec.population,
        tol=0.0,
        atol=0.0,
        mutation=(0.5, 1.0),
        recombination=0.7,
        rng=np.random.default_rng(de_ss),
        polish=False,
        init=init,
        updating="deferred",
        workers=mapper,
    )
    best_values = {p.path: p.decode(u) for p, u in zip(space, res.x, strict=True)}
    start_cost = history[0]["cost"]
    return {
        "parameters": [
            {
                "path": p.path,
                "lo": p.lo,
                "hi": p.hi,
                "scale": p.scale,
                "start": p.start,
                "best": best_values[p.path],
            }
            for p in space
        ],
        "start_cost": start_cost,
        "best_cost": float(res.fun),
        "evaluations": len(history),
        "generations": int(res.nit),
        "history": history,
        "tuned": apply(entry, space, res.x),
    }


def _complete_entries(
    scenario: Scenario, spec: TuningSpec
) -> tuple[list[dict[str, Any]], dict[str, list[str]], dict[str, str]]:
    """The controllers' entries with what each one leaves out derived (control.tuning) on the
    nominal airframe of the first training case, as the loop check and the runs derive it, so
    that derived gains, sliding terms, observers and filters are tuned like given ones
    (tune.space.with_derived); with ``tuning.space: rule`` the parts left to the rule become
    multipliers of the rule instead (tune.space.with_rule_scale), the same for every airframe.
    Returns the entries, the parts filled in per controller, and
    the plug-in controllers left out of the search with the reason."""
    names = [c.name for c in scenario.cases]
    first = spec.train.cases[0] if spec.train.cases else names[0]
    case = scenario.case(names.index(first))
    nominal = case.airframe.build(extra=scenario.nominal.overrides)
    entries: list[dict[str, Any]] = []
    derived: dict[str, list[str]] = {}
    skipped: dict[str, str] = {}
    for c in scenario.controllers:
        entry = c.model_dump(mode="json", exclude_none=True)
        if entry["kind"] == "plugin":
            plugin = load_plugin(entry["entry"])
            if not plugin.tunable:
                skipped[c.name] = (
                    f"{c.name!r} is a plug-in controller: its law and parameters are its own, "
                    "not tuned (kept as in the file)"
                )
            else:
                entry["params"] = _plugin_params(plugin, entry.get("params", {}))
        else:
            complete = with_rule_scale if spec.space == "rule" else with_derived
            entry, filled = complete(entry, c.config(nominal))
            if filled:
                derived[c.name] = filled
        entries.append(entry)
    return entries, derived, skipped


def _plugin_params(plugin: Any, raw: dict[str, Any]) -> dict[str, Any]:
    """``raw`` as the plug-in's model validates it (what was given, normalised), with the
    default of each declared tunable parameter not given (the start of its search)."""
    model = plugin.params.model_validate(raw)
    given = model.model_dump(mode="json", exclude_unset=True)
    full = model.model_dump(mode="json")
    for t in plugin.tunable:
        parts = t.path.split(".")
        src: Any = full
        for part in parts:
            src = src.get(part) if isinstance(src, dict) else None
        if src is None:
            continue
        node = given
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node.setdefault(parts[-1], src)
    return given


def _space(entry: dict[str, Any], spec: TuningSpec) -> list[Parameter]:
    """The controller's search space with the scenario's bounds (tuning.bounds, then
    tuning.controller_bounds of this controller)."""
    own = spec.controller_bounds.get(entry["name"], {})
    if entry["kind"] == "plugin":
        return plugin_space(entry, load_plugin(entry["entry"]).tunable, own)
    return search_space(entry, {**spec.bounds, **own})


#: the settings a controller's search depends on besides its own entry (an update with
#: ``only`` must find them unchanged in the record)
_SEARCH_SETTINGS = ("objective", "budget", "population", "train", "seed", "bounds", "space")
#: the value of a setting in a record written before the setting existed
_SETTING_DEFAULTS = {"space": "absolute"}


def _previous(
    path: Path, tuned_path: Path, record_path: Path, spec: TuningSpec
) -> tuple[dict[str, dict[str, Any]], dict[str, Any]]:
    """The tuned entries (by name) and the record an update with ``only`` starts from."""
    if not (tuned_path.exists() and record_path.exists()):
        raise TuneError(
            f"{path}: --only updates {tuned_path.name} and {record_path.name}, which are not "
            "there: tune every controller first (without --only)"
        )
    import json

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


def _relative(target: Path, start: Path) -> str:
    return os.path.relpath(target.resolve(), start.resolve())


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
    evaluator = _Evaluator(base, scenario, executor, workers, address)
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
        previous = _previous(path, tuned_path, record_path, spec)
    try:
        entries, derived, skipped = _complete_entries(scenario, spec)
    except PluginError as exc:
        raise TuneError(f"{path}: {exc}") from None
    results: dict[str, Any] = {}
    todo = []
    for i, e in enumerate(entries):
        if e["name"] not in names or e["name"] in skipped:
            continue
        try:
            space = _space(e, spec)
        except SpaceError as exc:
            raise TuneError(f"{path}: controller {e['name']!r}: {exc}") from None
        todo.append((i, e, space))
    if not todo:
        raise TuneError(f"{path}: no controller to tune ({'; '.join(skipped.values())})")
    for _, e, space in todo:
        if not space:
            raise TuneError(f"{path}: controller {e['name']!r} has no tunable parameter")
    lockstep = _Lockstep(evaluator, len(todo))
    found: dict[int, dict[str, Any] | BaseException] = {}

    def work(k: int, entry: dict[str, Any], space: list[Parameter]) -> None:
        try:
            found[k] = _tune_one(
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
    tuned: dict[str, Any] = {
        "extends": _relative(path, out),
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
    record: dict[str, Any] = {
        "mfcbench_version": __version__,
        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "scenario": {"file": path.name, "name": scenario.name, "sha256": sources_hash(sources)},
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
    text = header + yaml.safe_dump(tuned, sort_keys=False, allow_unicode=True)
    loads_scenario(text, str(tuned_path))  # the output must be a valid scenario
    with atomic_write(tuned_path) as fh:
        fh.write(text)
    write_json(record_path, record)
    return TuneResult(tuned_path, record_path, record)
