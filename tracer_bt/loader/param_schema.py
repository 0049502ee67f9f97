"""JSON Schema of a skill's ``params`` (from its ``Params`` dataclass) and of a subtree's.

The same annotations that :mod:`tracer_bt.loader.params` checks at load time become, for an
editor, a property per field with its type, its allowed values (``Literal``, enums and the
vocabulary's names such as :data:`~tracer_bt.vocabulary.Affordance`), its default and its
docstring entry, so yaml-language-server completes a skill's parameters and flags a wrong one
while the tree is typed. A ``$param`` reference is accepted wherever a value is (a subtree's
parameter fills it in when the tree loads). A ``subtree`` of an installed tree gets the
same for the params that tree declares (type, enum, default, description).
"""

from __future__ import annotations

import collections.abc
import dataclasses
import enum
import pathlib
import types
import typing
from collections.abc import Mapping
from typing import Any

import yaml

from tracer_bt.loader.params import vocabulary_names
from tracer_bt.vocabulary import Names

__all__ = [
    "PARAM_REFERENCE",
    "REFERENCE",
    "annotation_schema",
    "names_schema",
    "params_schema",
    "tree_params_schema",
]

#: A value written as ``$name`` / ``${name}`` (or holding one): a tree param substituted at load.
PARAM_REFERENCE: dict[str, Any] = {
    "type": "string",
    "pattern": r"\$",
    "description": "a tree parameter ($name), substituted when the tree loads",
}
#: Where the schema keeps :data:`PARAM_REFERENCE`.
REFERENCE: dict[str, Any] = {"$ref": "#/$defs/param_reference"}


def names_schema(names: Names, descriptions: Mapping[str, str] | None = None) -> dict[str, Any]:
    """The schema of one vocabulary (kept once under ``$defs/names/<kind>`` and referenced).

    ``descriptions`` (name -> text) become ``enumDescriptions``, which editors show beside each
    completion (validators ignore the keyword).
    """
    out: dict[str, Any] = {"type": "string", "enum": list(names.values)}
    out["description"] = f"one of the {names.kind}s"
    if descriptions:
        out["enumDescriptions"] = [descriptions.get(v, "") for v in names.values]
    return out


def annotation_schema(annotation: Any, names: dict[str, Names] | None = None) -> dict[str, Any]:
    """The JSON Schema of the values :func:`tracer_bt.loader.params.convert` accepts.

    Args:
        annotation: a ``Params`` field's annotation (extras kept).
        names: when given, vocabularies are collected here by kind and referenced as
            ``#/$defs/names/<kind>`` instead of being written out at each use.
    """
    if annotation is Any or annotation is object:
        return {}
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    vocabulary = vocabulary_names(annotation)
    if vocabulary is not None:
        if names is None or names.setdefault(vocabulary.kind, vocabulary) != vocabulary:
            return names_schema(vocabulary)  # not collected, or another list of the same kind
        return {"$ref": f"#/$defs/names/{vocabulary.kind}"}
    if origin is typing.Annotated:
        return annotation_schema(args[0], names)
    if origin is typing.Literal:
        return {"enum": list(args)}
    if origin is typing.Union or origin is types.UnionType:
        options = [annotation_schema(a, names) for a in args if a is not type(None)]
        if type(None) in args:
            options.append({"type": "null"})
        return options[0] if len(options) == 1 else {"anyOf": options}
    if isinstance(annotation, type) and issubclass(annotation, enum.Enum):
        return {"enum": [m.value for m in annotation]}
    if origin in (list, tuple, collections.abc.Sequence) or annotation in (list, tuple):
        if origin is tuple and args and args[-1] is not Ellipsis:
            n = len(args)
            items = [annotation_schema(a, names) for a in args]
            return {"type": "array", "prefixItems": items, "minItems": n, "maxItems": n}
        return {"type": "array", "items": annotation_schema(args[0], names) if args else {}}
    if origin in (dict, collections.abc.Mapping) or annotation is dict:
        return {
            "type": "object",
            "additionalProperties": annotation_schema(args[1]) if args else {},
        }
    simple = {bool: "boolean", int: "integer", float: "number", str: "string"}
    if annotation in simple:
        return {"type": simple[annotation]}
    return {}  # an annotation the loader passes through unchecked


