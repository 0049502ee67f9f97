"""JSON Schema (draft 2020-12) of tree files, generated from :mod:`tracer_bt.loader.schema`.

Editors (VS Code's YAML extension, JetBrains) use it for completion and red squiggles while a
tree is written; the loader stays the authority (skill params, expressions and keys are checked
there). Regenerate after changing the node table::

    python -m tracer_bt.loader.jsonschema          # writes tracer_bt/schema.json
    python -m tracer_bt.loader.jsonschema --check  # exit 1 when the file is stale
"""

from __future__ import annotations

import json
import pathlib
import sys
from collections.abc import Mapping
from typing import Any

from tracer_bt.loader.schema import DECLARATION_FIELDS, FILE_FIELDS, NODE_KINDS, TASK_FIELDS, Field

__all__ = ["SCHEMA_PATH", "generate_schema", "main", "schema_text"]

SCHEMA_PATH = pathlib.Path(__file__).resolve().parent.parent / "schema.json"
_NODE = {"$ref": "#/$defs/node"}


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


def generate_schema() -> dict[str, Any]:
    """The schema as a dict (deterministic: same table, same output)."""
    kinds = {
        kind: {
            "type": "object",
            "properties": {kind: _object(fields)},
            "required": [kind],
            "additionalProperties": False,
        }
        for kind, fields in NODE_KINDS.items()
    }
    declaration = _object(DECLARATION_FIELDS)
    top = _object(FILE_FIELDS)
    top["properties"]["params"] = {
        "type": "object",
        "additionalProperties": {"$ref": "#/$defs/declaration"},
    }
    top["properties"]["blackboard"] = {
        "type": "object",
        "additionalProperties": {"$ref": "#/$defs/declaration"},
    }
    top["properties"]["task"] = _object(TASK_FIELDS)
    top["properties"]["tree"]["pattern"] = "^[A-Za-z_][A-Za-z0-9_]*$"
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://tracer-bt.dev/schema/tree.json",
        "title": "tracer-bt tree file",
        "description": "A behaviour tree for tracer-bt (docs/trees.md).",
        **top,
        "$defs": {
            "node": {"oneOf": [{"$ref": f"#/$defs/{kind}"} for kind in NODE_KINDS]},
            "declaration": declaration,
            **kinds,
        },
    }


def schema_text() -> str:
    """The schema as the committed file holds it (sorted keys off, 2-space indent, newline)."""
    return json.dumps(generate_schema(), indent=2) + "\n"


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
