"""Export a tree as BehaviorTree.CPP v4 XML, the format Groot2 opens and edits.

py_trees composites map to their BT.CPP equivalents by semantics, not by name: a py_trees
``Sequence(memory=True)`` resumes at its running child like BT.CPP's ``Sequence``; with
``memory=False`` it re-ticks earlier children every tick like ``ReactiveSequence``
(``Selector`` likewise to ``Fallback`` / ``ReactiveFallback``). TA-CoT nodes (layers, gates,
feedback), skills, ``ask`` and ``check`` are custom nodes declared in ``<TreeNodesModel>`` with
their ports, so Groot2 shows their parameters. A skill's parameters are its input ports;
an ``ask`` writes its answer through the output port ``key="{category}"`` (a blackboard entry).
"""

from __future__ import annotations

import dataclasses
import json
import xml.etree.ElementTree as ET
from typing import Any

import py_trees

from tracer_bt.btcpp.nodes_model import NodesModel, Port
from tracer_bt.node_kinds import NodeKind, kind_of
from tracer_bt.registry import skill_info
from tracer_bt.skill import Skill

__all__ = ["to_btcpp_xml"]

_DECORATORS = {
    py_trees.decorators.Inverter: "Inverter",
    py_trees.decorators.Retry: "RetryUntilSuccessful",
    py_trees.decorators.Timeout: "Timeout",
    py_trees.decorators.OneShot: "RunOnce",
}


#: A TA-CoT layer's ID by the composite it is (``Layer.composite``).
_LAYER_IDS = {"sequence": "LayerSequence", "selector": "LayerSelector"}


def _port_text(value: Any) -> str:
    """BT.CPP ports are strings; vectors are ``;``-separated (BT.CPP's own convention)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list | tuple):
        return ";".join(_port_text(v) for v in value)
    if isinstance(value, dict):
        return json.dumps(value)
    return "" if value is None else str(value)


class _Model(NodesModel):
    """The node types of one export, and each skill class's introspection (done once)."""

    def __init__(self) -> None:
        super().__init__()
        self.skills: dict[type, Any] = {}  # skill class -> SkillInfo


def _skill_element(node: Skill[Any], model: _Model) -> ET.Element:
    """The skill as an action whose input ports are its parameters (typed and documented)."""
    cls = type(node)
    skill_id = cls.skill_name or cls.__name__
    attrs = {"name": node.name}
    ports: dict[str, Port] = {}
    if dataclasses.is_dataclass(node.params):
        info = model.skills.get(cls) or model.skills.setdefault(cls, skill_info(cls))
        for p in info.params:
            attrs[p.name] = _port_text(getattr(node.params, p.name))
            default = "" if p.required else _port_text(p.default)
            ports[p.name] = ("input", p.type, default, p.doc)
    model.add(skill_id, "Action", ports)
    return ET.Element(skill_id, attrs)


def _element(node: py_trees.behaviour.Behaviour, model: _Model) -> ET.Element:
    kind = kind_of(node)
    name = {"name": node.name}
    children = node.children
    if kind is NodeKind.SKILL:
        assert isinstance(node, Skill)
        return _skill_element(node, model)
    if kind is NodeKind.LAYER:
        layer_id = _LAYER_IDS[getattr(node, "composite", "sequence")]
        attrs = {**name, "kind": str(getattr(node, "layer_kind", ""))}
        attrs["memory"] = _port_text(getattr(node, "memory", True))
        model.add(
            layer_id,
            "Control",
            {
                "kind": ("input", "str", "", "type | structure | attribute | finalization"),
                "memory": ("input", "bool", "true", "resume at the running child"),
            },
        )
        el = ET.Element(layer_id, attrs)
    elif kind is NodeKind.GATE:
        model.add("Gate", "Control", {})
        el = ET.Element("Gate", name)
    elif kind is NodeKind.FEEDBACK:
        attempts = str(getattr(node, "max_attempts", 3))
        model.add(
            "Feedback",
            "Control",
            {"max_attempts": ("input", "int", "3", "acts allowed before the node fails")},
        )
        el = ET.Element("Feedback", {**name, "max_attempts": attempts})
    elif kind in (NodeKind.SEQUENCE, NodeKind.SELECTOR):
        memory = bool(getattr(node, "memory", True))
        tag = {
            (NodeKind.SEQUENCE, True): "Sequence",
            (NodeKind.SEQUENCE, False): "ReactiveSequence",
            (NodeKind.SELECTOR, True): "Fallback",
            (NodeKind.SELECTOR, False): "ReactiveFallback",
        }[(kind, memory)]
        el = ET.Element(tag, name)
    elif kind is NodeKind.PARALLEL:
        n = len(children)
        on_all = isinstance(
            getattr(node, "policy", None), py_trees.common.ParallelPolicy.SuccessOnAll
        )
        el = ET.Element(
            "Parallel",
            {
                **name,
                "success_count": str(n if on_all else 1),
                "failure_count": str(1 if on_all else n),
            },
        )
    elif kind is NodeKind.DECORATOR:
        tag = next((t for cls, t in _DECORATORS.items() if type(node) is cls), type(node).__name__)
        attrs = dict(name)
        if tag == "RetryUntilSuccessful":
            attrs["num_attempts"] = str(getattr(node, "num_failures", 1))
        elif tag == "Timeout":
            attrs["msec"] = str(int(round(float(getattr(node, "duration", 0.0)) * 1000)))
        elif tag not in _DECORATORS.values():
            model.add(tag, "Decorator", {})
        el = ET.Element(tag, attrs)
    elif kind is NodeKind.ASK:
        key = str(getattr(node, "key", ""))
        model.add(
            "Ask",
            "Action",
            {
                "question": ("input", "str", "", "the question put to the VLM"),
                "answers": ("input", "str", "", "the allowed answers, ';'-separated"),
                "key": ("output", "str", "", "blackboard key the answer is written to"),
            },
        )
        return ET.Element(
            "Ask",
            {
                **name,
                "question": str(getattr(node, "question", "")),
                "answers": _port_text(list(getattr(node, "answers", ()))),
                "key": f"{{{key}}}",
            },
        )
    elif kind is NodeKind.CHECK:
        model.add(
            "Check",
            "Condition",
            {"expr": ("input", "str", "", "expression over blackboard keys (docs/trees.md)")},
        )
        return ET.Element("Check", {**name, "expr": str(getattr(node, "source", ""))})
    else:  # a node BT.CPP does not know: its class is its ID, declared in the model
        tag = type(node).__name__
        model.add(tag, "Control" if children else "Action", {})
        el = ET.Element(tag, name)
    for child in children:
        el.append(_element(child, model))
    return el


def to_btcpp_xml(root: py_trees.behaviour.Behaviour, tree_id: str | None = None) -> str:
    """The tree as a BehaviorTree.CPP v4 document (``<root BTCPP_format="4">``).

    Args:
        root: the tree.
        tree_id: the ``<BehaviorTree ID=...>`` (default: the root's name).

    Returns:
        The XML text, indented, with an XML declaration.
    """
    tree_id = tree_id or root.name
    doc = ET.Element("root", {"BTCPP_format": "4", "main_tree_to_execute": tree_id})
    model = _Model()
    tree = ET.SubElement(doc, "BehaviorTree", {"ID": tree_id})
    tree.append(_element(root, model))
    doc.append(model.element())
    ET.indent(doc, space="  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(doc, encoding="unicode") + "\n"
