"""Tree files -> one BehaviorTree.CPP v4 document, subtrees kept as ``<SubTree>``.

The export works on the files, not on the built py_trees tree: an include stays an include
(``<SubTree ID="tacot"/>`` plus ``<BehaviorTree ID="tacot">``), a ``$param`` stays a
``$param``, and only the names a file sets are written, so :mod:`tracer_bt.btcpp.importer`
gives back the same files. Every custom node is declared in ``<TreeNodesModel>`` with BT.CPP
port types (``std::string``, ``double``, ``int``, ``bool``) and a description per port.
"""

from __future__ import annotations

import json
import pathlib
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from typing import Any

from tracer_bt.btcpp.nodes_model import NodesModel, Port
from tracer_bt.btcpp.spelling import CUSTOM, MEMORY_TAGS, btcpp_type, encode
from tracer_bt.errors import TracerError
from tracer_bt.loader.resolve import find_tree, resolve_subtree
from tracer_bt.loader.schema import NODE_KINDS

__all__ = ["export_xml"]

#: BT.CPP's own decorators for tracer-bt's: kind -> tag.
_DECORATORS = {
    "retry": "RetryUntilSuccessful",
    "timeout": "Timeout",
    "inverter": "Inverter",
    "oneshot": "RunOnce",
}


class _Document:
    """Collects the ``<BehaviorTree>`` elements and the node models of one export."""

    def __init__(self) -> None:
        self.trees: dict[str, ET.Element] = {}
        self.sources: dict[str, pathlib.Path] = {}
        self.nodes = NodesModel()


def _field_ports(kind: str, skip: tuple[str, ...] = ()) -> dict[str, Port]:
    """The input ports of a custom node: its scalar fields in the loader's schema."""
    ports = {}
    for name, spec in NODE_KINDS[kind].items():
        if name == "name" or name in skip or spec.type in ("node", "nodes"):
            continue
        default = "" if spec.required or spec.default is None else encode(spec.default, True)
        doc = spec.doc or (f"one of: {', '.join(spec.choices)}" if spec.choices else "")
        if spec.type == "expr_or_node":
            doc = f"{doc} (an expression; or the first child node instead)".strip()
        direction = "output" if (kind, name) == ("ask", "key") else "input"
        ports[name] = (direction, btcpp_type(spec.type), default, doc)
    return ports


