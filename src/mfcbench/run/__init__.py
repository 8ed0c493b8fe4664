"""Runner, executors (serial, process, dask) and the results folder."""

from .results import RunDir
from .runner import (
    DEFAULT_RESULTS_ROOT,
    RunError,
    RunSummary,
    latest_run,
    ranked_table,
    run_scenario,
)

__all__ = [
    "DEFAULT_RESULTS_ROOT",
    "RunDir",
    "RunError",
    "RunSummary",
    "latest_run",
    "ranked_table",
    "run_scenario",
]
