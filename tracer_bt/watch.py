"""What changed in a tree during one tick: statuses, TA-CoT labels, outcomes, blackboard.

The runner ticks through :meth:`TreeWatch.tick`, which walks py_trees' tick generator and so
knows exactly which nodes were ticked (a leaf that succeeds on two ticks in a row shows no
status change, but it did finish twice: that counts as two actions). :meth:`TreeWatch.diff`
then compares the tree with the previous tick and returns the journal records. The cost is one
pass over the nodes and the blackboard keys per tick (a few microseconds per node).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import py_trees

from tracer_bt.render.model import NodeInfo, TreeView, node_message, structure, tacot_labels
from tracer_bt.skill import Skill

__all__ = ["TickChanges", "TreeWatch"]

Status = py_trees.common.Status
_TERMINAL = (Status.SUCCESS, Status.FAILURE)


@dataclass
class TickChanges:
    """The records of one tick (each a dict ready for the journal)."""

    status: list[dict[str, Any]] = field(default_factory=list)
    labels: list[dict[str, Any]] = field(default_factory=list)
    outcomes: list[dict[str, Any]] = field(default_factory=list)
    blackboard: list[dict[str, Any]] = field(default_factory=list)
    messages_changed: bool = False

    @property
    def structural(self) -> bool:
        """A status or label changed (what a non-TTY display prints a line for)."""
        return bool(self.status or self.labels)

    def records(self) -> list[dict[str, Any]]:
        return [*self.status, *self.labels, *self.outcomes, *self.blackboard]


def _same(a: Any, b: Any) -> bool:
    if a is b:
        return True
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return False  # a new array object is a new write
    try:
        return bool(a == b) and type(a) is type(b)
    except Exception:  # objects whose == raises or is ambiguous
        return False


class TreeWatch:
    """Ticks a tree and reports what changed since the previous tick.

    Attributes:
        nodes: the structure (pre-order), as stored in the journal header.
        ticked: ids of every node ticked so far (for "dormant").
        actions: skill leaves that finished with SUCCESS, counted per finish.
    """

    def __init__(self, root: py_trees.behaviour.Behaviour):
        self.root = root
        self.nodes: tuple[NodeInfo, ...]
        self.nodes, self.paths = structure(root)
        self._by_id = {node.id: node for node in root.iterate()}
        self.ticked: set[Any] = set()
        self._last_ticked: list[py_trees.behaviour.Behaviour] = []
        #: the nodes ticked by the last :meth:`tick`, in tick order
        self.last_ticked: list[py_trees.behaviour.Behaviour] = []
        self._status = {p: "INVALID" for p in self.paths.values()}
        self._labels: dict[str, str] = {}
        self._messages: dict[str, str] = {}
        self._blackboard: dict[str, Any] = dict(py_trees.blackboard.Blackboard.storage)
        self._halted: set[str] = set()
        self.actions = 0

    def mark_halted(self, nodes: list[py_trees.behaviour.Behaviour]) -> None:
        """Label ``nodes`` (those running when the run was halted) ``halted`` from now on.

        After ``root.stop(INVALID)`` every node is INVALID, so without the label the final
        drawing (and a replay) could not show where the run was stopped. A TA-CoT label
        (a gate's decision, a layer's kind) is kept instead.
        """
        self._halted |= {self.paths[n.id] for n in nodes if n.id in self.paths}

    def tick(self) -> Status:
        """Tick the root once; remember the nodes ticked."""
        ticked = []
        for node in self.root.tick():
            ticked.append(node)
            self.ticked.add(node.id)
        self._last_ticked = ticked
        self.last_ticked = list(ticked)
        return self.root.status

    def diff(self) -> TickChanges:
        """Records for everything that changed since the last call."""
        out = TickChanges()
        labels = {self.paths[i]: v for i, v in tacot_labels(self.root, self.ticked).items()}
        for path in self._halted:
            labels[path] = labels.get(path) or "halted"
        for node_id, node in self._by_id.items():
            path = self.paths[node_id]
            new = node.status.name
            old = self._status[path]
            if new != old:
                record = {"type": "status", "node": path, "old": old, "new": new}
                if labels.get(path):
                    record["label"] = labels[path]
                out.status.append(record)
                self._status[path] = new
            message = node_message(node)
            if message != self._messages.get(path, ""):
                out.messages_changed = True
                self._messages[path] = message
        for path in sorted(set(labels) | set(self._labels)):
            if labels.get(path, "") != self._labels.get(path, ""):
                out.labels.append(
                    {
                        "type": "label",
                        "node": path,
                        "old": self._labels.get(path, ""),
                        "new": labels.get(path, ""),
                    }
                )
        self._labels = labels
        for node in self._last_ticked:
            if node.children or node.status not in _TERMINAL:
                continue
            record = {"type": "outcome", "node": self.paths[node.id], "status": node.status.name}
            if isinstance(node, Skill):
                record["skill"] = type(node).skill_name
                if node.status == Status.SUCCESS:
                    self.actions += 1
            if node.status == Status.FAILURE:
                record["reason"] = node_message(node)
                failure = getattr(node, "failure", None) if isinstance(node, Skill) else None
                if failure is not None:  # what kind of failure (tracer_bt.failures), to branch on
                    record["kind"] = failure.kind.value
            out.outcomes.append(record)
        self._last_ticked = []
        storage = py_trees.blackboard.Blackboard.storage
        for key, value in storage.items():
            if key not in self._blackboard or not _same(self._blackboard[key], value):
                name = key[1:] if key.startswith("/") else key
                out.blackboard.append({"type": "blackboard", "key": name, "value": value})
        self._blackboard = dict(storage)
        return out

    def view(self) -> TreeView:
        """The tree now, as the renderers draw it."""
        return TreeView(
            nodes=self.nodes,
            status=dict(self._status),
            labels=dict(self._labels),
            messages={p: m for p, m in self._messages.items() if m},
        )
