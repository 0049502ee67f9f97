"""Drawing trees: text with TA-CoT labels, Graphviz dot/SVG, BehaviorTree.CPP v4 XML, live view.

Everything draws a :class:`TreeView` (a snapshot by node path), so a live tree and a tree
replayed from a journal look the same. pydot is imported only when dot/SVG is asked for.
"""

from typing import Any

from tracer_bt.render.btxml import to_btcpp_xml
from tracer_bt.render.dot import RenderError, dot_graph, svg
from tracer_bt.render.live import LiveDisplay
from tracer_bt.render.model import NodeInfo, TreeView, node_kind, structure, tacot_labels, view_of
from tracer_bt.render.progress import ActionProgress
from tracer_bt.render.text import render_text

__all__ = [
    "ActionProgress",
    "FORMATS",
    "LiveDisplay",
    "NodeInfo",
    "RenderError",
    "TreeView",
    "dot_graph",
    "node_kind",
    "render",
    "render_text",
    "structure",
    "svg",
    "tacot_labels",
    "to_btcpp_xml",
    "view_of",
]

#: What ``tracer-bt show --format`` accepts.
FORMATS = ("ascii", "unicode", "dot", "svg", "xml")


def render(root: Any, fmt: str = "ascii", name: str | None = None) -> str:
    """Draw a live tree in one of :data:`FORMATS`.

    Raises:
        ValueError: unknown format.
        RenderError: dot/svg without pydot or Graphviz.
    """
    if fmt == "xml":
        return to_btcpp_xml(root, name)
    view = view_of(root, static=True)
    if fmt in ("ascii", "unicode"):
        return render_text(view, style=fmt)
    if fmt == "dot":
        return dot_graph(view, name or root.name).to_string()
    if fmt == "svg":
        return svg(view, name or root.name)
    raise ValueError(f"unknown format {fmt!r}; choose from {', '.join(FORMATS)}")
