"""YAML with positions: plain dicts and lists that remember where each key and value was written.

``yaml.safe_load`` forgets line numbers, merges duplicate keys silently and reports a syntax
error as one exception. Here libyaml's parser events (its C parser when present) are built into
:class:`YMap` / :class:`YList` (by :mod:`tracer_bt.loader.yamlbuild`) whose ``marks`` give every
key's and value's line / column, so each later error can point at its spot. Syntax errors,
duplicate keys and passed bounds (:mod:`tracer_bt.loader.limits`: values, alias copies,
nesting, integer digits) become :class:`~tracer_bt.errors.Diagnostic` records, not exceptions.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import yaml

from tracer_bt.errors import Diagnostic

__all__ = ["Mark", "YList", "YMap", "compose", "key_path"]

_Parser = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml's C parser when present


class Mark(NamedTuple):
    """Where a value was written: 1-based ``line`` and ``column``, scalar ``style`` and text."""

    line: int
    column: int
    style: str | None = None  # '"' or "'" for quoted scalars, None for plain / collections
    raw: str | None = None  # the scalar as written (``yes`` that YAML read as true)


class YMap(dict[Any, Any]):
    """A mapping with ``mark`` (itself), ``key_marks`` and ``marks`` (of the values) per key."""

    __slots__ = ("mark", "key_marks", "marks")

    def __init__(self, mark: Mark):
        super().__init__()
        self.mark = mark
        self.key_marks: dict[Any, Mark] = {}
        self.marks: dict[Any, Mark] = {}


class YList(list[Any]):
    """A sequence with ``mark`` (itself) and ``marks`` (of each item)."""

    __slots__ = ("mark", "marks")

    def __init__(self, mark: Mark):
        super().__init__()
        self.mark = mark
        self.marks: list[Mark] = []


def key_path(parts: tuple[Any, ...]) -> str:
    """``root.sequence.children[2]`` from linked ``(parent, key)`` parts (built on errors only)."""
    keys = []
    while parts:
        parts, key = parts
        keys.append(f"[{key}]" if isinstance(key, int) and not isinstance(key, bool) else f".{key}")
    return "".join(reversed(keys)).lstrip(".")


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
        ``(document, diagnostics)``; ``document`` is ``None`` when the YAML did not parse or
        passed a bound.
    """
    from tracer_bt.loader.yamlbuild import Composer, LimitError  # it builds these types

    diagnostics: list[Diagnostic] = []
    composer = Composer(file, diagnostics)
    try:
        composer.run(yaml.parse(text, Loader=_Parser))
    except yaml.YAMLError as exc:
        return None, [_tab_diagnostic(text, file) or _syntax_diagnostic(file, exc)]
    except LimitError as exc:
        return None, [*diagnostics, exc.diagnostic]
    if composer.document is None:  # no value, or only `null` / `~`
        return None, [
            Diagnostic(file, 1, 1, "", "the file is empty", "a tree needs 'tree:' and 'root:'")
        ]
    return composer.document, diagnostics
