"""The README's minimal scenario is a real, valid scenario that runs."""

from __future__ import annotations

import re
from pathlib import Path

from mfcbench.metrics import M_DIVERGED
from mfcbench.scenario import build_spec, loads_scenario, plan_tasks
from mfcbench.sim.batch import simulate_runs

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_minimal_scenario_validates_and_flies() -> None:
    block = re.search(r"```yaml\n(.*?)```", README.read_text(), re.S)
    assert block is not None
    scenario = loads_scenario(block.group(1), "README.md")
    tasks = plan_tasks(scenario)
    assert len(tasks) == 4
    results = simulate_runs([build_spec(scenario, t) for t in tasks])
    assert all(r.metrics[M_DIVERGED] == 0 for r in results)
