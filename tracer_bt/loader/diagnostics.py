"""Collecting every problem of a tree file (and the files it includes) before raising once."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from tracer_bt.errors import Diagnostic
from tracer_bt.loader.yamlpos import Mark

__all__ = ["Collector"]

_NOWHERE = Mark(0, 0)


@dataclass
class Collector:
    """The diagnostics of one load; ``file`` is the file being read right now."""

    file: str
    diagnostics: list[Diagnostic] = field(default_factory=list)

    def error(
        self, mark: Mark | None, path: str, message: str, hint: str = "", *, file: str = ""
    ) -> None:
        """Record a problem at ``mark`` (``None``: unknown) of ``file`` (default: current)."""
        mark = mark or _NOWHERE
        where = file or self.file
        self.diagnostics.append(Diagnostic(where, mark.line, mark.column, path, message, hint))

    def extend(self, diagnostics: list[Diagnostic]) -> None:
        self.diagnostics.extend(diagnostics)

    def unique(self) -> list[Diagnostic]:
        """The diagnostics without repeats, in order.

        A subtree included twice reports a problem once, at its first include site.
        """
        seen: set[tuple[Any, ...]] = set()
        kept: list[Diagnostic] = []
        for d in self.diagnostics:
            key = (d.file, d.line, d.column, d.key_path, d.message)
            if key not in seen:
                seen.add(key)
                kept.append(d)
        return kept
