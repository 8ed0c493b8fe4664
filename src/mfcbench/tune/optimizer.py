"""The optimiser each controller is tuned by: scipy's differential evolution (Storn and Price
1997; best1bin, mutation (0.5, 1), crossover 0.7, deferred updating, no polish) from a seeded
Latin hypercube whose first member is the scenario's own values, every generation evaluated
through one call (the evaluator), each evaluation recorded."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.optimize import differential_evolution
from scipy.stats import qmc

from ..scenario.models import TuningSpec
from .space import Parameter, apply

OPTIMIZER = {
    "name": "scipy.optimize.differential_evolution",
    "strategy": "best1bin",
    "mutation": [0.5, 1.0],
    "recombination": 0.7,
    "updating": "deferred",
    "polish": False,
    "init": "latin hypercube (scipy.stats.qmc), first member = the scenario's values",
}


def tune_one(
    entry: dict[str, Any],
    space: list[Parameter],
    evaluator: Callable[[list[dict[str, Any]]], list[float]],
    spec: TuningSpec,
    progress: Callable[[str, int, int], None] | None,
    name: str,
) -> dict[str, Any]:
    """One controller's search: its record (parameters, start and best cost, every
    evaluation) and its tuned entry (``tuned``)."""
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
