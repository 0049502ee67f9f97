"""``<TreeNodesModel>``: the custom node types of a BT.CPP document with their typed ports.

Groot2 shows and edits a custom node's ports only when the document declares them here. Both
BT.CPP writers use this one collector: :mod:`tracer_bt.btcpp.export` (tree files) and
:mod:`tracer_bt.render.btxml` (a built tree).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping

__all__ = ["NodesModel", "Port"]

#: A port: (direction "input" | "output", BT.CPP type, default text, description).
Port = tuple[str, str, str, str]


class NodesModel:
    """Custom node types by ID: (category ``Action`` / ``Condition`` / ``Control`` /
    ``Decorator`` / ``SubTree``, ports by name); the first declaration of a port wins.
    """

    def __init__(self) -> None:
        self.nodes: dict[str, tuple[str, dict[str, Port]]] = {}

    def add(self, node_id: str, category: str, ports: Mapping[str, Port]) -> None:
        """Declare a node type (again: its new ports are added)."""
        known = self.nodes.setdefault(node_id, (category, {}))[1]
        for name, port in ports.items():
            known.setdefault(name, port)

    def element(self) -> ET.Element:
        """The ``<TreeNodesModel>`` element, node types and ports sorted by name."""
        model = ET.Element("TreeNodesModel")
        for node_id in sorted(self.nodes):
            category, ports = self.nodes[node_id]
            node = ET.SubElement(model, category, {"ID": node_id})
            for name in sorted(ports):
                direction, type_name, default, description = ports[name]
                attrs = {"name": name, "type": type_name}
                if default:
                    attrs["default"] = default
                port = ET.SubElement(node, f"{direction}_port", attrs)
                if description:  # BT.CPP and Groot2 read a port's description as its text
                    port.text = description
        return model
