"""Errors of the scenario layer.

:class:`ScenarioError` is what the loader raises for any problem with a scenario file: its
message is one line, ``file:line:col path: reason`` (line and column 1-based).
:class:`RuleError` is raised inside model validators for cross-field rules; it carries the
location of the offending field relative to the model that raises it, so that the loader can
point at the right YAML node.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["Loc", "RuleError", "ScenarioError", "format_path"]

Loc = tuple[str | int, ...]


def format_path(loc: Sequence[str | int]) -> str:
    """``("controllers", 2, "gains", "z")`` -> ``"controllers[2].gains.z"``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


class RuleError(ValueError):
    """One or more broken cross-field rules, each ``(loc, reason)`` with ``loc`` relative to the
    model whose validator raises it (``()``: the model itself)."""

    def __init__(self, items: Sequence[tuple[Loc, str]]) -> None:
        self.items: list[tuple[Loc, str]] = [(tuple(loc), str(msg)) for loc, msg in items]
        text = "; ".join(f"{format_path(loc)}: {msg}" if loc else msg for loc, msg in self.items)
        super().__init__(text)

    @classmethod
    def at(cls, loc: Loc, reason: str) -> RuleError:
        """A single broken rule at ``loc``."""
        return cls([(loc, reason)])


class ScenarioError(ValueError):
    """A scenario file that cannot be used. ``str(err)`` is a single line:
    ``scenario.yaml:14:7 controllers[2].gains.z.kp: must be > 0 (got -1)``.

    Attributes: ``filename``, ``line`` and ``column`` (1-based, None when unknown), ``path``
    (dotted field path, "" for the whole file), ``reason`` and ``more`` (further errors not
    shown).
    """

    def __init__(
        self,
        message: str,
        *,
        filename: str = "<string>",
        line: int | None = None,
        column: int | None = None,
        path: str = "",
        reason: str = "",
        more: int = 0,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.filename = filename
        self.line = line
        self.column = column
        self.path = path
        self.reason = reason or message
        self.more = more

    def __str__(self) -> str:
        return self.message
