"""The JSON Schema of scenario files (draft 2020-12), for editor completion and documentation:
the pydantic models' schema plus what the loader reads before validation (``extends``, ``x-``
keys), optionally with the installed plug-ins' parameters (``mfcbench schema --plugins``)."""

from __future__ import annotations

from typing import Any

from ..control.registry import installed_plugins, load_plugin
from .models import Scenario

SCHEMA_ID = "urn:mfcbench:schema:scenario:1"
SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"
#: Where the committed copy lives, relative to the repository (``mfcbench schema`` prints it).
SCHEMA_PATH = "schema/scenario.schema.json"


def scenario_json_schema(*, plugins: bool = False) -> dict[str, Any]:
    """JSON Schema (draft 2020-12) of a scenario file, for editor completion and documentation.

    Besides the fields of :class:`Scenario` it covers what the loader reads before validation:
    ``extends`` (a base file; a file that extends another need not repeat the required keys)
    and the ``x-`` keys (free YAML, e.g. anchors). With ``plugins``, the parameters of every
    installed controller plug-in are merged in (the committed copy is without them): ``entry``
    lists their names, and ``params`` follows the plug-in's own schema when ``entry`` names it
    (if/then)."""
    schema = Scenario.model_json_schema()
    if plugins:
        _merge_plugin_schemas(schema)
    props = schema["properties"]
    props["extends"] = {
        "type": "string",
        "minLength": 1,
        "title": "Extends",
        "description": "base scenario file (relative to this file): its top-level keys, each "
        "replaced by this file's own",
    }
    required = schema.pop("required", [])
    schema["anyOf"] = [{"required": ["extends"]}, {"required": required}]
    schema["patternProperties"] = {"^x-": {"description": "ignored: a place for YAML anchors"}}
    return {"$schema": SCHEMA_DIALECT, "$id": SCHEMA_ID, **schema}


def _merge_plugin_schemas(schema: dict[str, Any]) -> None:
    """Each installed plug-in's parameters, if/then on its ``entry`` (a broken one left out)."""
    plugin = schema.get("$defs", {}).get("PluginController")
    if plugin is None:
        return
    names: list[str] = []
    branches: list[dict[str, Any]] = []
    for name in sorted(installed_plugins()):
        try:
            sub = load_plugin(name).params.model_json_schema(ref_template="#/$defs/{model}")
        except Exception:  # a broken plug-in must not break the schema
            continue
        names.append(name)
        for key, value in sub.pop("$defs", {}).items():
            schema["$defs"].setdefault(key, value)
        branches.append(
            {
                "if": {"properties": {"entry": {"const": name}}, "required": ["entry"]},
                "then": {"properties": {"params": sub}},
            }
        )
    if names:
        plugin["properties"]["entry"]["examples"] = names
        plugin["allOf"] = branches
