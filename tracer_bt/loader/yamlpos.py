"""YAML with positions: plain dicts and lists that remember where each key and value was written.

``yaml.safe_load`` forgets line numbers, merges duplicate keys silently and reports a syntax
error as one exception. Here the file is *composed* (libyaml's C composer when present), then
converted to :class:`YMap` / :class:`YList` whose ``marks`` give every key's and value's
line / column, so each later error can point at its spot. Syntax errors and duplicate keys
become :class:`~tracer_bt.errors.Diagnostic` records instead of exceptions.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import yaml

from tracer_bt.errors import Diagnostic

__all__ = ["Mark", "YList", "YMap", "compose"]

_BaseLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_CONSTRUCTOR = yaml.constructor.SafeConstructor()
_STR = "tag:yaml.org,2002:str"


class Mark(NamedTuple):
    """Where a value was written: 1-based ``line`` and ``column``, scalar ``style`` and text."""

    line: int
    column: int
    style: str | None = None  # '"' or "'" for quoted scalars, None for plain / collections
    raw: str | None = None  # the scalar as written (``yes`` that YAML read as true)


class YMap(dict):
    """A mapping with ``mark`` (itself), ``key_marks`` and ``marks`` (of the values) per key."""

    __slots__ = ("mark", "key_marks", "marks")

    def __init__(self, mark: Mark):
        super().__init__()
        self.mark = mark
        self.key_marks: dict[Any, Mark] = {}
        self.marks: dict[Any, Mark] = {}


class YList(list):
    """A sequence with ``mark`` (itself) and ``marks`` (of each item)."""

    __slots__ = ("mark", "marks")

    def __init__(self, mark: Mark):
        super().__init__()
        self.mark = mark
        self.marks: list[Mark] = []


def _path(parts: tuple) -> str:
    """``root.sequence.children[2]`` from linked ``(parent, key)`` parts (built on errors only)."""
    keys = []
    while parts:
        parts, key = parts
        keys.append(f"[{key}]" if isinstance(key, int) and not isinstance(key, bool) else f".{key}")
    return "".join(reversed(keys)).lstrip(".")


@dataclass
class _Converter:
    file: str
    diagnostics: list[Diagnostic]

    def value(self, node: yaml.Node, parts: tuple) -> tuple[Any, Mark]:
        """``(value, mark)`` of a node; ``parts`` locates it for messages (see :func:`_path`)."""
        start = node.start_mark
        if type(node) is yaml.ScalarNode:
            mark = Mark(start.line + 1, start.column + 1, node.style, node.value)
            if node.tag == _STR:
                return node.value, mark
            try:
                return _CONSTRUCTOR.yaml_constructors[node.tag](_CONSTRUCTOR, node), mark
            except (KeyError, ValueError, yaml.YAMLError):
                return node.value, mark  # an unusual tag: keep the text
        mark = Mark(start.line + 1, start.column + 1)
        if type(node) is yaml.SequenceNode:
            items = YList(mark)
            marks = items.marks
            for i, child in enumerate(node.value):
                item, item_mark = self.value(child, (parts, i))
                items.append(item)
                marks.append(item_mark)
            return items, mark
        mapping = YMap(mark)
        key_marks, marks = mapping.key_marks, mapping.marks
        for key_node, value_node in node.value:
            key, key_mark = self.value(key_node, parts)
            if not isinstance(key, (str, int, float, bool)) or key is None:
                self.error(key_mark, (parts, key), "a mapping key must be a plain scalar")
                continue
            if key in mapping:
                first = key_marks[key]
                self.error(
                    key_mark,
                    (parts, key),
                    f"duplicate key {key!r} (first written at line {first.line})",
                    "YAML keeps only one of them: merge or rename them",
                )
                continue
            mapping[key], marks[key] = self.value(value_node, (parts, key))
            key_marks[key] = key_mark
        return mapping, mark

    def error(self, mark: Mark, parts: tuple, message: str, hint: str = "") -> None:
        where = _path(parts)
        self.diagnostics.append(Diagnostic(self.file, mark.line, mark.column, where, message, hint))


class _Loader(_BaseLoader):
    """libyaml's composer with a memoised implicit-tag resolver.

    PyYAML resolves every plain scalar's tag in Python, even under the C composer; tree files
    repeat the same few scalars (``true``, ``memory``, ``children`` ...) thousands of times.
    """

    _tags: dict = {}

    def resolve(self, kind, value, implicit):  # noqa: D102 - PyYAML's hook
        if kind is not yaml.ScalarNode:
            return super().resolve(kind, value, implicit)
        key = (value, implicit)
        tag = self._tags.get(key)
        if tag is None:
            tag = super().resolve(kind, value, implicit)
            if len(self._tags) < 50_000:
                self._tags[key] = tag
        return tag


def _syntax_diagnostic(file: str, exc: yaml.YAMLError) -> Diagnostic:
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    line, column = (mark.line + 1, mark.column + 1) if mark is not None else (0, 0)
    problem = getattr(exc, "problem", None) or str(exc)
    context = getattr(exc, "context", None)
    hint = "check this line's indentation against the lines above it"
    if "\\t" in problem or "tab" in problem:
        problem, hint = "a tab character; YAML indents with spaces only", "replace tabs by spaces"
    elif "expected a single document" in problem:
        hint = "a tree file holds one document: remove the extra '---'"
    elif "found undefined alias" in problem:
        hint = "define the anchor (&name) before using the alias (*name)"
    message = f"YAML syntax error: {problem}" + (f" ({context})" if context else "")
    return Diagnostic(file, line, column, "", message, hint)


def _tab_diagnostic(text: str, file: str) -> Diagnostic | None:
    """The first line indented with a tab (libyaml names the tab only sometimes), if any.

    Only asked after a syntax error: a tab inside a block scalar's text is valid YAML.
    """
    for number, line in enumerate(text.splitlines(), start=1):
        indent = len(line) - len(line.lstrip(" \t"))
        if "\t" in line[:indent]:
            column = line.index("\t") + 1
            message = "a tab character in the indentation; YAML indents with spaces only"
            return Diagnostic(file, number, column, "", message, "replace tabs by spaces")
    return None


def compose(text: str, file: str) -> tuple[Any, list[Diagnostic]]:
    """Parse one YAML document into :class:`YMap` / :class:`YList` / scalars.

    Args:
        text: the YAML source.
        file: the path to name in diagnostics.

    Returns:
        ``(document, diagnostics)``; ``document`` is ``None`` when the YAML did not parse.
    """
    try:
        node = yaml.compose(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        return None, [_tab_diagnostic(text, file) or _syntax_diagnostic(file, exc)]
    if node is None:
        return None, [
            Diagnostic(file, 1, 1, "", "the file is empty", "a tree needs 'tree:' and 'root:'")
        ]
    diagnostics: list[Diagnostic] = []
    document, _ = _Converter(file, diagnostics).value(node, ())
    return document, diagnostics
