"""The node kinds of a tree file and their fields: one table for the builder and the JSON Schema.

docs/trees.md is the human side of this table; :mod:`tracer_bt.loader.jsonschema` turns it into
``tracer_bt/schema.json`` for editors. Keeping both generated from here means a field cannot be
accepted by the loader yet missing from the schema, or the reverse.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from tracer_bt.blackboard import KEY_TYPES
from tracer_bt.tacot.layer import LAYER_KINDS

__all__ = ["FILE_FIELDS", "NODE_KINDS", "DECLARATION_FIELDS", "TASK_FIELDS", "Field", "REQUIRED"]

REQUIRED: Any = object()  # marker: a field without a default


@dataclass(frozen=True)
class Field:
    """One field of a node kind.

    ``type`` is one of: ``bool``, ``int``, ``float``, ``str``, ``choice`` (one of ``choices``),
    ``node``, ``nodes`` (a list of nodes), ``expr`` (an expression string), ``expr_or_node``,
    ``strings`` (a non-empty list of strings), ``mapping``, ``any``.
    """

    type: str
    default: Any = REQUIRED
    choices: tuple[str, ...] = ()
    minimum: float | None = None  # inclusive for int, exclusive for float
    doc: str = ""

    @property
    def required(self) -> bool:
        return self.default is REQUIRED


_NAME = Field("str", None, doc="unique among siblings; defaults to a name derived from the kind")
_CHILDREN = Field("nodes", doc="the child nodes, ticked in order")
_CHILD = Field("node", doc="the decorated node")

NODE_KINDS: Mapping[str, Mapping[str, Field]] = {
    "sequence": {
        "name": _NAME,
        "memory": Field("bool", doc="resume at the running child (true) or restart each tick"),
        "children": _CHILDREN,
    },
    "selector": {
        "name": _NAME,
        "memory": Field(
            "bool", doc="resume at the running child (true) or re-check from the first"
        ),
        "children": _CHILDREN,
    },
    "parallel": {
        "name": _NAME,
        "policy": Field(
            "choice",
            choices=("success_on_all", "success_on_one"),
            doc="succeed when all children succeed, or when one does",
        ),
        "synchronise": Field(
            "bool", True, doc="with success_on_all: stop ticking finished children"
        ),
        "children": _CHILDREN,
    },
    "layer": {
        "name": _NAME,
        "kind": Field(
            "choice", choices=LAYER_KINDS, doc="the TA-CoT layer this composite stands for"
        ),
        "composite": Field(
            "choice",
            "sequence",
            choices=("sequence", "selector"),
            doc="tick the children as a sequence or as a selector",
        ),
        "memory": Field("bool", True, doc="resume at the running child (true) or restart"),
        "children": _CHILDREN,
    },
    "gate": {
        "name": _NAME,
        "condition": Field("expr_or_node", doc="accept when it succeeds, reject when it fails"),
        "branch": Field("node", doc="ticked only once the gate accepted"),
    },
    "feedback": {
        "name": _NAME,
        "verify": Field("expr_or_node", doc="the target state; success skips or ends the acts"),
        "act": Field("node", doc="the action that moves towards the target"),
        "max_attempts": Field("int", 3, minimum=1, doc="acts allowed before the node fails"),
    },
    "ask": {
        "name": _NAME,
        "question": Field("str", doc="the question put to the VLM about the object in view"),
        "answers": Field("strings", doc="the answers the tree accepts"),
        "key": Field("str", doc="a declared blackboard key that receives the answer"),
    },
    "check": {
        "name": _NAME,
        "expr": Field("expr", doc="a condition over blackboard keys (docs/trees.md, Expressions)"),
    },
    "skill": {
        "name": _NAME,
        "skill": Field("str", doc="a registered skill name (tracer-bt skills lists them)"),
        "params": Field("mapping", {}, doc="the skill's parameters, typed by its Params dataclass"),
    },
    "subtree": {
        "name": _NAME,
        "tree": Field("str", doc="an installed tree's name, or a path relative to this file"),
        "params": Field("mapping", {}, doc="values for the included tree's params"),
    },
    "retry": {"name": _NAME, "attempts": Field("int", minimum=1), "child": _CHILD},
    "timeout": {"name": _NAME, "seconds": Field("float", minimum=0.0), "child": _CHILD},
    "inverter": {"name": _NAME, "child": _CHILD},
    "oneshot": {
        "name": _NAME,
        "child": _CHILD,
        "policy": Field(
            "choice", "on_completion", choices=("on_completion", "on_successful_completion")
        ),
    },
}

#: Top-level keys of a tree file.
FILE_FIELDS: Mapping[str, Field] = {
    "tree": Field("str", doc="the tree's name (an identifier)"),
    "description": Field("str", ""),
    "params": Field("mapping", {}, doc="parameters a parent may pass with subtree"),
    "blackboard": Field("mapping", {}, doc="every key the tree reads or writes"),
    "task": Field("mapping", None, doc="what `tracer-bt run` builds and measures"),
    "faults": Field("strings", [], doc="faults `tracer-bt run` injects: KIND[=VALUE][@T] each"),
    "root": Field("node"),
}

#: Fields of one ``params`` or ``blackboard`` declaration.
DECLARATION_FIELDS: Mapping[str, Field] = {
    "type": Field("choice", "any", choices=tuple(KEY_TYPES)),
    "default": Field(
        "any", None, doc="a blackboard default (null when absent); a param without one is required"
    ),
    "enum": Field("any", None, doc="the allowed values"),
    "description": Field("str", ""),
}

#: Fields of ``task``.
TASK_FIELDS: Mapping[str, Field] = {
    "object": Field("str", None, doc="the AGDDO15 object the simulator builds by default"),
    "success": Field("str", None, doc="the world measure that decides pass / fail"),
}
