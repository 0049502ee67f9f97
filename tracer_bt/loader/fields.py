"""Reading the fields of one mapping against a :mod:`~tracer_bt.loader.schema` table.

Unknown fields get a "did you mean", missing required ones are named, and scalars of the wrong
type say what was written; YAML's own surprises (``yes`` read as a boolean) are pointed out.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from tracer_bt.errors import did_you_mean
from tracer_bt.loader.diagnostics import Collector
from tracer_bt.loader.schema import Field
from tracer_bt.loader.yamlpos import Mark, YList, YMap

__all__ = ["MISSING", "describe", "quote_hint", "read_fields", "type_problem"]

MISSING: Any = object()  # a field that was absent or invalid (already reported)
_YAML_BOOLS = {"yes", "no", "on", "off", "y", "n"}


def join(path: str, key: object) -> str:
    """``path.key``, or ``key`` at the top level."""
    return f"{path}.{key}" if path else str(key)


def describe(value: Any) -> str:
    """A short description of a YAML value for messages: ``str 'abc'``, ``mapping``, ..."""
    if isinstance(value, dict):
        keys = [str(k) for k in list(value)[:10]] + (["..."] if len(value) > 10 else [])
        return f"a mapping with keys {keys}" if keys else "an empty mapping"
    if isinstance(value, list):
        text = repr([str(v) if isinstance(v, str) else v for v in value[:10]])
        text = text if len(value) <= 10 else text[:-1] + ", ...]"
        text = text if len(text) <= 40 else text[:36] + " ...]"
        return f"a list of {len(value)} item{'s' if len(value) != 1 else ''} {text}"
    if value is None:
        return "null"
    text = repr(value)  # a hostile file may hold a 5000-character scalar: keep messages short
    if len(text) > 60:
        text = f"{text[:50]}... ({len(str(value))} characters)"
    return f"{type(value).__name__} {text}"


def yaml_bool_hint(value: Any, mark: Mark | None) -> str:
    """The hint for an unquoted yes/no/on/off that YAML turned into a boolean."""
    if isinstance(value, bool) and mark is not None and (mark.raw or "").lower() in _YAML_BOOLS:
        return f"YAML reads unquoted {mark.raw} as a boolean: quote it, '{mark.raw}'"
    return ""


def quote_hint(value: Any, mark: Mark | None) -> str:
    """The hint for an expression YAML read as a boolean or a number (``expr: true``)."""
    if isinstance(value, bool | int | float) and mark is not None and mark.raw:
        kind = "a boolean" if isinstance(value, bool) else "a number"
        return f"YAML reads {mark.raw} as {kind}: quote it, '{mark.raw}'"
    return ""


def type_problem(spec: Field, value: Any) -> str | None:
    """What is wrong with ``value`` for ``spec`` (``None`` when it fits). Nodes are not checked."""
    kind = spec.type
    if kind in ("any", "node", "expr_or_node"):
        return None
    if kind == "bool":
        return None if isinstance(value, bool) else "expected true or false"
    if kind == "int":
        if not isinstance(value, int) or isinstance(value, bool):
            return "expected an integer"
        if spec.minimum is not None and value < spec.minimum:
            return f"expected an integer >= {spec.minimum:g}"
        return None
    if kind == "float":
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            return "expected a number"
        if spec.minimum is not None and value <= spec.minimum:
            return f"expected a number > {spec.minimum:g}"
        return None
    if kind in ("str", "expr"):
        return None if isinstance(value, str) else "expected a string"
    if kind == "choice":
        if value in spec.choices:
            return None
        return f"expected one of {list(spec.choices)}"
    if kind == "nodes":
        return None if isinstance(value, list) else "expected a list of nodes"
    if kind == "strings":
        ok = isinstance(value, list) and value and all(isinstance(v, str) for v in value)
        return None if ok else "expected a non-empty list of strings"
    if kind == "mapping":
        return None if isinstance(value, dict) else "expected a mapping"
    raise AssertionError(f"unknown field type {kind!r}")  # a bug in schema.py


def read_fields(
    table: Mapping[str, Field], value: YMap, path: str, out: Collector, what: str
) -> dict[str, Any]:
    """Check ``value``'s keys and scalar types against ``table``.

    Returns:
        every field of ``table``: its value, its default, or :data:`MISSING` after an error.
    """
    result: dict[str, Any] = {}
    suggested: set[str] = set()  # names offered as "did you mean": not reported missing too
    for key in value:
        if key not in table:
            close = did_you_mean(str(key), table)
            suggested |= {name for name in table if f"'{name}'" in close}
            hint = close or f"valid fields: {', '.join(table)}"
            out.error(
                value.key_marks[key], join(path, key), f"unknown field {key!r} of {what}", hint
            )
    for name, spec in table.items():
        if name not in value:
            if spec.required and name in suggested:
                result[name] = MISSING  # the misspelt key above already says it
            elif spec.required:
                out.error(value.mark, path, f"{what} needs the field {name!r}", spec.doc)
                result[name] = MISSING
            else:
                result[name] = spec.default
            continue
        item, mark = value[name], value.marks[name]
        problem = type_problem(spec, item)
        if problem:
            hint = yaml_bool_hint(item, mark)
            if not hint and spec.type == "strings" and isinstance(item, YList):
                for i, entry in enumerate(item):
                    hint = hint or yaml_bool_hint(entry, item.marks[i])
            if not hint and spec.type == "choice" and isinstance(item, str):
                hint = did_you_mean(item, spec.choices)
            if spec.type == "expr":
                hint = quote_hint(item, mark)
            if not hint and spec.type == "nodes" and isinstance(item, dict):
                hint = "children are a list: start each child's line with '- '"
            out.error(mark, join(path, name), f"{problem}, got {describe(item)}", hint)
            result[name] = MISSING
        else:
            result[name] = item
    return result
