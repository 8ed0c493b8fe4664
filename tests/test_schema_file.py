"""The committed JSON Schema of scenario files: regenerated equal; every shipped file obeys it."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest
import yaml

from mfcbench.scenario import scenario_json_schema
from mfcbench.scenario.json_schema import SCHEMA_PATH

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted((ROOT / "scenarios").glob("*.yaml"))
LINE = "# yaml-language-server: $schema=../schema/scenario.schema.json"


def test_committed_schema_is_the_generated_one() -> None:
    """`mfcbench schema > schema/scenario.schema.json` after a change of the models."""
    committed = json.loads((ROOT / SCHEMA_PATH).read_text())
    assert committed == scenario_json_schema()
    assert committed["$schema"].endswith("2020-12/schema") and committed["$id"]


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_scenarios_carry_the_line_and_obey_the_schema(path: Path) -> None:
    text = path.read_text()
    assert text.splitlines()[0] == LINE
    jsonschema.Draft202012Validator(scenario_json_schema()).validate(yaml.safe_load(text))


def test_schema_covers_extends_and_x_keys() -> None:
    v = jsonschema.Draft202012Validator(scenario_json_schema())
    assert v.is_valid({"extends": "base.yaml", "name": "variation"})  # required keys in the base
    assert not v.is_valid({"name": "no simulation, no base"})
    assert not v.is_valid({"extends": 3})
    base = yaml.safe_load((ROOT / "tests" / "data" / "mc.yaml").read_text())
    assert v.is_valid({**base, "x-gains": {"anything": [1, 2]}})
    assert not v.is_valid({**base, "y-gains": 1})
