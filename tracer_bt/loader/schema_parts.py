"""The parts of the tree files' JSON Schema: field types and the node bodies that editors key on.

Each part says what yaml-language-server can complete at one place of a tree file: a skill
node's ``params`` keyed on its ``skill`` (``if``/``then``), an ``ask``'s answers keyed on its
topic, a ``subtree``'s params keyed on the tree, ``task.success`` keyed on ``task.object``,
the VLM topics offered as blackboard keys, and the vocabularies (objects, measures,
affordances) kept once under ``$defs/names``. :mod:`tracer_bt.loader.jsonschema` puts them
together.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

from tracer_bt.loader.param_schema import params_schema, tree_params_schema
from tracer_bt.loader.params import vocabulary_names
from tracer_bt.loader.resolve import list_trees
from tracer_bt.loader.schema import NODE_KINDS, TASK_FIELDS, Field
from tracer_bt.skill import Skill
from tracer_bt.vocabulary import (
    AFFORDANCE_SPECS,
    OBJECT_SPECS,
    TOPIC_SPECS,
    Affordance,
    MeasureName,
    Names,
    ObjectName,
)

__all__ = [
    "DESCRIPTIONS",
    "IDENTIFIER",
    "VOCABULARIES",
    "ask_node",
    "blackboard",
    "field_schema",
    "object_schema",
    "skill_node",
    "subtree_node",
    "task",
]

_NODE = {"$ref": "#/$defs/node"}
IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
#: What editors show beside each name of a vocabulary.
DESCRIPTIONS = {
    "object": {n: s.description for n, s in OBJECT_SPECS.items()},
    "affordance": {n: f"{s.role}: {s.description}" for n, s in AFFORDANCE_SPECS.items()},
}
#: The vocabularies every schema lists (a skill's own are added as its params use them).
VOCABULARIES: tuple[Names, ...] = tuple(
    names for t in (ObjectName, MeasureName, Affordance) if (names := vocabulary_names(t))
)


def field_schema(spec: Field) -> dict[str, Any]:
    kind = spec.type
    if kind in ("node",):
        out: dict[str, Any] = dict(_NODE)
    elif kind == "nodes":
        out = {"type": "array", "items": _NODE}
    elif kind == "expr":
        out = {"type": "string", "description": "an expression over blackboard keys"}
    elif kind == "expr_or_node":
        out = {"anyOf": [{"type": "string"}, _NODE]}
    elif kind == "strings":
        out = {"type": "array", "items": {"type": "string"}, "minItems": 1}
    elif kind == "choice":
        out = {"enum": list(spec.choices)}
    elif kind == "mapping":
        out = {"type": "object"}
    elif kind == "int":
        out = {"type": "integer"}
        if spec.minimum is not None:
            out["minimum"] = int(spec.minimum)
    elif kind == "float":
        out = {"type": "number"}
        if spec.minimum is not None:
            out["exclusiveMinimum"] = spec.minimum
    elif kind in ("bool", "str"):
        out = {"type": {"bool": "boolean", "str": "string"}[kind]}
    else:  # any
        out = {}
    if spec.doc and "description" not in out:
        out["description"] = spec.doc
    if not spec.required and spec.default is not None and kind not in ("mapping",):
        out["default"] = spec.default
    return out


def object_schema(fields: Mapping[str, Field], **extra: Any) -> dict[str, Any]:
    required = [name for name, spec in fields.items() if spec.required]
    out: dict[str, Any] = {
        "type": "object",
        "properties": {name: field_schema(spec) for name, spec in fields.items()},
        "additionalProperties": False,
    }
    if required:
        out["required"] = required
    out.update(extra)
    return out


def _pointer(name: str) -> str:
    """``name`` as one JSON Pointer segment (RFC 6901)."""
    return name.replace("~", "~0").replace("/", "~1")


def _keyed(key: str, value: str, then: dict[str, Any]) -> dict[str, Any]:
    """``if key == value then ...`` (how a skill's name selects its params schema)."""
    return {"if": {"properties": {key: {"const": value}}, "required": [key]}, "then": then}


def _suggest(names: Any, doc: str) -> dict[str, Any]:
    """Completion for a string that may also be something else (a path, a tree's own key)."""
    return {"anyOf": [{"enum": list(names)}, {"type": "string"}], "description": doc}


def _params_then(params: dict[str, Any], required: bool) -> dict[str, Any]:
    """The node's ``params`` follow ``params`` (and must be given when some are required)."""
    then: dict[str, Any] = {"properties": {"params": params}}
    if required:
        then["required"] = ["params"]
    return then


def skill_node(
    skills: Mapping[str, type[Skill[Any]]], defs: dict[str, Any], names: dict[str, Names]
) -> dict[str, Any]:
    body = object_schema(NODE_KINDS["skill"])
    body["properties"]["skill"] = {
        "enum": list(skills),
        "description": NODE_KINDS["skill"]["skill"].doc,
    }
    branches = []
    for name, cls in skills.items():
        try:
            schema = params_schema(cls.Params, names)
        except Exception:  # noqa: BLE001 - an unreadable annotation: the loader reports it
            schema = {"type": "object"}
        ref = f"#/$defs/skill_params/{_pointer(name)}"
        defs[name] = schema
        branches.append(_keyed("skill", name, _params_then({"$ref": ref}, "required" in schema)))
    if branches:
        body["allOf"] = branches
    return body


def ask_node() -> dict[str, Any]:
    """An ``ask`` whose key is a VLM topic completes (and checks) that topic's answers."""
    body = object_schema(NODE_KINDS["ask"])
    body["properties"]["key"] = _suggest(TOPIC_SPECS, NODE_KINDS["ask"]["key"].doc)
    body["allOf"] = [
        _keyed("key", name, {"properties": {"answers": {"items": {"enum": list(t.answers)}}}})
        for name, t in TOPIC_SPECS.items()
    ]
    return body


def blackboard() -> dict[str, Any]:
    """Declarations, with the VLM topics offered as keys (their answers as the allowed enum)."""
    topics = {
        name: {
            "allOf": [
                {"$ref": "#/$defs/declaration"},
                {
                    "properties": {
                        "enum": {"type": "array", "items": {"enum": list(t.answers)}},
                        "default": {"enum": [*t.answers, None]},
                    }
                },
            ],
            "description": f"VLM topic: {t.description} ({', '.join(t.answers)})",
        }
        for name, t in TOPIC_SPECS.items()
    }
    return {
        "type": "object",
        "properties": topics,
        "additionalProperties": {"$ref": "#/$defs/declaration"},
    }


def subtree_node() -> dict[str, Any]:
    """``subtree``: the installed trees' names, and each one's own ``params``."""
    body = object_schema(NODE_KINDS["subtree"])
    trees = {
        name: params
        for name, path in list_trees().items()
        if IDENTIFIER.match(name) and (params := tree_params_schema(path)) is not None
    }
    body["properties"]["tree"] = _suggest(trees, NODE_KINDS["subtree"]["tree"].doc)
    body["allOf"] = [
        _keyed("tree", name, _params_then(params, "required" in params))
        for name, params in trees.items()
    ]
    return body


def task() -> dict[str, Any]:
    """``task``: a vocabulary object and a measure that applies to it."""
    task = object_schema(TASK_FIELDS)
    for key, kind in (("object", "object"), ("success", "measure")):
        task["properties"][key] = {
            "$ref": f"#/$defs/names/{kind}",
            "description": TASK_FIELDS[key].doc,
        }
    task["allOf"] = [
        _keyed("object", name, {"properties": {"success": {"enum": list(spec.measures)}}})
        for name, spec in OBJECT_SPECS.items()
    ]
    return task
