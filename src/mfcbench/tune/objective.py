"""The objective every controller is tuned by (``tuning.objective``): per training run the
metric plus the weighted penalties, or ``diverged_cost`` for a diverged run, aggregated over
the training runs by their mean, median or geometric mean."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..scenario.models import TuningSpec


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


def run_cost(rows: dict[str, float], spec: TuningSpec, diverged_cost: float) -> float:
    """The cost of one training run from its metrics (``channel.metric`` -> value)."""
    if rows["run.diverged"] > 0.5:
        return diverged_cost
    obj = spec.objective
    cost = rows[obj.metric]
    for p in obj.penalties:
        cost += p.weight * rows[p.metric]
    return float(cost) if math.isfinite(cost) else diverged_cost
