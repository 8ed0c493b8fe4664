"""Fingerprints of a scenario, sha256 in hex: of its file text, of every file it is made of
(``extends``), and of its validated content (defaults filled in, comments and layout ignored).
The results folder records them to tell whether a run is of the same scenario."""

from __future__ import annotations

import hashlib
import json

from .models import Scenario


def scenario_hash(text: str) -> str:
    """sha256 (hex) of the scenario file text (UTF-8)."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def sources_hash(sources: list[tuple[str, str]]) -> str:
    """sha256 of a scenario: of its text alone, or of every file when it extends others."""
    if len(sources) == 1:
        return scenario_hash(sources[0][1])
    joined = "".join(f"{len(n)}:{n}{len(t)}:{t}" for n, t in sources)
    return scenario_hash(joined)


def parsed_hash(scenario: Scenario) -> str:
    """sha256 of the validated scenario (every field, defaults filled in), not of its text: a
    comment, a reordering or an anchor leaves it unchanged; any value that changes a run
    changes it."""
    doc = json.dumps(scenario.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(doc.encode("utf-8")).hexdigest()
