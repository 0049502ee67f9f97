"""Type-checking a skill's YAML ``params`` against its ``Params`` dataclass, at load time.

A skill declares ``@dataclass class Params: arm: Literal["left", "right"] = "left"``; the YAML
values are checked against the annotations (str, int, float, bool, Literal, enums, Optional /
unions, list / tuple / Sequence, dict / Mapping, and ``Annotated[str, Names(...)]`` names of the
vocabulary such as :data:`~tracer_bt.vocabulary.Affordance`) and converted (a YAML list to a
tuple, a name to an enum member), so a wrong value fails when the tree loads, not mid-fold.
"""

from __future__ import annotations

import collections.abc
import dataclasses
import enum
import functools
import types
import typing
from typing import Any

from tracer_bt.errors import did_you_mean
from tracer_bt.loader.diagnostics import Collector
from tracer_bt.loader.fields import describe, yaml_bool_hint
from tracer_bt.loader.yamlpos import YMap
from tracer_bt.vocabulary import Names

__all__ = ["build_params", "convert", "vocabulary_names"]


class _Mismatch(Exception):
    def __init__(self, expected: str, hint: str = ""):
        super().__init__(expected)
        self.expected = expected
        self.hint = hint


def _type_name(annotation: Any) -> str:
    if typing.get_origin(annotation) is typing.Annotated:
        return _type_name(typing.get_args(annotation)[0])
    if isinstance(annotation, type):
        return annotation.__name__
    return str(annotation).replace("typing.", "")


def vocabulary_names(annotation: Any) -> Names | None:
    """The :class:`~tracer_bt.vocabulary.Names` of an ``Annotated[str, Names(...)]`` (else None)."""
    if typing.get_origin(annotation) is typing.Annotated:
        return next((m for m in annotation.__metadata__ if isinstance(m, Names)), None)
    return None


def convert(value: Any, annotation: Any) -> Any:
    """``value`` converted to ``annotation``; raises ``_Mismatch`` saying what was expected."""
    if annotation is Any or annotation is object:
        return value
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is typing.Annotated:
        converted = convert(value, args[0])
        vocabulary = vocabulary_names(annotation)
        if vocabulary is not None and converted not in vocabulary:
            allowed = f"one of the {vocabulary.kind}s ({', '.join(vocabulary.values)})"
            raise _Mismatch(allowed, vocabulary.problem(value)[1])
        return converted
    if origin is typing.Literal:
        if value in args and all(type(value) is type(a) or value != a for a in args):
            return value
        hint = did_you_mean(value, [str(a) for a in args]) if isinstance(value, str) else ""
        raise _Mismatch("one of [" + ", ".join(repr(a) for a in args) + "]", hint)
    if origin is typing.Union or origin is types.UnionType:
        if value is None and type(None) in args:
            return None
        expected = []
        for option in args:
            if option is type(None):
                continue
            try:
                return convert(value, option)
            except _Mismatch as exc:
                expected.append(exc.expected)
        raise _Mismatch(" or ".join(expected) + (" or null" if type(None) in args else ""))
    if isinstance(annotation, type) and issubclass(annotation, enum.Enum):
        for member in annotation:
            if value == member.value or value == member.name:
                return member
        names = [str(m.value) for m in annotation]
        hint = did_you_mean(value, names) if isinstance(value, str) else ""
        raise _Mismatch(f"one of {names}", hint)
    if origin in (list, tuple, collections.abc.Sequence) or annotation in (list, tuple):
        if not isinstance(value, list):
            raise _Mismatch(f"a list ({_type_name(annotation)})")
        if origin is tuple and args and args[-1] is not Ellipsis:
            if len(value) != len(args):
                raise _Mismatch(f"a list of {len(args)} items ({_type_name(annotation)})")
            return tuple(convert(v, a) for v, a in zip(value, args))
        item_type = args[0] if args else Any
        items = [convert(v, item_type) for v in value]
        return tuple(items) if (origin is tuple or annotation is tuple) else items
    if origin in (dict, collections.abc.Mapping) or annotation is dict:
        if not isinstance(value, dict):
            raise _Mismatch("a mapping")
        key_type, value_type = args if args else (Any, Any)
        return {convert(k, key_type): convert(v, value_type) for k, v in value.items()}
    if annotation is bool:
        if isinstance(value, bool):
            return value
        raise _Mismatch("true or false")
    if annotation is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise _Mismatch("an integer")
    if annotation is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        raise _Mismatch("a number")
    if annotation is str:
        if isinstance(value, str):
            return value
        raise _Mismatch("a string")
    if isinstance(annotation, type):
        if isinstance(value, annotation):
            return value
        raise _Mismatch(_type_name(annotation))
    return value  # an annotation this checker does not know: pass the value through


@functools.lru_cache(maxsize=1024)
def _hints(params_cls: type) -> dict[str, Any]:
    """The resolved annotations of a Params class (evaluating them is the costly part)."""
    return typing.get_type_hints(params_cls, include_extras=True)


def build_params(
    skill_name: str, params_cls: type, raw: YMap | dict[str, Any], path: str, out: Collector
) -> Any | None:
    """``params_cls(**converted raw)``, or ``None`` after reporting every problem to ``out``."""
    fields = {f.name: f for f in dataclasses.fields(params_cls) if f.init}
    try:
        hints = _hints(params_cls)
    except Exception as exc:  # noqa: BLE001 - a broken annotation in the skill's code
        out.error(
            getattr(raw, "mark", None),
            path,
            f"skill {skill_name!r}: cannot read its Params annotations: {exc}",
        )
        return None
    key_marks = getattr(raw, "key_marks", {})
    marks = getattr(raw, "marks", {})
    ok = True
    values: dict[str, Any] = {}
    for key, value in raw.items():
        where = f"{path}.{key}"
        if key not in fields:
            hint = did_you_mean(str(key), fields) or (
                f"its parameters: {', '.join(fields)}" if fields else "it takes no parameters"
            )
            out.error(
                key_marks.get(key), where, f"skill {skill_name!r} has no parameter {key!r}", hint
            )
            ok = False
            continue
        annotation = hints.get(key, Any)
        try:
            values[key] = convert(value, annotation)
        except _Mismatch as exc:
            hint = exc.hint or yaml_bool_hint(value, marks.get(key))
            message = f"expected {exc.expected} ({_type_name(annotation)}), got {describe(value)}"
            out.error(marks.get(key), where, message, hint)
            ok = False
    for name, spec in fields.items():
        no_default = (
            spec.default is dataclasses.MISSING and spec.default_factory is dataclasses.MISSING
        )
        if no_default and name not in raw:
            expected = _type_name(hints.get(name, Any))
            message = f"skill {skill_name!r} needs the parameter {name!r} ({expected})"
            out.error(getattr(raw, "mark", None), path, message)
            ok = False
    if not ok:
        return None
    try:
        return params_cls(**values)
    except Exception as exc:  # noqa: BLE001 - the skill's own validation (__post_init__)
        out.error(
            getattr(raw, "mark", None), path, f"skill {skill_name!r} rejected its params: {exc}"
        )
        return None
