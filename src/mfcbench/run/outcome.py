"""What :func:`~mfcbench.run.run_scenario` returns, the summary of the results folder it
completed, and what it raises when a run cannot start or go on."""

from __future__ import annotations

from dataclasses import dataclass, field

from .results import RunDir


class RunError(RuntimeError):
    """A run that cannot start (output folder in the way, resume of another scenario...)."""


@dataclass
class RunSummary:
    """A completed results folder: its runs, how many this call simulated, and its times [s]."""

    run_dir: RunDir
    n_runs: int
    n_simulated: int
    wall_s: float
    simulate_s: float
    n_repaired: int = 0
    #: the rows of metrics.csv when this call wrote it (for :func:`ranked_rows`), else empty
    rows: list[tuple[str, str, int, str, str, float]] = field(default_factory=list)
    cases: list[str] = field(default_factory=list)
