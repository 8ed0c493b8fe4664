"""How a scenario value reads in a one-line message or a summary line: short and YAML-like
(``true``, ``null``, ``0.001``), so that what the user reads matches what the file says."""

from __future__ import annotations

import math
from typing import Any


def show_value(value: Any) -> str:
    """A short YAML-like rendering of an input value."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else str(value)
    if isinstance(value, int | str):
        text = repr(value)
    elif isinstance(value, dict):
        text = "a mapping"
    elif isinstance(value, list):
        text = "a list"
    else:
        text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def format_number(value: Any) -> str:
    """A number as ``%g`` (a bool as YAML spells it)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return f"{value:g}" if isinstance(value, float) else str(value)
