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
"""

from __future__ import annotations

import difflib
import hashlib
import json
import math
import os
import re
import stat
import textwrap
from collections.abc import Iterator, Sequence
from os import PathLike
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from ..airframe import AllocationError
from ..control import layout as CL
from ..control.registry import installed_plugins, load_plugin
from .errors import Loc, RuleError, ScenarioError, format_path
from .models import UNION_TAGS, BandwidthGains, DisturbancesSpec, PluginController, Scenario
from .models.base import _Model

__all__ = [
    "load_scenario",
    "loads_scenario",
    "parsed_hash",
    "read_text_file",
    "scenario_hash",
    "scenario_json_schema",
    "scenario_summary",
]

_ONLY_FOR = {
    "sliding": "sliding applies to kinds smc, smc_mfc only",
    "observer": "observer applies to kind adrc only",
    "estimator": "estimator applies to kinds ipid, rmfc, smc_mfc only",
}


# --- reading -----------------------------------------------------------------------------------


def scenario_hash(text: str) -> str:
    """sha256 (hex) of the scenario file text (UTF-8)."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


#: Largest scenario file read [bytes]: the shipped studies are a few kB; anything near this is
#: not a scenario (and /dev/zero or a FIFO is never read at all).
MAX_FILE_BYTES = 1 << 20
#: Deepest nesting of mappings and lists accepted (the vocabulary needs about 6 levels).
MAX_NESTING = 64
MAX_EXTENDS_DEPTH = 8
_STR_TAG = "tag:yaml.org,2002:str"


def read_text_file(path: str | PathLike[str], limit: int = MAX_FILE_BYTES) -> str:
    """The UTF-8 text of a regular file of at most ``limit`` bytes.

    Raises OSError (with ``strerror``) or UnicodeDecodeError; a device, FIFO, folder or an
    oversized file is refused before anything is read from it."""
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    with os.fdopen(fd, "rb") as fh:
        st = os.fstat(fh.fileno())
        if stat.S_ISDIR(st.st_mode):
            raise IsADirectoryError(21, "is a folder, not a file")
        if not stat.S_ISREG(st.st_mode):
            raise OSError(0, "not a regular file (a device, FIFO or socket)")
        if st.st_size > limit:
            raise OSError(0, f"{st.st_size} bytes, more than the {limit} a scenario may have")
        data = fh.read(limit + 1)
    if len(data) > limit:  # grew while reading
        raise OSError(0, f"more than the {limit} bytes a scenario may have")
    return data.decode("utf-8")


def _why(exc: OSError | UnicodeDecodeError) -> str:
    if isinstance(exc, UnicodeDecodeError):
        return f"not UTF-8 text: {exc.reason} at byte {exc.start}"
    return str(exc.strerror or exc)


def _read_error(name: str, exc: OSError | UnicodeDecodeError) -> ScenarioError:
    return ScenarioError(f"{name}: cannot read ({_why(exc)})", filename=name, reason="cannot read")


def load_scenario(path: str | PathLike[str]) -> Scenario:
    """Read and validate a scenario file; raise :class:`ScenarioError` on any problem."""
    name = str(path)
    try:
        text = read_text_file(path)
    except (OSError, UnicodeDecodeError) as exc:
        raise _read_error(name, exc) from None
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
        raise _read_error(name, exc) from None
    sources: list[tuple[str, str]] = []
    scenario = _load(text, name, sources)[0]
    return scenario, sources


def flat_text(sources: list[tuple[str, str]]) -> str:
    """A single self-contained YAML text for the scenario made of ``sources`` (``extends``
    resolved): what remote workers parse. A file without ``extends`` is returned as it is."""
    if len(sources) == 1:
        return sources[0][1]
    name, text = sources[0]
    node = _tree(text, name, [], [])
    loader = _Loader("")
    try:
        data = loader.construct_document(node)
    finally:
        loader.dispose()
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


def sources_hash(sources: list[tuple[str, str]]) -> str:
    """sha256 of a scenario: of its text alone, or of every file when it extends others."""
    if len(sources) == 1:
        return scenario_hash(sources[0][1])
    joined = "".join(f"{len(n)}:{n}{len(t)}:{t}" for n, t in sources)
    return scenario_hash(joined)


