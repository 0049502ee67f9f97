"""The status tree as a Graphviz graph (pydot), and as SVG where Graphviz's ``dot`` exists.

Drawn from a :class:`~tracer_bt.render.model.TreeView`, so the graph carries what the text
view carries: status colours, TA-CoT labels (gate state, layer kind, feedback attempts) and
dormant branches dashed. Node ids are ``n0, n1, ...`` in pre-order; names are only labels,
so any characters in a node's name are safe.
"""

from __future__ import annotations

import shutil
from types import ModuleType
from typing import TYPE_CHECKING

from tracer_bt.errors import TracerError
from tracer_bt.render.model import NodeInfo, TreeView

if TYPE_CHECKING:  # imported when drawn: pydot is the optional [render] extra
    import pydot

__all__ = ["RenderError", "dot_graph", "svg"]

_SHAPES = {
    "sequence": ("box", "→ "),
    "selector": ("octagon", "? "),
    "parallel": ("parallelogram", "⇉ "),
    "decorator": ("ellipse", ""),
    "layer": ("folder", ""),
    "gate": ("diamond", ""),
    "feedback": ("doubleoctagon", "↻ "),
    "skill": ("box", ""),
    "leaf": ("ellipse", ""),
}
_COLOURS = {"SUCCESS": "#7bc67b", "FAILURE": "#e36d6d", "RUNNING": "#f2c14e", "INVALID": "#e8e8e8"}


class RenderError(TracerError):
    """A drawing needs something that is not installed (pydot, Graphviz)."""


def _pydot() -> ModuleType:
    try:
        import pydot
    except ImportError as exc:
        raise RenderError(
            "dot output needs pydot: pip install 'tracer-bt[render]' (or pip install pydot)"
        ) from exc
    return pydot


def _label(node: NodeInfo, view: TreeView) -> str:
    _, prefix = _SHAPES.get(node.kind, ("ellipse", ""))
    text = prefix + node.name
    if node.kind == "skill" and node.detail.get("skill") not in (None, node.name):
        text += f"\n(skill {node.detail['skill']})"
    label = view.labels.get(node.path)
    if label:
        text += f"\n[{label}]"
    return text


def dot_graph(view: TreeView, name: str = "tree") -> pydot.Dot:
    """A ``pydot.Dot`` of the view (call ``.to_string()`` for the dot text).

    Raises:
        RenderError: pydot is not installed.
    """
    lib = _pydot()
    graph: pydot.Dot = lib.Dot(graph_type="digraph", graph_name=name, ordering="out")
    graph.set_node_defaults(fontname="Helvetica", fontsize="11", style="filled")
    ids = {node.path: f"n{i}" for i, node in enumerate(view.nodes)}
    running = set(view.running_leaves())
    for node in view.nodes:
        shape, _ = _SHAPES.get(node.kind, ("ellipse", ""))
        status = view.status.get(node.path, "INVALID")
        style = "filled"
        if view.labels.get(node.path) == "dormant":
            style = "filled,dashed"
        if node.path in running:
            style += ",bold"
        attrs = {
            "label": _label(node, view),
            "shape": shape,
            "fillcolor": _COLOURS.get(status, "#ffffff"),
            "style": style,
            "tooltip": f"{node.path} ({node.cls}): {status}",
        }
        if node.kind == "skill":
            attrs["style"] = style + ",rounded"
        graph.add_node(lib.Node(ids[node.path], **attrs))
    for node in view.nodes:
        for child in node.children:
            if child in ids:
                graph.add_edge(lib.Edge(ids[node.path], ids[child]))
    return graph


def svg(view: TreeView, name: str = "tree") -> str:
    """The view drawn as SVG by Graphviz.

    Raises:
        RenderError: pydot or Graphviz's ``dot`` program is missing (the message says how to
            install it, or to use ``--format dot`` and render elsewhere).
    """
    if shutil.which("dot") is None:
        raise RenderError(
            "SVG needs Graphviz's 'dot' program, which is not on PATH: install it "
            "(apt-get install graphviz / brew install graphviz) or use --format dot"
        )
    data = dot_graph(view, name).create(format="svg")  # create_svg() is made at run time
    return data.decode("utf-8") if isinstance(data, bytes) else str(data)
