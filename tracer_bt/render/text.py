"""The status tree as text: one line per node with status, TA-CoT label and the running leaf.

py_trees' ``ascii_tree`` shows statuses but knows nothing of gates, layers or feedback attempts,
and needs a live tree; this draws a :class:`~tracer_bt.render.model.TreeView` (live or replayed)::

    [*] TA-CoT (sequence)
     |- [o] Type layer <type>
     |   `- [o] ask category
     `- [*] Structure layer <structure>
         |- [*] Hood? [accept]
         |   `- [*] grasp_hat (skill grasp_hat)  <<< running: 40%
         `- [ ] No hood [dormant]
"""

from __future__ import annotations

from tracer_bt.render.model import NodeInfo, TreeView
from tracer_bt.terminal import printable

__all__ = ["render_text", "running_marker"]

_ASCII = {
    "SUCCESS": "[o]",
    "FAILURE": "[x]",
    "RUNNING": "[*]",
    "INVALID": "[ ]",
    "tee": " |- ",
    "elbow": " `- ",
    "pipe": " |  ",
    "blank": "    ",
    "running": "<<< running",
}
_UNICODE = {
    "SUCCESS": "✔",
    "FAILURE": "✘",
    "RUNNING": "●",
    "INVALID": "○",
    "tee": "├── ",
    "elbow": "└── ",
    "pipe": "│   ",
    "blank": "    ",
    "running": "◀ running",
}


def running_marker(style: str = "ascii") -> str:
    """The text that ends the line of a running leaf (the live view keeps that line in sight)."""
    return (_ASCII if style == "ascii" else _UNICODE)["running"]


def _describe(node: NodeInfo) -> str:
    """What kind of node this is, in a few characters (none for plain leaves)."""
    detail = node.detail
    if node.kind == "skill":
        skill = detail.get("skill", "")
        return f" (skill {skill})" if skill and skill != node.name else ""
    if node.kind in ("sequence", "selector"):
        memory = detail.get("memory")
        return f" ({node.kind}{'' if memory in (None, True) else ', reactive'})"
    if node.kind == "gate":  # a gate that has decided says so in its label instead
        return " (gate)"
    if node.kind in ("parallel", "decorator"):
        return f" ({node.cls.lower()})"
    if node.kind in ("check", "leaf") and detail.get("source") not in (None, node.name):
        return f" ({detail['source']})"
    return ""


def _label(node: NodeInfo, view: TreeView) -> str:
    label = view.labels.get(node.path, "")
    if not label:
        return ""
    if node.kind == "layer" and label == node.detail.get("layer_kind", label):
        return f" <{label} layer>"
    return f" [{label}]"


def render_text(view: TreeView, *, style: str = "ascii", messages: bool = True) -> str:
    """Draw the tree, one line per node.

    Args:
        view: what to draw.
        style: ``"ascii"`` or ``"unicode"``.
        messages: append each node's feedback message / failure reason.

    Returns:
        The lines joined by newlines (no trailing newline).

    Raises:
        ValueError: an unknown style.

    Control characters in names, labels and messages are escaped (:func:`printable`).
    """
    if style not in ("ascii", "unicode"):
        raise ValueError(f"unknown text style {style!r}; choose 'ascii' or 'unicode'")
    glyphs = _ASCII if style == "ascii" else _UNICODE
    by_path = {n.path: n for n in view.nodes}
    running = set(view.running_leaves())
    lines: list[str] = []
    seen: set[str] = set()
    # an explicit stack, not recursion: a replayed journal's structure may be deep or cyclic
    stack: list[tuple[NodeInfo, str, str]] = [(view.nodes[0], "", "")] if view.nodes else []
    while stack:
        node, prefix, connector = stack.pop()
        if node.path in seen:
            continue
        seen.add(node.path)
        status = view.status.get(node.path, "INVALID")
        line = f"{prefix}{connector}{glyphs.get(status, '[?]')} {node.name}"
        label = _label(node, view)
        line += ("" if node.kind == "gate" and label else _describe(node)) + label
        message = view.messages.get(node.path, "") if messages else ""
        if node.path in running:
            line += f"  {glyphs['running']}" + (f": {message}" if message else "")
        elif message and status == "FAILURE":
            line += f"  -- {message}"
        lines.append(printable(line))  # names and messages come from files: never obeyed
        children = [by_path[c] for c in node.children if c in by_path]
        if connector == glyphs["tee"]:
            prefix += glyphs["pipe"]
        elif connector == glyphs["elbow"]:
            prefix += glyphs["blank"]
        for i in reversed(range(len(children))):
            last = i == len(children) - 1
            stack.append((children[i], prefix, glyphs["elbow"] if last else glyphs["tee"]))
    return "\n".join(lines)