def _fail_at(node: yaml.Node, path: str, reason: str) -> ScenarioError:
    mark = node.start_mark
    name, line, col = mark.name, mark.line + 1, mark.column + 1
    return ScenarioError(
        f"{name}:{line}:{col} {path}: {reason}",
        filename=name,
        line=line,
        column=col,
        path=path,
        reason=reason,
    )


def _tree(
    text: str, filename: str, chain: list[str], sources: list[tuple[str, str]]
) -> yaml.Node | None:
    """The node tree of a file with ``extends: base.yaml`` resolved: the base's top-level keys,
    each replaced by the file's own (recursively, at most MAX_EXTENDS_DEPTH files)."""
    sources.append((filename, text))
    node, _ = _parse(text, filename)
    if not isinstance(node, yaml.MappingNode):
        return node
    ext = [(k, v) for k, v in node.value if isinstance(k, yaml.ScalarNode) and k.value == "extends"]
    if not ext:
        return node
    value = ext[0][1]
    if not isinstance(value, yaml.ScalarNode) or value.tag != _STR_TAG or not value.value:
        got = _node_kind(value)
        raise _fail_at(value, "extends", f"must be the file name of a base scenario (got {got})")
    here = Path(filename).parent if not filename.startswith("<") else Path.cwd()
    base = (here / value.value).resolve()
    me = str(Path(filename).resolve()) if not filename.startswith("<") else filename
    if str(base) in (*chain, me):
        raise _fail_at(value, "extends", f"cycle: {value.value} extends this file again")
    if len(chain) + 1 >= MAX_EXTENDS_DEPTH:
        raise _fail_at(value, "extends", f"more than {MAX_EXTENDS_DEPTH} files deep")
    try:
        base_text = read_text_file(base)
    except (OSError, UnicodeDecodeError) as exc:
        raise _fail_at(value, "extends", f"cannot read {value.value} ({_why(exc)})") from None
    shown = (
        str(Path(value.value))
        if filename.startswith("<")
        else str(Path(filename).parent / value.value)
    )
    base_node = _tree(base_text, shown, [*chain, me], sources)
    if not isinstance(base_node, yaml.MappingNode):
        raise _fail_at(value, "extends", f"{value.value} is not a scenario (a YAML mapping)")
    own = {k.value for k, _ in node.value if isinstance(k, yaml.ScalarNode)}
    merged = [
        (k, v)
        for k, v in base_node.value
        if not (isinstance(k, yaml.ScalarNode) and (k.value in own or k.value == "extends"))
    ]
    merged += [
        (k, v)
        for k, v in node.value
        if not (isinstance(k, yaml.ScalarNode) and k.value == "extends")
    ]
    return yaml.MappingNode(
        tag=node.tag, value=merged, start_mark=node.start_mark, end_mark=node.end_mark
    )


def _load(
    text: str, filename: str, sources: list[tuple[str, str]]
) -> tuple[Scenario, list[tuple[str, str]]]:
    node = _tree(text, filename, [], sources)
    data = None
    if node is not None:
        loader = _Loader("")
        try:
            data = loader.construct_document(node)
        finally:
            loader.dispose()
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
        return Scenario.model_validate(data), sources
    except ValidationError as exc:
        raise _scenario_error(exc, node, filename) from None


