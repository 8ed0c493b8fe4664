"""Scenario files: YAML text -> validated :class:`Scenario`, with one-line error messages.

The YAML is read with ``yaml.safe_load`` semantics (SafeLoader), except that duplicate keys
are refused. The node tree is kept (``yaml.compose``) so that every validation error points at
the line and column (1-based) of the offending node: for a missing key, the mapping that lacks
it; for an unknown key, the key itself; otherwise the value. Messages look like::

    scenario.yaml:14:7 controllers[2].gains.z.kp: must be > 0 (got -1)
    scenario.yaml:3:9 yaml: mapping values are not allowed here
    missing.yaml: cannot read (No such file or directory)

When there are several errors, the first one by position is shown, followed by
``(and N more)``.

The node tree is read by :mod:`mfcbench.scenario.yaml_tree`, the validation errors are worded
by :mod:`mfcbench.scenario.validation_messages`; this module joins them.
"""

from __future__ import annotations

from os import PathLike

import yaml
from pydantic import ValidationError

from .errors import ScenarioError
from .models import Scenario
from .validation_messages import scenario_error
from .yaml_tree import construct, read_error, read_text_file, resolved_tree

__all__ = ["flat_text", "load_scenario", "load_scenario_sources", "loads_scenario"]


def load_scenario(path: str | PathLike[str]) -> Scenario:
    """Read and validate a scenario file; raise :class:`ScenarioError` on any problem."""
    name = str(path)
    try:
        text = read_text_file(path)
    except (OSError, UnicodeDecodeError) as exc:
        raise read_error(name, exc) from None
    return loads_scenario(text, filename=name)


def loads_scenario(text: str, filename: str = "<string>") -> Scenario:
    """Validate scenario YAML text; ``filename`` labels the messages and anchors ``extends``."""
    return _load(text, filename, [])[0]


def load_scenario_sources(path: str | PathLike[str]) -> tuple[Scenario, list[tuple[str, str]]]:
    """The scenario and every file it is made of, (name, text), the file itself first."""
    name = str(path)
    try:
        text = read_text_file(path)
    except (OSError, UnicodeDecodeError) as exc:
        raise read_error(name, exc) from None
    sources: list[tuple[str, str]] = []
    scenario = _load(text, name, sources)[0]
    return scenario, sources


def flat_text(sources: list[tuple[str, str]]) -> str:
    """A single self-contained YAML text for the scenario made of ``sources`` (``extends``
    resolved): what remote workers parse. A file without ``extends`` is returned as it is."""
    if len(sources) == 1:
        return sources[0][1]
    name, text = sources[0]
    data = construct(resolved_tree(text, name, [], []))
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


def _load(
    text: str, filename: str, sources: list[tuple[str, str]]
) -> tuple[Scenario, list[tuple[str, str]]]:
    node = resolved_tree(text, filename, [], sources)
    if node is None:
        raise ScenarioError(
            f"{filename}:1:1 scenario: the file is empty (expected a mapping with name, "
            "simulation, controllers...)",
            filename=filename,
            line=1,
            column=1,
            reason="the file is empty",
        )
    try:
        return Scenario.model_validate(construct(node)), sources
    except ValidationError as exc:
        raise scenario_error(exc, node, filename) from None
