"""JSON Schema (draft 2020-12) of tree files, generated from the loader's tables.

Editors (VS Code's YAML extension, JetBrains, any yaml-language-server client) use it for
completion and red squiggles while a tree is typed: the node kinds and their fields
(:mod:`tracer_bt.loader.schema`), the registered skills with each skill's own ``params``
(:mod:`tracer_bt.loader.param_schema`), the vocabulary's objects, measures, affordances and VLM
topics (:mod:`tracer_bt.vocabulary`: the blackboard keys an ``ask`` writes, with their allowed
answers) and the installed trees a ``subtree`` may name, with their params
(:mod:`tracer_bt.loader.schema_parts` builds those pieces). Every node kind is a property of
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
import sys
from collections.abc import Mapping
from typing import Any

from tracer_bt.loader.param_schema import PARAM_REFERENCE, names_schema
from tracer_bt.loader.schema import DECLARATION_FIELDS, FILE_FIELDS, NODE_KINDS
from tracer_bt.loader.schema_parts import (
    DESCRIPTIONS,
    IDENTIFIER,
    VOCABULARIES,
    ask_node,
    blackboard,
    object_schema,
    skill_node,
    subtree_node,
    task,
)
from tracer_bt.loader.skills import default_skills
from tracer_bt.skill import Skill

__all__ = ["SCHEMA_PATH", "generate_schema", "main", "schema_text", "shipped_skills"]

SCHEMA_PATH = pathlib.Path(__file__).resolve().parent.parent / "schema.json"


def shipped_skills() -> dict[str, type[Skill[Any]]]:
    """The skills tracer-bt itself ships: what the committed ``schema.json`` enumerates.

    Skills of other packages (installed plug-ins, a test's decorated classes) are left out, so
    the committed file does not depend on what else is installed; ``tracer-bt schema`` adds them.
    """
    return {
        name: cls
        for name, cls in sorted(default_skills().items())
        if cls.__module__.split(".")[0] == "tracer_bt"
    }


def generate_schema(skills: Mapping[str, type[Skill[Any]]] | None = None) -> dict[str, Any]:
    """The schema as a dict (deterministic: same tables and skills, same output).

    Args:
        skills: the skills to enumerate, by name; default :func:`shipped_skills`.
    """
    skills = dict(sorted((shipped_skills() if skills is None else skills).items()))
    kinds = {kind: object_schema(fields) for kind, fields in NODE_KINDS.items()}
    skill_params: dict[str, Any] = {}
    names = {n.kind: n for n in VOCABULARIES}
    kinds["skill"] = skill_node(skills, skill_params, names)
    kinds["ask"] = ask_node()
    kinds["subtree"] = subtree_node()
    node = {
        "type": "object",
        "description": "one node: a single key naming its kind (docs/trees.md)",
        "properties": {kind: {"$ref": f"#/$defs/{kind}"} for kind in NODE_KINDS},
        "additionalProperties": False,
        "minProperties": 1,
        "maxProperties": 1,
    }
    top = object_schema(FILE_FIELDS)
    top["properties"]["params"] = {
        "type": "object",
        "additionalProperties": {"$ref": "#/$defs/declaration"},
    }
    top["properties"]["blackboard"] = blackboard()
    top["properties"]["task"] = task()
    top["properties"]["tree"]["pattern"] = IDENTIFIER.pattern
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://tracer-bt.dev/schema/tree.json",
        "title": "tracer-bt tree file",
        "description": "A behaviour tree for tracer-bt (docs/trees.md).",
        **top,
        "$defs": {
            "node": node,
            "declaration": object_schema(DECLARATION_FIELDS),
            "param_reference": PARAM_REFERENCE,
            "names": {
                kind: names_schema(n, DESCRIPTIONS.get(kind)) for kind, n in sorted(names.items())
            },
            "skill_params": skill_params,
            **kinds,
        },
    }


def schema_text(skills: Mapping[str, type[Skill[Any]]] | None = None) -> str:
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