class _Loader(yaml.SafeLoader):
    """SafeLoader that also reads 1e-3 and 2E5 as floats (YAML 1.2 behaviour; YAML 1.1's
    resolver wants a dot and would leave them strings)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def _node_kind(node: yaml.Node) -> str:
    """How a node reads in a message: its scalar text, or "a mapping" / "a list"."""
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    if node.tag == "tag:yaml.org,2002:null":
        return "null"
    return repr(node.value) if node.tag == _STR_TAG else str(node.value)


def _check_nesting(text: str, filename: str) -> None:
    """Refuse nesting deeper than MAX_NESTING before composing (the composer and constructor
    recurse once per level: 500 levels would end in a RecursionError)."""
    opens = (
        yaml.BlockMappingStartToken,
        yaml.BlockSequenceStartToken,
        yaml.FlowMappingStartToken,
        yaml.FlowSequenceStartToken,
    )
    closes = (yaml.BlockEndToken, yaml.FlowMappingEndToken, yaml.FlowSequenceEndToken)
    loader = _Loader(text)
    loader.name = filename
    depth = 0
    try:
        while loader.check_token():
            tok = loader.get_token()
            if isinstance(tok, opens):
                depth += 1
                if depth > MAX_NESTING:
                    raise yaml.MarkedYAMLError(
                        problem=f"nested more than {MAX_NESTING} levels deep",
                        problem_mark=tok.start_mark,
                    )
            elif isinstance(tok, closes):
                depth -= 1
    finally:
        loader.dispose()


def _mappings(node: yaml.Node) -> Iterator[yaml.MappingNode]:
    """Every mapping node under ``node``, once each (aliases make the tree a graph), depth
    first; the values of a mapping are visited after it."""
    stack = [node]
    visited: set[int] = set()
    while stack:
        n = stack.pop()
        if id(n) in visited:
            continue
        visited.add(id(n))
        if isinstance(n, yaml.MappingNode):
            yield n
            stack.extend(value for _, value in n.value)
        elif isinstance(n, yaml.SequenceNode):
            stack.extend(n.value)


def _check_keys(node: yaml.Node) -> None:
    """Every mapping key is a string (a `~:` or `1:` key is no field name)."""
    for n in _mappings(node):
        for key, _ in n.value:
            merge = key.tag == "tag:yaml.org,2002:merge"
            if not merge and (not isinstance(key, yaml.ScalarNode) or key.tag != _STR_TAG):
                raise yaml.MarkedYAMLError(
                    problem=f"a key must be a field name (got {_node_kind(key)})",
                    problem_mark=key.start_mark,
                )


def _parse(text: str, filename: str) -> tuple[yaml.Node | None, Any]:
    loader = None
    try:
        _check_nesting(text, filename)  # also the reader's check of the characters
        loader = _Loader(text)
        loader.name = filename  # marks carry the file: errors from a base file name it
        node = loader.get_single_node()
        if node is None:
            return None, None
        _check_duplicates(node)
        _check_keys(node)
        data = loader.construct_document(node)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or "invalid YAML"
        if exc.context and exc.problem:
            problem = f"{exc.problem} ({exc.context})"
        line, col = (mark.line + 1, mark.column + 1) if mark is not None else (1, 1)
        raise ScenarioError(
            f"{filename}:{line}:{col} yaml: {problem}",
            filename=filename,
            line=line,
            column=col,
            path="yaml",
            reason=problem,
        ) from None
    except yaml.reader.ReaderError as exc:  # a control character or a NUL byte: binary input
        line = text.count("\n", 0, exc.position) + 1
        col = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        code = exc.character if isinstance(exc.character, int) else ord(exc.character)
        problem = f"character #x{code:04x} is not allowed (binary file?)"
        raise ScenarioError(
            f"{filename}:{line}:{col} yaml: {problem}",
            filename=filename,
            line=line,
            column=col,
            path="yaml",
            reason=problem,
        ) from None
    except yaml.YAMLError as exc:  # pragma: no cover - other unmarked errors
        raise ScenarioError(
            f"{filename}: yaml: {' '.join(str(exc).split())}", filename=filename
        ) from None
    finally:
        if loader is not None:
            loader.dispose()
    return node, data


def _check_duplicates(node: yaml.Node) -> None:
    """Refuse duplicate keys (safe_load would silently keep the last one)."""
    for n in _mappings(node):
        first: dict[str, yaml.Node] = {}
        for key, _ in n.value:
            if isinstance(key, yaml.ScalarNode) and key.value != "<<":
                if key.value in first:
                    line = first[key.value].start_mark.line + 1
                    raise yaml.MarkedYAMLError(
                        problem=f"duplicate key {key.value!r} (first at line {line})",
                        problem_mark=key.start_mark,
                    )
                first[key.value] = key


# --- errors: pydantic location -> YAML node, message -> plain words ---------------------------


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


def _show(value: Any) -> str:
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


def _num(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return f"{value:g}" if isinstance(value, float) else str(value)


def _quoted_list(expected: str) -> str:
    """ "'a', 'b' or 'c'" -> "a, b, c"."""
    items = re.findall(r"'([^']*)'", expected)
    return ", ".join(items) if items else expected


def _reason(err: dict[str, Any]) -> str:
    """pydantic error -> plain words."""
    kind = err["type"]
    ctx = err.get("ctx") or {}
    value = err.get("input")
    got = f" (got {_show(value)})"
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
        return f"must be {op} {_num(ctx.get(key))}{got}"
    if kind == "float_type":
        hint = ""
        if isinstance(value, str) and re.fullmatch(r"[-+]?\d+[eE][-+]?\d+", value.strip()):
            hint = "; YAML 1.1 needs a dot in exponent notation, e.g. 1.0e-3"
        return f"must be a number{got[:-1]}{hint})"
    if kind == "literal_error":
        return f"must be one of {_quoted_list(str(ctx.get('expected', '')))}{got}"
    if kind == "union_tag_invalid":
        tag = _show(ctx.get("tag"))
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


def _scenario_error(exc: ValidationError, root: yaml.Node, filename: str) -> ScenarioError:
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


# --- summary and schema ------------------------------------------------------------------------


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


def _compact(model: _Model, skip: Sequence[str] = ()) -> str:
    """``kind(key=value, ...)`` with the fields given in the file."""
    parts = []
    for key in sorted(model.model_fields_set, key=list(type(model).model_fields).index):
        if key in ("kind", "op", *skip):
            continue
        value = getattr(model, key)
        if isinstance(value, BandwidthGains):
            parts.append(f"{key}={value.bandwidth_rad_s:g} rad/s")
        elif isinstance(value, _Model):
            inner = _compact(value)
            parts.append(f"{key}={inner}" if hasattr(value, "kind") else f"{key}=({inner})")
        elif isinstance(value, list):
            parts.append(f"{key}={json.dumps(value, separators=(',', ':'))}")
        else:
            parts.append(f"{key}={_num(value)}")
    head = getattr(model, "kind", None) or getattr(model, "op", None) or ""
    return f"{head}({', '.join(parts)})" if head else ", ".join(parts)


def describe_disturbances(d: DisturbancesSpec) -> str:
    """One line: every wind part, force and torque profile, noise, uncertainty and fault."""
    return _disturbances(d)


def _disturbances(d: DisturbancesSpec) -> str:
    if d.is_empty:
        return "none"
    parts = []
    for label, items in (("wind", d.wind), ("force", d.force), ("torque", d.torque)):
        if items:
            parts.append(f"{label} " + " + ".join(_compact(w) for w in items))
    if d.noise is not None:
        parts.append(f"noise({_compact(d.noise)})")
    if d.uncertainty is not None:
        parts.append(f"uncertainty({_compact(d.uncertainty)})")
    if d.fault is not None:
        f = d.fault
        parts.append(
            f"fault(rotor {f.rotor} at {_num(f.effectiveness)} from t = {_num(f.time_s)} s"
            f"{', reallocated' if f.reallocate else ''})"
        )
    return "; ".join(parts)


def _derived_bandwidths(s: Scenario, c: Any) -> str:
    """``derived: position 1.8, attitude 9, yaw 4.5 rad/s`` on the scenario's nominal airframe."""
    try:
        cfg = c.config(s.airframe.build(extra=s.nominal.overrides))
    except ValueError as exc:
        return f"derived: none ({exc})"
    bw = [f"{g} {cfg.gains[ch].kd / 3:.2g}" for g, ch in
          (("position", "x"), ("attitude", "phi"), ("yaw", "psi"))]  # fmt: skip
    return "derived: " + ", ".join(bw) + " rad/s"


