"""pydantic's validation errors in the scenario's words: each error's location walked down the
YAML node tree to its file:line:col, its type turned into plain words (``must be > 0 (got
-1)``), spelling hints added, and the first error by position shown with ``(and N more)``::

    scenario.yaml:14:7 controllers[2].gains.z.kp: must be > 0 (got -1)
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Sequence
from typing import Any

import yaml
from pydantic import ValidationError

from .errors import Loc, RuleError, ScenarioError, format_path
from .models import UNION_TAGS
from .models.base import _Model
from .value_text import format_number, show_value

_ONLY_FOR = {
    "sliding": "sliding applies to kinds smc, smc_mfc only",
    "observer": "observer applies to kind adrc only",
    "estimator": "estimator applies to kinds ipid, rmfc, smc_mfc only",
}


def _locate_node(
    root: yaml.Node, loc: Sequence[str | int], last_is_key: bool
) -> tuple[Loc, yaml.Node]:
    """Walk ``loc`` down the node tree: the display path (union tags removed) and the deepest
    node reached (the key node itself when ``last_is_key``; for a missing key, the mapping)."""
    path: list[str | int] = []
    node = root
    for i, part in enumerate(loc):
        last = i == len(loc) - 1
        if isinstance(node, yaml.MappingNode):
            hit = None
            for key, value in node.value:
                if isinstance(key, yaml.ScalarNode) and key.value == str(part):
                    hit = (key, value)
            if hit is not None:
                path.append(part)
                node = hit[0] if (last and last_is_key) else hit[1]
                continue
            if isinstance(part, str) and part in UNION_TAGS and not last:
                continue
            # missing key: report the mapping that lacks it
            rest = [p for p in loc[i:] if not (isinstance(p, str) and p in UNION_TAGS)]
            return (*path, *rest), node
        if isinstance(node, yaml.SequenceNode) and isinstance(part, int):
            path.append(part)
            if 0 <= part < len(node.value):
                node = node.value[part]
                continue
            rest = [p for p in loc[i + 1 :] if not (isinstance(p, str) and p in UNION_TAGS)]
            return (*path, *rest), node
        if isinstance(part, str) and part in UNION_TAGS:
            continue
        path.append(part)
    return tuple(path), node


def _quoted_list(expected: str) -> str:
    """ "'a', 'b' or 'c'" -> "a, b, c"."""
    items = re.findall(r"'([^']*)'", expected)
    return ", ".join(items) if items else expected


def _reason(err: dict[str, Any]) -> str:
    """pydantic error -> plain words."""
    kind = err["type"]
    ctx = err.get("ctx") or {}
    value = err.get("input")
    got = f" (got {show_value(value)})"
    simple = {
        "missing": "required field missing",
        "extra_forbidden": "unknown field",
        "finite_number": "must be a finite number" + got,
        "bool_type": "must be true or false" + got,
        "string_type": "must be a string" + got,
        "int_type": "must be an integer" + got,
        "list_type": "must be a list" + got,
        "tuple_type": "must be a list" + got,
        "dict_type": "must be a mapping" + got,
        "model_type": "must be a mapping" + got,
        "model_attributes_type": "must be a mapping" + got,
        "union_tag_not_found": "required field missing",
    }
    if kind in simple:
        return simple[kind]
    bounds = {
        "greater_than": ("gt", ">"),
        "greater_than_equal": ("ge", ">="),
        "less_than": ("lt", "<"),
        "less_than_equal": ("le", "<="),
    }
    if kind in bounds:
        key, op = bounds[kind]
        return f"must be {op} {format_number(ctx.get(key))}{got}"
    if kind == "float_type":
        hint = ""
        if isinstance(value, str) and re.fullmatch(r"[-+]?\d+[eE][-+]?\d+", value.strip()):
            hint = "; YAML 1.1 needs a dot in exponent notation, e.g. 1.0e-3"
        return f"must be a number{got[:-1]}{hint})"
    if kind == "literal_error":
        return f"must be one of {_quoted_list(str(ctx.get('expected', '')))}{got}"
    if kind == "union_tag_invalid":
        tag = show_value(ctx.get("tag"))
        return f"must be one of {_quoted_list(str(ctx.get('expected_tags', '')))} (got {tag})"
    if kind == "too_short":
        return (
            f"must have at least {ctx.get('min_length')} item(s) (got {ctx.get('actual_length')})"
        )
    if kind == "too_long":
        return f"must have at most {ctx.get('max_length')} item(s) (got {ctx.get('actual_length')})"
    if kind == "string_too_short":
        return "must not be empty"
    if kind == "value_error":
        return str(ctx.get("error", err["msg"]))
    msg = str(err["msg"])
    return msg[:1].lower() + msg[1:] + got


def _fix_vector_lengths(errors: list[dict[str, Any]]) -> None:
    """A 3-vector reported as too short / too long gets "must have 3 items"."""
    for err in errors:
        ctx = err.get("ctx") or {}
        if err["type"] in ("too_short", "too_long") and (
            ctx.get("min_length") == 3 or ctx.get("max_length") == 3
        ):
            value = err.get("input")
            if isinstance(value, list) and len(value) != 3:
                err["_reason"] = f"must have 3 items (got {len(value)})"


def _expand(exc: ValidationError) -> list[tuple[Loc, str, bool]]:
    """(pydantic location, reason, location ends with a key) for every error."""
    errors: list[dict[str, Any]] = [dict(e) for e in exc.errors(include_url=False)]
    _fix_vector_lengths(errors)
    out: list[tuple[Loc, str, bool]] = []
    for err in errors:
        loc = tuple(err["loc"])
        kind = err["type"]
        error = (err.get("ctx") or {}).get("error")
        if kind == "value_error" and isinstance(error, RuleError):
            for sub, reason in error.items:
                out.append(((*loc, *sub), reason, False))
            continue
        reason = err.get("_reason") or _reason(err)
        if kind == "extra_forbidden" and loc and loc[-1] in _ONLY_FOR and loc[0] == "controllers":
            reason = f"unknown field ({_ONLY_FOR[str(loc[-1])]})"
        if kind in ("union_tag_invalid", "union_tag_not_found"):
            field = str((err.get("ctx") or {}).get("discriminator", "'kind'")).strip("'")
            loc = (*loc, field)
        out.append((loc, reason, kind == "extra_forbidden"))
    return out


def _field_names() -> set[str]:
    """Every field name of the scenario models (the candidates of a spelling hint)."""
    names: set[str] = set()
    stack: list[type[_Model]] = [_Model]
    while stack:
        cls = stack.pop()
        names.update(cls.model_fields)
        stack.extend(cls.__subclasses__())
    return names


_FIELD_NAMES = _field_names()


def _add_hints(entries: list[tuple[Loc, str, bool, int, int]]) -> list[tuple[Loc, str]]:
    """Spelling hints: an unknown key close to a field name, and a missing field whose mapping
    holds an unknown key that looks like it."""
    unknown = {loc: (line, loc[-1]) for loc, _, is_key, line, _ in entries if is_key and loc}
    out = []
    for loc, reason, is_key, _, _ in entries:
        if is_key and reason == "unknown field" and loc:
            close = difflib.get_close_matches(str(loc[-1]), _FIELD_NAMES, n=1, cutoff=0.6)
            if close:
                reason += f" (did you mean {close[0]!r}?)"
        elif reason == "required field missing" and loc:
            for other, (line, key) in unknown.items():
                similar = difflib.SequenceMatcher(None, str(loc[-1]), str(key)).ratio() >= 0.75
                if other[:-1] == loc[:-1] and similar:
                    reason += f" (is {str(key)!r} at line {line} a misspelling?)"
                    break
        out.append((loc, reason))
    return out


def scenario_error(exc: ValidationError, root: yaml.Node, filename: str) -> ScenarioError:
    """The one-line error of a scenario whose validation failed, at the first error's node."""
    entries = []
    files: list[str] = []
    for loc, reason, is_key in _expand(exc):
        shown, node = _locate_node(root, loc, is_key)
        mark = node.start_mark
        entries.append((shown, reason, is_key, mark.line + 1, mark.column + 1))
        files.append(mark.name if mark.name and not mark.name.startswith("<") else filename)
    located = []
    for n, ((shown, reason), entry) in enumerate(zip(_add_hints(entries), entries, strict=True)):
        other = files[n] != filename
        located.append((other, entry[3], entry[4], n, format_path(shown), reason, files[n]))
    located.sort()
    _, line, col, _, path, reason, where = located[0]
    more = len(located) - 1
    text = f"{where}:{line}:{col} {path or 'scenario'}: {reason}"
    if more:
        text += f" (and {more} more)"
    text = " ".join(text.split())  # one line, whatever the messages contain
    return ScenarioError(
        text, filename=where, line=line, column=col, path=path, reason=reason, more=more
    )
