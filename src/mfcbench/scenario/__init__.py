"""Scenario files: YAML -> validated :class:`Scenario` -> run tasks -> RunSpec.

>>> from mfcbench.scenario import load_scenario, plan_tasks, build_spec
>>> s = load_scenario("scenarios/example.yaml")            # doctest: +SKIP
>>> specs = [build_spec(s, t) for t in plan_tasks(s)]       # doctest: +SKIP
"""

from .budget import Budget, budget, check_budget
from .errors import ScenarioError
from .fingerprints import parsed_hash, scenario_hash, sources_hash
from .json_schema import scenario_json_schema
from .loader import flat_text, load_scenario, load_scenario_sources, loads_scenario
from .models import Scenario
from .plan import RunTask, build_spec, plan_tasks, stepper_for, task_seed
from .summary import describe_disturbances, scenario_summary

__all__ = [
    "Budget",
    "RunTask",
    "Scenario",
    "ScenarioError",
    "budget",
    "build_spec",
    "check_budget",
    "describe_disturbances",
    "flat_text",
    "load_scenario",
    "load_scenario_sources",
    "loads_scenario",
    "parsed_hash",
    "plan_tasks",
    "scenario_hash",
    "scenario_json_schema",
    "scenario_summary",
    "sources_hash",
    "stepper_for",
    "task_seed",
]