def scenario_summary(scenario: Scenario, *, samples: int | None = None) -> str:
    """A one-screen text summary of the scenario and of the runs it plans."""
    s = scenario
    lines = [f"scenario: {s.name}"]
    if s.description:
        lines += textwrap.wrap(s.description, 96, initial_indent="  ", subsequent_indent="  ")

    def airframe_line(label: str, spec: Any) -> str:
        try:
            a = spec.build()
        except (ValueError, KeyError, AllocationError):  # pragma: no cover - validated
            return f"{label}: {spec.preset} (invalid)"
        text = (
            f"{label}: {spec.preset} ({spec.params_name}), {a.n_rotors} rotors, "
            f"m = {a.mass_kg:g} kg, I = ({', '.join(f'{v:.4g}' for v in a.inertia_kgm2)}) kg m^2"
        )
        if spec.operations:
            text += "; operations " + ", ".join(_compact(op) for op in spec.operations)
        given = _compact(spec.overrides)
        if given:
            text += f"; overrides {given}"
        return text

    lines.append(airframe_line("airframe", s.airframe))
    nominal = _compact(s.nominal.overrides)
    lines.append(f"nominal: {'file airframe + ' + nominal if nominal else 'file airframe'}")
    p = s.plant
    effects = [k for k, v in p.effects.model_dump().items() if v]
    lines.append(
        f"plant: {p.model} model, inputs {p.inputs}; effects: "
        + (", ".join(effects) if p.model == "full" and effects else "none")
    )
    sim = s.simulation
    lines.append(
        f"simulation: dt {sim.dt_s:g} s, duration {sim.duration_s:g} s ({sim.n_steps} steps), "
        f"history every {sim.history_stride} steps"
    )
    lines.append(
        f"reference: position {_compact(s.reference.position)}, yaw {_compact(s.reference.yaw)}"
    )
    lines.append(f"controllers ({len(s.controllers)}):")
    for i, c in enumerate(s.controllers):
        if isinstance(c, PluginController):
            params = ", ".join(f"{k}={_show(v)}" for k, v in c.params.items()) or "defaults"
            lines.append(f"  [{i}] {c.name}: plug-in {c.entry}, dt {c.dt_s:g} s; params {params}")
            continue
        gains = []
        for key in ("position", "attitude", "yaw", *CL.CHANNEL_NAMES):
            entry = getattr(c.gains, key) if c.gains is not None else None
            if isinstance(entry, BandwidthGains):
                gains.append(f"{key} {entry.bandwidth_rad_s:g} rad/s")
            elif entry is not None:
                gains.append(f"{key} ({_compact(entry)})")
        if c.gains is None:
            gains.append(_derived_bandwidths(s, c))
        extra = ""
        for name in ("sliding", "observer", "estimator", "alpha"):
            value = getattr(c, name, None)
            if value is not None and _compact(value):
                extra += f"; {name} {_compact(value)}"
        lines.append(
            f"  [{i}] {c.name}: {c.kind}, dt {c.dt_s:g} s; gains {', '.join(gains)}{extra}"
        )
    lines.append(f"cases ({len(s.cases)}):")
    for i, raw in enumerate(s.cases):
        case = s.case(i)
        text = f"  [{i}] {case.name}: disturbances {_disturbances(case.disturbances)}"
        if raw.plant is not None:
            text += f"; plant {_compact(raw.plant)}"
        if raw.airframe is not None:
            text += "; " + airframe_line("airframe", raw.airframe)
        lines.append(text)
    n = s.monte_carlo.samples if samples is None else samples
    lines.append(f"monte carlo: {n} sample(s), seed {s.seed}")
    lines.append(
        f"runs: {len(s.cases)} case(s) x {len(s.controllers)} controller(s) x {n} sample(s) "
        f"= {s.n_runs(n)}"
    )
    return "\n".join(lines)


def parsed_hash(scenario: Scenario) -> str:
    """sha256 of the validated scenario (every field, defaults filled in), not of its text: a
    comment, a reordering or an anchor leaves it unchanged; any value that changes a run
    changes it."""
    doc = json.dumps(scenario.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(doc.encode("utf-8")).hexdigest()
