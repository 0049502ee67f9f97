"""JSON Schema (draft 2020-12) of tree files, generated from the loader's tables.

Editors (VS Code's YAML extension, JetBrains, any yaml-language-server client) use it for
completion and red squiggles while a tree is typed: the node kinds and their fields
(:mod:`tracer_bt.loader.schema`), the registered skills with each skill's own ``params``
(:mod:`tracer_bt.loader.param_schema`), the vocabulary's objects, measures, affordances and VLM
topics (:mod:`tracer_bt.vocabulary`: the blackboard keys an ``ask`` writes, with their allowed
answers) and the installed trees a ``subtree`` may name. Every node kind is a property of
``node`` (not a ``oneOf``), so an error inside a node is reported at that node's field instead
of at ``root``. The loader stays the authority (expressions and declared keys are checked
there). Regenerate after changing a table or a shipped skill::

    python -m tracer_bt.loader.jsonschema          # writes tracer_bt/schema.json
    python -m tracer_bt.loader.jsonschema --check  # exit 1 when the file is stale
    tracer-bt schema -o schema.json                # with the installed plug-ins' skills too
"""

from __future__ import annotations

import json
import pathlib
import re
import sys
from collections.abc import Mapping
from typing import Any

from tracer_bt.loader.param_schema import (
    PARAM_REFERENCE,
    names_schema,
    params_schema,
    tree_params_schema,
)
from tracer_bt.loader.params import vocabulary_names
from tracer_bt.loader.resolve import list_trees
from tracer_bt.loader.schema import DECLARATION_FIELDS, FILE_FIELDS, NODE_KINDS, TASK_FIELDS, Field
from tracer_bt.loader.skills import default_skills
from tracer_bt.skill import Skill
from tracer_bt.vocabulary import (
    OBJECT_SPECS,
    TOPIC_SPECS,
    Affordance,
    MeasureName,
    Names,
    ObjectName,
)

__all__ = ["SCHEMA_PATH", "generate_schema", "main", "schema_text", "shipped_skills"]

SCHEMA_PATH = pathlib.Path(__file__).resolve().parent.parent / "schema.json"
_NODE = {"$ref": "#/$defs/node"}
_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
# The vocabularies every schema lists (a skill's own are added as its params use them).
_VOCABULARIES: tuple[Names, ...] = tuple(
    names for t in (ObjectName, MeasureName, Affordance) if (names := vocabulary_names(t))
)


def _field(spec: Field) -> dict[str, Any]:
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


def _object(fields: Mapping[str, Field], **extra: Any) -> dict[str, Any]:
    required = [name for name, spec in fields.items() if spec.required]
    out: dict[str, Any] = {
        "type": "object",
        "properties": {name: _field(spec) for name, spec in fields.items()},
        "additionalProperties": False,
    }
    if required:
        out["required"] = required
    out.update(extra)
    return out


def shipped_skills() -> dict[str, type[Skill]]:
    """The skills tracer-bt itself ships: what the committed ``schema.json`` enumerates.

    Skills of other packages (installed plug-ins, a test's decorated classes) are left out, so
    the committed file does not depend on what else is installed; ``tracer-bt schema`` adds them.
    """
    return {
        name: cls
        for name, cls in sorted(default_skills().items())
        if cls.__module__.split(".")[0] == "tracer_bt"
    }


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


def _skill_node(
    skills: Mapping[str, type[Skill]], defs: dict[str, Any], names: dict[str, Names]
) -> dict[str, Any]:
    body = _object(NODE_KINDS["skill"])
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


def _ask_node() -> dict[str, Any]:
    """An ``ask`` whose key is a VLM topic completes (and checks) that topic's answers."""
    body = _object(NODE_KINDS["ask"])
    body["properties"]["key"] = _suggest(TOPIC_SPECS, NODE_KINDS["ask"]["key"].doc)
    body["allOf"] = [
        _keyed("key", name, {"properties": {"answers": {"items": {"enum": list(t.answers)}}}})
        for name, t in TOPIC_SPECS.items()
    ]
    return body


def _blackboard() -> dict[str, Any]:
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


def _subtree_node() -> dict[str, Any]:
    """``subtree``: the installed trees' names, and each one's own ``params``."""
    body = _object(NODE_KINDS["subtree"])
    trees = {
        name: params
        for name, path in list_trees().items()
        if _IDENTIFIER.match(name) and (params := tree_params_schema(path)) is not None
    }
    body["properties"]["tree"] = _suggest(trees, NODE_KINDS["subtree"]["tree"].doc)
    body["allOf"] = [
        _keyed("tree", name, _params_then(params, "required" in params))
        for name, params in trees.items()
    ]
    return body


def _task() -> dict[str, Any]:
    """``task``: a vocabulary object and a measure that applies to it."""
    task = _object(TASK_FIELDS)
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


def generate_schema(skills: Mapping[str, type[Skill]] | None = None) -> dict[str, Any]:
    """The schema as a dict (deterministic: same tables and skills, same output).

    Args:
        skills: the skills to enumerate, by name; default :func:`shipped_skills`.
    """
    skills = dict(sorted((shipped_skills() if skills is None else skills).items()))
    kinds = {kind: _object(fields) for kind, fields in NODE_KINDS.items()}
    skill_params: dict[str, Any] = {}
    names = {n.kind: n for n in _VOCABULARIES}
    kinds["skill"] = _skill_node(skills, skill_params, names)
    kinds["ask"] = _ask_node()
    kinds["subtree"] = _subtree_node()
    node = {
        "type": "object",
        "description": "one node: a single key naming its kind (docs/trees.md)",
        "properties": {kind: {"$ref": f"#/$defs/{kind}"} for kind in NODE_KINDS},
        "additionalProperties": False,
        "minProperties": 1,
        "maxProperties": 1,
    }
    top = _object(FILE_FIELDS)
    top["properties"]["params"] = {
        "type": "object",
        "additionalProperties": {"$ref": "#/$defs/declaration"},
    }
    top["properties"]["blackboard"] = _blackboard()
    top["properties"]["task"] = _task()
    top["properties"]["tree"]["pattern"] = _IDENTIFIER.pattern
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://tracer-bt.dev/schema/tree.json",
        "title": "tracer-bt tree file",
        "description": "A behaviour tree for tracer-bt (docs/trees.md).",
        **top,
        "$defs": {
            "node": node,
            "declaration": _object(DECLARATION_FIELDS),
            "param_reference": PARAM_REFERENCE,
            "names": {kind: names_schema(n) for kind, n in sorted(names.items())},
            "skill_params": skill_params,
            **kinds,
        },
    }


def schema_text(skills: Mapping[str, type[Skill]] | None = None) -> str:
    """The schema as the committed file holds it (sorted keys off, 2-space indent, newline)."""
    return json.dumps(generate_schema(skills), indent=2) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Write (or with ``--check``, compare) ``tracer_bt/schema.json``."""
    args = sys.argv[1:] if argv is None else argv
    text = schema_text()
    if "--check" in args:
        current = SCHEMA_PATH.read_text() if SCHEMA_PATH.is_file() else ""
        if current != text:
            print(
                f"{SCHEMA_PATH} is stale: run python -m tracer_bt.loader.jsonschema",
                file=sys.stderr,
            )
            return 1
        return 0
    SCHEMA_PATH.write_text(text)
    print(f"wrote {SCHEMA_PATH}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
