"""TA-CoT display states: which nodes accepted, rejected, worked on feedback, or stayed dormant.

The paper draws four gate states (:class:`GateState`: accept, reject, dormant, feedback). accept /
reject / feedback live on the nodes themselves (``tacot_state()``: a gate's decision, a feedback
node's attempts or its :class:`FeedbackOutcome`); "dormant" is a property of a whole run: a node
under a rejected gate, or one never ticked. py_trees resets statuses to INVALID when composites
restart, so "never ticked" is tracked by :class:`TickTracker`, a py_trees visitor that adds each
ticked node's id to a set (one set insertion per ticked node per tick).
"""

from __future__ import annotations

import uuid
from collections.abc import Collection
from enum import StrEnum

import py_trees

__all__ = ["FeedbackOutcome", "GateState", "TickTracker", "annotate"]


class GateState(StrEnum):
    """The paper's four display states of a TA-CoT node (the value is the label drawn)."""

    #: The gate's condition held: its branch runs.
    ACCEPT = "accept"
    #: The condition failed: the gate fails at once, its branch stays dormant.
    REJECT = "reject"
    #: Under a rejected gate, or never ticked in this run.
    DORMANT = "dormant"
    #: A feedback node working (drawn with its attempts: ``feedback 2/3``).
    FEEDBACK = "feedback"


class FeedbackOutcome(StrEnum):
    """How a feedback node ended (journalled as the ``feedback`` event's ``outcome``)."""

    #: The target held at the first verify: no act ran.
    MET = "met"
    #: The target held after one or more acts.
    REACHED = "reached"
    #: The target did not hold after ``max_attempts`` acts.
    EXHAUSTED = "exhausted"


class TickTracker(py_trees.visitors.VisitorBase):
    """Remembers every node ticked since :meth:`clear` (add it to ``BehaviourTree.visitors``)."""

    def __init__(self) -> None:
        super().__init__(full=False)
        self.ticked: set[uuid.UUID] = set()

    def run(self, behaviour: py_trees.behaviour.Behaviour) -> None:
        self.ticked.add(behaviour.id)

    def clear(self) -> None:
        """Forget the run (a new run starts)."""
        self.ticked.clear()

    def tick(self, root: py_trees.behaviour.Behaviour) -> py_trees.common.Status:
        """Tick ``root`` once without a ``BehaviourTree`` (tests, tools) and record it."""
        for node in root.tick():
            self.ticked.add(node.id)
        return root.status


def annotate(
    root: py_trees.behaviour.Behaviour, ticked: Collection[uuid.UUID] | None = None
) -> dict[uuid.UUID, str]:
    """Each node's TA-CoT label for display.

    Args:
        root: the tree.
        ticked: ids of the nodes ticked in this run (:attr:`TickTracker.ticked`). Without it a
            node counts as ticked while its status is not INVALID.

    Returns:
        ``{node.id: label}`` for every node: ``"dormant"`` under a rejected gate or never ticked,
        else the node's ``tacot_state()`` (``"accept"``, ``"reject"``, ``"feedback 2/3"``,
        ``"met"``, ``"exhausted"``, a layer's kind), or ``""`` for nodes without one.
    """
    labels: dict[uuid.UUID, str] = {}
    stack: list[tuple[py_trees.behaviour.Behaviour, bool]] = [(root, False)]
    while stack:
        node, dormant = stack.pop()
        if ticked is not None:
            never = node.id not in ticked
        else:
            never = node.status == py_trees.common.Status.INVALID
        state_of = getattr(node, "tacot_state", None)
        state = state_of() if state_of is not None else None
        dormant = dormant or never
        labels[node.id] = GateState.DORMANT if dormant else (state or "")
        rejected = state == GateState.REJECT
        branch = getattr(node, "branch", None) if rejected else None
        for child in node.children:
            stack.append((child, dormant or (rejected and child is branch)))
    return labels
