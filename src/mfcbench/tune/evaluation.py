"""Flying candidate controller entries on the training set: the training scenario (the file's
training cases, samples and seed, no histories), each generation of candidates checked by the
loader's rules and flown as one batch of runs through the executors, and the optimisers of
every controller run in lockstep so that their generations share one batch."""

from __future__ import annotations

import math
import os
import threading
from collections.abc import Sequence
from typing import Any

import numpy as np
import yaml
from pydantic import TypeAdapter, ValidationError

from ..metrics import tidy_rows
from ..run.executors import BatchOutput, ExecutorName, run_batches
from ..scenario import loads_scenario, plan_tasks
from ..scenario.models import ControllerSpec, Scenario
from .objective import aggregate, run_cost

_ADAPTER: TypeAdapter[Any] = TypeAdapter(ControllerSpec)


class Evaluator:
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
                cost = run_cost(rows, self.spec, self.diverged_cost)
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


class Lockstep:
    """Runs the controllers' optimisers side by side: each generation of every optimiser still
    running is flown in ONE batch of runs (fewer pool starts, fuller workers). Each optimiser
    sees only its own costs, so its result does not depend on the others."""

    def __init__(self, evaluator: Evaluator, n: int) -> None:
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
        """The costs of optimiser ``who``'s generation, flown with the others' generations."""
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
        """An optimiser has finished: the others no longer wait for its generations."""
        with self.cv:
            self.active -= 1
            if self.pending and len(self.pending) == self.active:
                self._flush()
