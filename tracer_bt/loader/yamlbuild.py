"""Building :class:`~tracer_bt.loader.yamlpos.YMap` / ``YList`` from libyaml's parser events.

Split from :mod:`tracer_bt.loader.yamlpos` (the value types and :func:`compose`) so that each
file holds one job. The build keeps its own stack instead of recursing, so no nesting reaches
Python's recursion limit, and counts values as it goes - an alias as the size of what it
repeats - so an alias bomb stops at :data:`~tracer_bt.loader.limits.MAX_YAML_VALUES` instead
of expanding. An alias shares the value it repeats: readers never mutate a composed document
(``substitute`` copies).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import yaml

from tracer_bt.errors import Diagnostic
from tracer_bt.loader.limits import (
    MAX_ALIAS_VALUES,
    MAX_INT_DIGITS,
    MAX_YAML_DEPTH,
    MAX_YAML_VALUES,
)
from tracer_bt.loader.yamlpos import Mark, YList, YMap, key_path

__all__ = ["Composer", "LimitError"]

_CONSTRUCTOR = yaml.constructor.SafeConstructor()
_RESOLVER = yaml.resolver.Resolver()
_TAGS: dict[tuple[str, Any], str] = {}
_STR = "tag:yaml.org,2002:str"
_INT = "tag:yaml.org,2002:int"
_NO_KEY = object()


class LimitError(Exception):
    """The file passed a bound, or a structural error ends the build: one diagnostic."""

    def __init__(self, diagnostic: Diagnostic):
        super().__init__(diagnostic.message)
        self.diagnostic = diagnostic


class _Frame:
    """An open collection: its value, path, anchor, expanded size and height."""

    __slots__ = ("value", "parts", "anchor", "size", "height", "key", "key_mark", "skip")

    def __init__(self, value: YMap | YList, parts: tuple[Any, ...], anchor: str | None):
        self.value = value
        self.parts = parts
        self.anchor = anchor
        self.size = 1  # values in it, itself included, aliases expanded
        self.height = 1  # nesting levels in it, itself included
        self.key: Any = _NO_KEY  # a mapping's key waiting for its value
        self.key_mark: Mark | None = None
        self.skip = False  # the waiting key was refused: drop its value


def _mark(event: Any) -> Mark:
    """The 1-based position of an event (libyaml always sets its start mark)."""
    return Mark(event.start_mark.line + 1, event.start_mark.column + 1)


def _scalar_tag(event: yaml.ScalarEvent) -> str:
    """The scalar's tag: explicit, or resolved from its text.

    Memoised: PyYAML resolves plain scalars in Python, and tree files repeat the same few
    (``true``, ``memory``, ``children`` ...) thousands of times.
    """
    if event.tag not in (None, "!"):
        return event.tag
    key = (event.value, event.implicit)
    tag = _TAGS.get(key)
    if tag is None:
        tag = str(_RESOLVER.resolve(yaml.ScalarNode, event.value, event.implicit))  # type: ignore[no-untyped-call]
        if len(_TAGS) < 50_000:
            _TAGS[key] = tag
    return tag


class Composer:
    """One file's build: feed :meth:`run` the events; read :attr:`document` and ``documents``.

    Problems that leave the document usable (a duplicate key, a huge integer) are appended to
    ``diagnostics``; ones that end the build raise :class:`LimitError`.
    """

    def __init__(self, file: str, diagnostics: list[Diagnostic]):
        self.file = file
        self.diagnostics = diagnostics
        self.stack: list[_Frame] = []
        self.anchors: dict[str, tuple[Any, Mark, int, int]] = {}  # value, mark, size, height
        self.values = 0
        self.aliased = 0
        self.document: Any = None
        self.documents = 0

    def run(self, events: Iterable[yaml.Event]) -> None:
        """Build from ``events`` (``yaml.parse``); raises what the parser raises, or LimitError."""
        for event in events:
            if isinstance(event, yaml.ScalarEvent):
                self._scalar(event)
            elif isinstance(event, yaml.CollectionStartEvent):
                mark = _mark(event)
                self._count(1, 1, mark)
                mapping = isinstance(event, yaml.MappingStartEvent)
                value: YMap | YList = YMap(mark) if mapping else YList(mark)
                self.stack.append(_Frame(value, self._parts(), event.anchor))
            elif isinstance(event, yaml.CollectionEndEvent):
                frame = self.stack.pop()
                value = frame.value
                if frame.anchor is not None:
                    self.anchors[frame.anchor] = (value, value.mark, frame.size, frame.height)
                self._add(value, value.mark, frame.size, frame.height)
            elif isinstance(event, yaml.AliasEvent):
                self._alias(event)
            elif isinstance(event, yaml.DocumentStartEvent):
                self.documents += 1
                if self.documents > 1:
                    raise self._stop(
                        _mark(event),
                        "YAML syntax error: expected a single document in the stream",
                        "a tree file holds one document: remove the extra '---'",
                    )

    # ------------------------------------------------------------------ helpers
    def _error(self, mark: Mark, parts: tuple[Any, ...], message: str, hint: str = "") -> None:
        where = key_path(parts)
        self.diagnostics.append(Diagnostic(self.file, mark.line, mark.column, where, message, hint))

    def _stop(self, mark: Mark, message: str, hint: str) -> LimitError:
        where = key_path(self._parts())
        return LimitError(Diagnostic(self.file, mark.line, mark.column, where, message, hint))

    def _parts(self) -> tuple[Any, ...]:
        """The path parts of the value about to be added (its parent's plus its key / index)."""
        if not self.stack:
            return ()
        top = self.stack[-1]
        if isinstance(top.value, YMap):
            return top.parts if top.key is _NO_KEY else (top.parts, top.key)
        return (top.parts, len(top.value))

    def _count(self, size: int, height: int, mark: Mark) -> None:
        self.values += size
        if self.values > MAX_YAML_VALUES:
            raise self._stop(
                mark,
                f"more than {MAX_YAML_VALUES} YAML values (aliases counted as expanded)",
                "a tree file this large is a mistake, or an alias bomb",
            )
        if len(self.stack) + height > MAX_YAML_DEPTH:
            raise self._stop(
                mark,
                f"YAML nested more than {MAX_YAML_DEPTH} levels deep",
                "flatten the file or split it into subtrees",
            )

    def _scalar(self, event: yaml.ScalarEvent) -> None:
        mark = _mark(event)._replace(style=event.style, raw=event.value)
        self._count(1, 0, mark)
        tag = _scalar_tag(event)
        value: Any = event.value
        if tag == _INT and len(event.value) > MAX_INT_DIGITS:
            message = f"an integer of {len(event.value)} characters; at most {MAX_INT_DIGITS}"
            self._error(mark, self._parts(), message)
        elif tag != _STR:
            node = yaml.ScalarNode(tag, event.value, style=event.style)
            try:
                value = _CONSTRUCTOR.yaml_constructors[tag](_CONSTRUCTOR, node)
            except (KeyError, ValueError, OverflowError, yaml.YAMLError):
                value = event.value  # an unusual tag: keep the text
        if event.anchor is not None:
            self.anchors[event.anchor] = (value, mark, 1, 0)
        self._add(value, mark, 1, 0)

    def _alias(self, event: yaml.AliasEvent) -> None:
        mark, name = _mark(event), event.anchor
        if name not in self.anchors:
            if any(frame.anchor == name for frame in self.stack):
                raise self._stop(
                    mark,
                    f"the alias *{name} repeats a collection that contains it (a cycle)",
                    "an alias can only repeat a value written before it",
                )
            raise self._stop(
                mark,
                f"YAML syntax error: found undefined alias {name!r}",
                "define the anchor (&name) before using the alias (*name)",
            )
        value, anchor_mark, size, height = self.anchors[name]
        self.aliased += size
        if self.aliased > MAX_ALIAS_VALUES:
            raise self._stop(
                mark,
                f"the aliases of this file repeat more than {MAX_ALIAS_VALUES} values",
                "a YAML alias bomb? write the values out, or use a subtree",
            )
        self._count(size, height, mark)
        self._add(value, anchor_mark if height else mark, size, height)

    def _add(self, value: Any, mark: Mark, size: int, height: int) -> None:
        """Put a finished value into the open collection (or make it the document)."""
        if not self.stack:
            self.document = value
            return
        top = self.stack[-1]
        top.size += size
        top.height = max(top.height, height + 1)
        if isinstance(top.value, YList):
            top.value.append(value)
            top.value.marks.append(mark)
        elif top.key is _NO_KEY:
            self._key(top, value, mark)
        else:
            key, top.key = top.key, _NO_KEY
            if top.skip:
                top.skip = False
                return
            top.value[key] = value
            top.value.marks[key] = mark
            top.value.key_marks[key] = top.key_mark or mark

    def _key(self, top: _Frame, key: Any, mark: Mark) -> None:
        assert isinstance(top.value, YMap)  # keys exist in mappings only
        top.key, top.key_mark = key, mark
        if not isinstance(key, (str, int, float, bool)) or key is None:
            self._error(mark, (top.parts, key), "a mapping key must be a plain scalar")
            top.skip = True
        elif key in top.value:
            first = top.value.key_marks[key]
            self._error(
                mark,
                (top.parts, key),
                f"duplicate key {key!r} (first written at line {first.line})",
                "YAML keeps only one of them: merge or rename them",
            )
            top.skip = True
