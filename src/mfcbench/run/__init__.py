"""Runner, executors (serial, process, dask) and the results folder."""

from .locations import DEFAULT_RESULTS_ROOT, latest_run
from .outcome import RunError, RunSummary
from .ranking import ranked_table
from .results import RunDir
from .runner import run_scenario

__all__ = [
    "DEFAULT_RESULTS_ROOT",
    "RunDir",
    "RunError",
    "RunSummary",
    "latest_run",
    "ranked_table",
    "run_scenario",
]
