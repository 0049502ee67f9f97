"""``$param`` substitution in a tree's nodes, from the values its parent (or the caller) passed.

A whole value ``$arm`` becomes the parameter's value with its type (so ``params: {arm: $arm}``
passes a typed value on); ``$arm`` or ``${arm}`` inside a longer string is replaced by its
text; ``$$`` writes a literal ``$``. Returns a copy: a subtree file is parsed once and bound
once per include with different values.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

from tracer_bt.errors import did_you_mean
from tracer_bt.loader.diagnostics import Collector
from tracer_bt.loader.yamlpos import Mark, YList, YMap

__all__ = ["substitute"]

_WHOLE = re.compile(r"^\$(?:\{(\w+)\}|(\w+))$")
_PART = re.compile(r"\$(?:(\$)|\{(\w+)\}|(\w+))")


def _text(value: str, params: Mapping[str, Any], mark: Mark, path: str, out: Collector) -> Any:
    whole = _WHOLE.match(value)
    if whole:
        name = whole.group(1) or whole.group(2)
        if name in params:
            return params[name]
    if "$" not in value:
        return value

    def replace(match: re.Match[str]) -> str:
        if match.group(1):
            return "$"
        name = match.group(2) or match.group(3)
        if name not in params:
            hint = did_you_mean(name, params) or (
                f"declared params: {', '.join(params)}"
                if params
                else "this tree declares no params"
            )
            out.error(mark, path, f"unknown param ${name}", hint)
            return match.group(0)
        return str(params[name])

    return _PART.sub(replace, value)


def substitute(value: Any, params: Mapping[str, Any], mark: Mark, path: str, out: Collector) -> Any:
    """A copy of ``value`` with every ``$param`` in its strings replaced (keys untouched)."""
    if isinstance(value, str):
        return _text(value, params, mark, path, out)
    if isinstance(value, YMap):
        copy = YMap(value.mark)
        copy.key_marks = value.key_marks
        copy.marks = value.marks
        for key, item in value.items():
            copy[key] = substitute(item, params, value.marks[key], f"{path}.{key}", out)
        return copy
    if isinstance(value, YList):
        items = YList(value.mark)
        items.marks = value.marks
        for i, item in enumerate(value):
            items.append(substitute(item, params, value.marks[i], f"{path}[{i}]", out))
        return items
    return value