def _plain(value: Any) -> Any:
    """The loader's positional YAML values as plain dicts, lists and scalars."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value


def _read(path: pathlib.Path) -> dict[str, Any]:
    """A tree file read as the loader reads it (its YAML dialect, its limits)."""
    from tracer_bt.loader.yamlpos import compose

    document, problems = compose(path.read_text(encoding="utf-8"), str(path))
    if problems or not isinstance(document, dict):
        first = str(problems[0]) if problems else "not a mapping"
        raise TracerError(f"cannot export {path}: {first} (tracer-bt validate lists every error)")
    plain: dict[str, Any] = _plain(document)
    return plain


class _Exporter:
    def __init__(self, document: _Document):
        self.doc = document
        self._skills: dict[str, Any] | None = None  # registered skills, looked up once

    def _skill_ports(self, name: str) -> dict[str, Port]:
        """A skill's input ports from its Params (once per skill: the model keeps the first)."""
        from tracer_bt.loader.skills import default_skills
        from tracer_bt.registry import skill_info

        if name in self.doc.nodes.nodes:
            return {}
        if self._skills is None:
            self._skills = default_skills()
        cls = self._skills.get(name)
        if cls is None:
            return {}
        return {
            p.name: ("input", btcpp_type(p.type), "" if p.required else encode(p.default), p.doc)
            for p in skill_info(cls).params
        }

    def tree(self, path: pathlib.Path) -> str:
        """Add the file's ``<BehaviorTree>`` (and its includes'); returns its ID."""
        data = _read(path)
        tree_id = str(data["tree"])
        if tree_id in self.doc.sources:
            if self.doc.sources[tree_id] != path:
                raise TracerError(
                    f"two included files are both named {tree_id!r}: "
                    f"{self.doc.sources[tree_id]} and {path}; BT.CPP needs unique tree IDs"
                )
            return tree_id
        self.doc.sources[tree_id] = path
        attrs = {"ID": tree_id}
        if data.get("description"):
            attrs["_description"] = str(data["description"])
        for key in ("task", "blackboard", "params"):
            if data.get(key) is not None:
                attrs[f"_{key}"] = json.dumps(data[key])
        element = ET.Element("BehaviorTree", attrs)
        self.doc.trees[tree_id] = element  # before the body: an include cycle stops here
        element.append(self.node(data["root"], path))
        params = data.get("params") or {}
        self.doc.nodes.add(
            tree_id,
            "SubTree",
            {
                name: (
                    "input",
                    btcpp_type(str(spec.get("type", "str"))),
                    "" if spec.get("default") is None else encode(spec["default"]),
                    str(spec.get("description", "")),
                )
                for name, spec in params.items()
            },
        )
        return tree_id

    def node(self, node: Mapping[str, Any], here: pathlib.Path) -> ET.Element:
        ((kind, fields),) = node.items()
        fields = dict(fields or {})
        attrs = {"name": str(fields.pop("name"))} if "name" in fields else {}
        if kind in ("sequence", "selector"):
            element = ET.Element(MEMORY_TAGS[(kind, bool(fields["memory"]))], attrs)
            return self._children(element, fields["children"], here)
        if kind == "parallel":
            on_all = fields["policy"] == "success_on_all"
            n = len(fields["children"])
            attrs |= {"success_count": "-1" if on_all else "1", "failure_count": "1"}
            if not on_all:
                attrs["failure_count"] = str(n)
            if fields.get("synchronise", True) is not True:
                attrs["_synchronise"] = "false"
            return self._children(ET.Element("Parallel", attrs), fields["children"], here)
        if kind in _DECORATORS:
            return self._decorator(kind, fields, attrs, here)
        if kind == "skill":
            return self._skill(fields, attrs)
        if kind == "subtree":
            return self._subtree(fields, attrs, here)
        tag, category = CUSTOM[kind]
        self.doc.nodes.add(tag, category, _field_ports(kind))
        children = []
        for name, spec in NODE_KINDS[kind].items():
            if name not in fields:
                continue
            value = fields[name]
            if spec.type == "nodes":
                children += list(value)
            elif spec.type == "node" or (spec.type == "expr_or_node" and isinstance(value, dict)):
                children.append(value)
            elif kind == "ask" and name == "key":
                attrs[name] = f"{{{value}}}"
            else:
                attrs[name] = encode(value, as_list=spec.type == "strings")
        return self._children(ET.Element(tag, attrs), children, here)

    def _children(self, element: ET.Element, children: list[Any], here: pathlib.Path) -> ET.Element:
        for child in children:
            element.append(self.node(child, here))
        return element

    def _decorator(
        self, kind: str, fields: dict[str, Any], attrs: dict[str, str], here: pathlib.Path
    ) -> ET.Element:
        tag = _DECORATORS[kind]
        if kind == "retry":
            attrs["num_attempts"] = str(fields["attempts"])
        elif kind == "timeout":
            attrs["msec"] = str(int(round(float(fields["seconds"]) * 1000)))
        elif kind == "oneshot":
            attrs["then_skip"] = "true"
            if fields.get("policy", "on_completion") != "on_completion":
                attrs["_policy"] = str(fields["policy"])
        return self._children(ET.Element(tag, attrs), [fields["child"]], here)

    def _skill(self, fields: dict[str, Any], attrs: dict[str, str]) -> ET.Element:
        name = str(fields["skill"])
        self.doc.nodes.add(name, "Action", self._skill_ports(name))
        for key, value in (fields.get("params") or {}).items():
            attrs[str(key)] = encode(value)
        return ET.Element(name, attrs)

    def _subtree(
        self, fields: dict[str, Any], attrs: dict[str, str], here: pathlib.Path
    ) -> ET.Element:
        reference = str(fields["tree"])
        target, problem = resolve_subtree(reference, here)
        if target is None:
            raise TracerError(f"{here}: {problem}")
        tree_id = self.tree(target)
        attrs = {"ID": tree_id, **attrs}
        if reference != tree_id:
            attrs["_tree"] = reference  # a path, or a name other than the file's tree name
        for key, value in (fields.get("params") or {}).items():
            attrs[str(key)] = encode(value)
        return ET.Element("SubTree", attrs)


def export_xml(name_or_path: str | pathlib.Path) -> str:
    """The tree file and its includes as one BehaviorTree.CPP v4 document.

    Args:
        name_or_path: a tree file path, or an installed tree's name. Load it first
            (:func:`tracer_bt.load_tree`) to have its errors reported: this reads it as YAML.

    Returns:
        The XML text (``<root BTCPP_format="4" main_tree_to_execute=...>``), indented.
    """
    path = find_tree(str(name_or_path)).resolve()
    document = _Document()
    main = _Exporter(document).tree(path)
    root = ET.Element("root", {"BTCPP_format": "4", "main_tree_to_execute": main})
    root.extend(document.trees.values())
    root.append(document.nodes.element())
    ET.indent(root, space="  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
