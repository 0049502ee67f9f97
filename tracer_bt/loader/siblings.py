"""Sibling names: explicit duplicates are errors, derived duplicates get a suffix.

Node paths (``TA-CoT/structure layer/hood?``) key the journal, the renderers and the replay,
so siblings must have distinct names. A ``name`` the user wrote twice is a mistake to report;
two derived names that collide (two ``check: {expr: count > 1}``) are numbered instead
(``count > 1 (2)``), as docs/trees.md says.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import py_trees

from tracer_bt.loader.diagnostics import Collector
from tracer_bt.loader.yamlpos import Mark, YMap

__all__ = ["check_explicit_names", "explicit_name_mark", "number_derived_names"]


def explicit_name_mark(item: Any) -> Mark | None:
    """Where a node mapping sets ``name:`` itself (``None`` when its name is derived)."""
    if isinstance(item, YMap) and len(item) == 1:
        body = next(iter(item.values()))
        if isinstance(body, YMap) and isinstance(body.get("name"), str):
            return body.marks["name"]
    return None


def check_explicit_names(
    items: Sequence[Any],
    built: Sequence[py_trees.behaviour.Behaviour | None],
    path: str,
    out: Collector,
) -> set[str]:
    """Report every explicit name a sibling already used; return the explicit names."""
    explicit: dict[str, Mark] = {}
    for i, (item, child) in enumerate(zip(items, built)):
        mark = explicit_name_mark(item)
        if child is None or mark is None:
            continue
        first = explicit.get(child.name)
        if first is not None:
            out.error(
                mark,
                f"{path}.children[{i}]",
                f"duplicate sibling name {child.name!r} (first at line {first.line})",
                "sibling names must be unique: rename one",
            )
        explicit[child.name] = mark
    return set(explicit)


def number_derived_names(
    items: Sequence[Any], built: Sequence[py_trees.behaviour.Behaviour], explicit: set[str]
) -> None:
    """Suffix ``(2)``, ``(3)``, ... to derived names that an earlier sibling already has."""
    seen = set(explicit)
    for item, child in zip(items, built):
        if explicit_name_mark(item) is None and child.name in seen:
            k = 2
            while f"{child.name} ({k})" in seen:
                k += 1
            child.name = f"{child.name} ({k})"
        seen.add(child.name)
