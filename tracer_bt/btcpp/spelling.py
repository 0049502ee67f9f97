"""How tracer-bt's node kinds, fields and values are spelled in BehaviorTree.CPP v4 XML.

One table for both directions (:mod:`tracer_bt.btcpp.export`, :mod:`tracer_bt.btcpp.importer`),
so that a spelling cannot be written one way and read another. BT.CPP ports are strings;
attributes that BT.CPP's own nodes do not declare start with ``_`` (BT.CPP ignores those), and
tree-level data without a BT.CPP equivalent (description, task, blackboard declarations) rides
on ``<BehaviorTree>`` as ``_``-prefixed attributes, JSON where it is structured.
"""

from __future__ import annotations

import json
from typing import Any

import yaml

__all__ = [
    "BTCPP_TYPES",
    "CUSTOM",
    "MEMORY_TAGS",
    "btcpp_type",
    "decode",
    "encode",
]

#: (kind, memory) -> tag, for the composites whose BT.CPP node depends on ``memory``.
MEMORY_TAGS: dict[tuple[str, bool], str] = {
    ("sequence", True): "Sequence",
    ("sequence", False): "ReactiveSequence",
    ("selector", True): "Fallback",
    ("selector", False): "ReactiveFallback",
}

#: tracer-bt node kinds that are custom BT.CPP nodes: kind -> (tag, TreeNodesModel category).
CUSTOM: dict[str, tuple[str, str]] = {
    "layer": ("Layer", "Control"),
    "gate": ("Gate", "Control"),
    "feedback": ("Feedback", "Control"),
    "ask": ("Ask", "Action"),
    "check": ("Check", "Condition"),
}

#: Field types of the loader's schema and Python annotations -> BT.CPP port type spellings.
BTCPP_TYPES: dict[str, str] = {
    "str": "std::string",
    "expr": "std::string",
    "choice": "std::string",
    "float": "double",
    "int": "int",
    "bool": "bool",
    "strings": "std::vector<std::string>",
}


def btcpp_type(type_name: str) -> str:
    """The BT.CPP spelling of a field or annotation type (``"float"`` -> ``"double"``)."""
    if type_name in BTCPP_TYPES:
        return BTCPP_TYPES[type_name]
    lowered = type_name.lower()
    if lowered.startswith(("tuple[float", "list[float", "tuple[int", "list[int")):
        return "std::vector<double>"
    if lowered.startswith(("tuple[str", "list[str")):
        return "std::vector<std::string>"
    if "|" in type_name:  # "float | None": the first concrete member
        return btcpp_type(type_name.split("|")[0].strip())
    return "std::string"


def encode(value: Any, as_list: bool = False) -> str:
    """A port's text: ``true``/``false``, numbers as written, string lists ``;``-separated
    (BT.CPP's convention) when ``as_list``, other lists and mappings as JSON.
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, list | tuple):
        if as_list and all(isinstance(v, str) and ";" not in v for v in value):
            return ";".join(value)
        return json.dumps(list(value))
    if isinstance(value, dict):
        return json.dumps(value)
    return str(value)


def decode(text: str, type_name: str) -> Any:
    """A port's value from its text, read as ``type_name`` (a schema field type or annotation).

    Strings stay strings (``"3"`` for a ``str`` field is ``"3"``); everything else is read as
    YAML (JSON is YAML), so numbers, booleans, lists and mappings come back typed.
    """
    if type_name in ("str", "expr", "choice"):
        return text
    if type_name == "strings":
        return text.split(";") if not text.startswith("[") else json.loads(text)
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text
