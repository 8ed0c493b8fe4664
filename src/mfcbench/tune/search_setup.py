"""What each controller's search starts from and runs over: its entry with what it leaves out
derived on the nominal airframe of the first training case (or turned into multipliers of
the rule with ``tuning.space: rule``), a plug-in's parameters with the defaults of its
tunable ones, and its search space with the scenario's bounds."""

from __future__ import annotations

from typing import Any

from ..control.registry import load_plugin
from ..scenario.models import Scenario, TuningSpec
from .space import Parameter, plugin_space, search_space, with_derived, with_rule_scale


def complete_entries(
    scenario: Scenario, spec: TuningSpec
) -> tuple[list[dict[str, Any]], dict[str, list[str]], dict[str, str]]:
    """The controllers' entries with what each one leaves out derived (control.tuning) on the
    nominal airframe of the first training case, as the loop check and the runs derive it, so
    that derived gains, sliding terms, observers and filters are tuned like given ones
    (tune.space.with_derived); with ``tuning.space: rule`` the parts left to the rule become
    multipliers of the rule instead (tune.space.with_rule_scale), the same for every airframe.
    Returns the entries, the parts filled in per controller, and
    the plug-in controllers left out of the search with the reason."""
    names = [c.name for c in scenario.cases]
    first = spec.train.cases[0] if spec.train.cases else names[0]
    case = scenario.case(names.index(first))
    nominal = case.airframe.build(extra=scenario.nominal.overrides)
    entries: list[dict[str, Any]] = []
    derived: dict[str, list[str]] = {}
    skipped: dict[str, str] = {}
    for c in scenario.controllers:
        entry = c.model_dump(mode="json", exclude_none=True)
        if entry["kind"] == "plugin":
            plugin = load_plugin(entry["entry"])
            if not plugin.tunable:
                skipped[c.name] = (
                    f"{c.name!r} is a plug-in controller: its law and parameters are its own, "
                    "not tuned (kept as in the file)"
                )
            else:
                entry["params"] = _plugin_params(plugin, entry.get("params", {}))
        else:
            complete = with_rule_scale if spec.space == "rule" else with_derived
            entry, filled = complete(entry, c.config(nominal))
            if filled:
                derived[c.name] = filled
        entries.append(entry)
    return entries, derived, skipped


def _plugin_params(plugin: Any, raw: dict[str, Any]) -> dict[str, Any]:
    """``raw`` as the plug-in's model validates it (what was given, normalised), with the
    default of each declared tunable parameter not given (the start of its search)."""
    model = plugin.params.model_validate(raw)
    given = model.model_dump(mode="json", exclude_unset=True)
    full = model.model_dump(mode="json")
    for t in plugin.tunable:
        parts = t.path.split(".")
        src: Any = full
        for part in parts:
            src = src.get(part) if isinstance(src, dict) else None
        if src is None:
            continue
        node = given
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node.setdefault(parts[-1], src)
    return given


def controller_space(entry: dict[str, Any], spec: TuningSpec) -> list[Parameter]:
    """The controller's search space with the scenario's bounds (tuning.bounds, then
    tuning.controller_bounds of this controller)."""
    own = spec.controller_bounds.get(entry["name"], {})
    if entry["kind"] == "plugin":
        return plugin_space(entry, load_plugin(entry["entry"]).tunable, own)
    return search_space(entry, {**spec.bounds, **own})
