"""A plain snapshot of a tree: structure, statuses and TA-CoT labels, by node path.

Every renderer (text, dot, live display) draws a :class:`TreeView`, never a live py_trees tree,
so a tree rebuilt from a journal's header (``tracer-bt replay``) draws exactly like the tree
that ran. A node is named by its *path*: the names from the root joined with ``/`` (names are
unique among siblings in tree files; duplicates in hand-built trees get ``#2``, ``#3``).
"""

from __future__ import annotations

from collections.abc import Collection, Iterator, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import py_trees

from tracer_bt.node_kinds import NodeKind
from tracer_bt.node_kinds import kind_of as node_kind

__all__ = [
    "NodeInfo",
    "TreeView",
    "node_kind",
    "node_message",
    "structure",
    "tacot_labels",
    "view_of",
]


@dataclass(frozen=True)
class NodeInfo:
    """One node's place in the tree and what it is (JSON-safe: it goes in journal headers).

    Attributes:
        path: ``root/child/...`` (unique in the tree).
        name: the node's own name.
        cls: its class name (``Sequence``, ``Gate``, ``PickPlace``...).
        kind: a :class:`~tracer_bt.node_kinds.NodeKind` value (``sequence``, ``gate``,
            ``skill``, ``ask``, ``check``, ``leaf``...); journals written before ``ask`` and
            ``check`` were kinds of their own call them ``leaf``.
        depth: 0 for the root.
        children: the children's paths, in order.
        detail: small facts for drawing (``memory``, ``skill``, ``layer_kind``...).
    """

    path: str
    name: str
    cls: str
    kind: str
    depth: int
    children: tuple[str, ...] = ()
    detail: Mapping[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "path": self.path,
            "name": self.name,
            "cls": self.cls,
            "kind": self.kind,
            "depth": self.depth,
            "children": list(self.children),
            "detail": dict(self.detail),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> NodeInfo:
        return cls(
            path=data["path"],
            name=data["name"],
            cls=data["cls"],
            kind=data["kind"],
            depth=int(data["depth"]),
            children=tuple(data.get("children", ())),
            detail=dict(data.get("detail", {})),
        )


@dataclass(frozen=True)
class TreeView:
    """A tree at one instant: nodes in pre-order plus status / label / message by path."""

    nodes: tuple[NodeInfo, ...]
    status: Mapping[str, str] = field(default_factory=dict)  # "SUCCESS" | "FAILURE" | ...
    labels: Mapping[str, str] = field(default_factory=dict)  # TA-CoT label, e.g. "accept"
    messages: Mapping[str, str] = field(default_factory=dict)  # feedback message / reason

    def __iter__(self) -> Iterator[NodeInfo]:
        return iter(self.nodes)

    def running_leaves(self) -> list[str]:
        """Paths of the leaves RUNNING now (the ones a user is waiting for)."""
        return [
            n.path for n in self.nodes if not n.children and self.status.get(n.path) == "RUNNING"
        ]

    def with_state(
        self, status: Mapping[str, str], labels: Mapping[str, str], messages: Mapping[str, str]
    ) -> TreeView:
        return replace(self, status=dict(status), labels=dict(labels), messages=dict(messages))


def _detail(node: py_trees.behaviour.Behaviour, kind: NodeKind) -> dict[str, Any]:
    detail: dict[str, Any] = {}
    if hasattr(node, "memory"):
        detail["memory"] = bool(node.memory)
    if kind is NodeKind.SKILL:
        detail["skill"] = getattr(type(node), "skill_name", "")
    for attr in ("layer_kind", "max_attempts", "key", "question", "source"):
        value = getattr(node, attr, None)
        if isinstance(value, str | int | float | bool) and not isinstance(value, type):
            detail[attr] = value
        elif value is not None and hasattr(value, "source"):  # a parsed expression
            detail[attr] = str(value.source)
    if kind is NodeKind.LAYER and "layer_kind" not in detail:
        kind_attr = getattr(node, "kind", None)
        if isinstance(kind_attr, str):
            detail["layer_kind"] = kind_attr
    return detail


def _paths(root: py_trees.behaviour.Behaviour) -> dict[Any, tuple[str, int]]:
    """Node id -> (path, depth), in pre-order."""
    out: dict[Any, tuple[str, int]] = {}

    def walk(node: py_trees.behaviour.Behaviour, prefix: str, depth: int) -> None:
        out[node.id] = (prefix, depth)
        seen: dict[str, int] = {}
        for child in node.children:
            seen[child.name] = seen.get(child.name, 0) + 1
            suffix = f"#{seen[child.name]}" if seen[child.name] > 1 else ""
            walk(child, f"{prefix}/{child.name}{suffix}", depth + 1)

    walk(root, root.name, 0)
    return out


def structure(root: py_trees.behaviour.Behaviour) -> tuple[tuple[NodeInfo, ...], dict[Any, str]]:
    """The tree's nodes in pre-order and the map node id -> path."""
    paths = _paths(root)
    nodes = []
    for node in _preorder(root):
        path, depth = paths[node.id]
        kind = node_kind(node)
        nodes.append(
            NodeInfo(
                path=path,
                name=node.name,
                cls=type(node).__name__,
                kind=kind,
                depth=depth,
                children=tuple(paths[c.id][0] for c in node.children),
                detail=_detail(node, kind),
            )
        )
    return tuple(nodes), {node_id: p for node_id, (p, _) in paths.items()}


def _preorder(node: py_trees.behaviour.Behaviour) -> Iterator[py_trees.behaviour.Behaviour]:
    yield node
    for child in node.children:
        yield from _preorder(child)


def tacot_labels(
    root: py_trees.behaviour.Behaviour,
    ticked: Collection[Any] | None = None,
    *,
    static: bool = False,
) -> dict[Any, str]:
    """TA-CoT labels by node id (empty labels left out).

    Uses ``tracer_bt.tacot.annotate`` (dormant nodes included; ``ticked`` is the set of node ids
    ticked in this run) and falls back to each node's own ``tacot_state()`` when the TA-CoT
    package is absent, so hand-built trees still draw their labels. ``static`` (a tree that
    has not run, as ``tracer-bt show`` draws it) leaves out "dormant" and labels a feedback
    node with its bound (``max 3``).
    """
    annotate = None if static else _annotate()
    if annotate is not None:
        return {k: v for k, v in annotate(root, ticked).items() if v}
    labels: dict[Any, str] = {}
    for node in _preorder(root):
        state = getattr(node, "tacot_state", None)
        if callable(state):
            value = state()
            if not value and static and node_kind(node) is NodeKind.FEEDBACK:
                value = f"max {getattr(node, 'max_attempts', '?')}"
            if value:
                labels[node.id] = str(value)
    return labels


def _annotate() -> Any:
    try:
        from tracer_bt.tacot import annotate
    except ImportError:
        try:
            from tracer_bt.tacot.states import annotate
        except ImportError:
            return None
    return annotate


def node_message(node: py_trees.behaviour.Behaviour) -> str:
    """What a node says about itself: its failure ``reason``, else its ``feedback_message``.

    Skills, ``ask`` and ``check`` set ``reason`` when they fail; py_trees' ``feedback_message``
    carries a running leaf's progress. "" when neither is set.
    """
    return str(getattr(node, "reason", "") or node.feedback_message or "")


def view_of(
    root: py_trees.behaviour.Behaviour,
    nodes: tuple[NodeInfo, ...] | None = None,
    paths: Mapping[Any, str] | None = None,
    ticked: Collection[Any] | None = None,
    *,
    static: bool = False,
) -> TreeView:
    """Snapshot a live tree.

    Args:
        root: the tree.
        nodes: from :func:`structure`, to reuse (computed when ``None``).
        paths: node id -> path from :func:`structure`.
        ticked: ids of nodes ticked so far in the run (for "dormant"; see ``tacot.annotate``).
        static: draw a tree that has not run (no "dormant"; see :func:`tacot_labels`).
    """
    if nodes is None or paths is None:
        nodes, paths = structure(root)
    status: dict[str, str] = {}
    messages: dict[str, str] = {}
    for node in _preorder(root):
        path = paths[node.id]
        status[path] = node.status.name
        message = node_message(node)
        if message:
            messages[path] = message
    labels = {
        paths[i]: label
        for i, label in tacot_labels(root, ticked, static=static).items()
        if i in paths
    }
    return TreeView(nodes=nodes, status=status, labels=labels, messages=messages)
