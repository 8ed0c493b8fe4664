"""A scenario file's YAML node tree, the loader's input: the file read safely (a regular UTF-8
file of bounded size), parsed with ``yaml.safe_load`` semantics except that duplicate keys,
non-string keys and runaway nesting are refused, and ``extends: base.yaml`` resolved. The nodes
keep their marks, so that every message can point at file:line:col (1-based)."""

from __future__ import annotations

import os
import re
import stat
from collections.abc import Iterator
from os import PathLike
from pathlib import Path
from typing import Any

import yaml

from .errors import ScenarioError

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


def _unreadable_reason(exc: OSError | UnicodeDecodeError) -> str:
    """Why a file could not be read, in words."""
    if isinstance(exc, UnicodeDecodeError):
        return f"not UTF-8 text: {exc.reason} at byte {exc.start}"
    return str(exc.strerror or exc)


def read_error(name: str, exc: OSError | UnicodeDecodeError) -> ScenarioError:
    """The error of a scenario file that cannot be read."""
    return ScenarioError(
        f"{name}: cannot read ({_unreadable_reason(exc)})", filename=name, reason="cannot read"
    )


def _fail_at(node: yaml.Node, path: str, reason: str) -> ScenarioError:
    """The error at a node's file:line:col."""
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


def resolved_tree(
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
        raise _fail_at(
            value, "extends", f"cannot read {value.value} ({_unreadable_reason(exc)})"
        ) from None
    shown = (
        str(Path(value.value))
        if filename.startswith("<")
        else str(Path(filename).parent / value.value)
    )
    base_node = resolved_tree(base_text, shown, [*chain, me], sources)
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
    """The checked node tree of one file and its data (every YAML error as a ScenarioError)."""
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


def construct(node: yaml.Node | None) -> Any:
    """The Python data of a node tree (as ``yaml.safe_load`` would build it)."""
    loader = _Loader("")
    try:
        return loader.construct_document(node)
    finally:
        loader.dispose()