def _json_default(value: Any) -> tuple[bool, Any]:
    """``(True, value as JSON)`` for a default an editor can show; ``(False, None)`` otherwise."""
    if isinstance(value, enum.Enum):
        value = value.value
    if isinstance(value, tuple):
        value = list(value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return True, value
    if isinstance(value, list) and all(_json_default(v)[0] for v in value):
        return True, [_json_default(v)[1] for v in value]
    return False, None


def params_schema(params_cls: type, names: dict[str, Names] | None = None) -> dict[str, Any]:
    """The schema of a ``params`` mapping for ``params_cls`` (no unknown keys, required ones).

    Args:
        params_cls: a skill's ``Params`` dataclass.
        names: collects the vocabularies its fields use (see :func:`annotation_schema`).
    """
    from tracer_bt.registry import param_docs  # noqa: PLC0415 - the registry loads plug-ins

    hints = typing.get_type_hints(params_cls, include_extras=True)
    docs = param_docs(params_cls)
    properties: dict[str, Any] = {}
    required: list[str] = []
    for f in dataclasses.fields(params_cls):
        if not f.init:
            continue
        typed = annotation_schema(hints.get(f.name, Any), names)
        # a plain string already accepts a "$param"; anything else needs the reference beside it
        prop: dict[str, Any] = (
            dict(typed) if typed in ({}, {"type": "string"}) else {"anyOf": [typed, REFERENCE]}
        )
        if docs.get(f.name):
            prop["description"] = docs[f.name]
        if f.default is not dataclasses.MISSING:
            ok, value = _json_default(f.default)
        elif f.default_factory is not dataclasses.MISSING:
            ok, value = _json_default(f.default_factory())
        else:
            ok, value = False, None
            required.append(f.name)
        if ok:
            prop["default"] = value
        properties[f.name] = prop
    out: dict[str, Any] = {
        "type": "object",
        "properties": properties,
        "additionalProperties": False,
    }
    if required:
        out["required"] = required
    summary = (params_cls.__dict__.get("__doc__") or "").strip().split("\n\n", 1)[0]
    if summary and not summary.startswith(f"{params_cls.__name__}("):
        out["description"] = " ".join(summary.split())
    return out


_JSON_TYPES = {"str": "string", "int": "integer", "float": "number", "bool": "boolean"}
_JSON_TYPES.update(list="array", dict="object")


def tree_params_schema(path: pathlib.Path) -> dict[str, Any] | None:
    """The schema of a tree file's ``params`` declarations (None: not a readable tree file)."""
    try:
        document = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError):
        return None
    if not isinstance(document, dict) or "root" not in document:
        return None
    declared = document.get("params")
    declared = declared if isinstance(declared, dict) else {}
    properties: dict[str, Any] = {}
    for name, spec in declared.items():
        spec = spec if isinstance(spec, dict) else {}
        typed: dict[str, Any] = {}
        if spec.get("type") in _JSON_TYPES:
            typed["type"] = _JSON_TYPES[spec["type"]]
        if isinstance(spec.get("enum"), list):
            typed["enum"] = spec["enum"]
        prop: dict[str, Any] = {"anyOf": [typed, REFERENCE]} if typed else {}
        for key in ("description", "default"):
            if key in spec:
                prop[key] = spec[key]
        properties[str(name)] = prop
    out: dict[str, Any] = {"type": "object", "properties": properties}
    out["additionalProperties"] = False
    required = [str(name) for name, spec in declared.items() if "default" not in (spec or {})]
    if required:
        out["required"] = required
    return out
