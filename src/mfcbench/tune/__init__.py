"""One automatic tuning procedure for every controller (``mfcbench tune``, docs/tuning.md)."""

from .errors import TuneError
from .procedure import TuneResult, tune_scenario
from .space import Parameter, apply, search_space

__all__ = ["Parameter", "TuneError", "TuneResult", "apply", "search_space", "tune_scenario"]
