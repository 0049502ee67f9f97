"""The TA-CoT gate: a condition decides whether a branch runs at all.

accept: the condition succeeded, the branch is ticked and the gate reports the branch's status.
reject: the condition failed, the gate fails at once and the branch stays dormant, so a parent
selector moves on to the next gate. The decision is kept while the gate is RUNNING (the branch
is not cut off by a condition flickering mid-motion) and taken afresh each time the gate starts.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import ClassVar

import py_trees

from tracer_bt.node_kinds import NodeKind
from tracer_bt.tacot._context import ContextMixin
from tracer_bt.tacot.states import GateState

__all__ = ["Gate"]

Status = py_trees.common.Status


class Gate(ContextMixin, py_trees.composites.Composite):
    """Two children: ``condition`` (any node; often a check or an ask) and ``branch``.

    Attributes:
        decision: ``GateState.ACCEPT``, ``GateState.REJECT`` or ``None`` while undecided /
            not yet started.
    """

    node_kind: ClassVar[NodeKind] = NodeKind.GATE

    def __init__(
        self,
        name: str,
        condition: py_trees.behaviour.Behaviour,
        branch: py_trees.behaviour.Behaviour,
    ):
        super().__init__(name=name, children=[condition, branch])
        self.condition = condition
        self.branch = branch
        self.decision: GateState | None = None

    def tacot_state(self) -> GateState | None:
        return self.decision

    def tick(self) -> Iterator[py_trees.behaviour.Behaviour]:  # noqa: D102 - py_trees' generator
        if self.status != Status.RUNNING:
            for child in self.children:
                if child.status != Status.INVALID:
                    child.stop(Status.INVALID)
            self.decision = None
            self.initialise()
        if self.decision is None:
            self.current_child = self.condition
            yield from self.condition.tick()
            outcome = self.condition.status
            if outcome == Status.RUNNING:
                self.status = Status.RUNNING
                yield self
                return
            self.decision = GateState.ACCEPT if outcome == Status.SUCCESS else GateState.REJECT
            self.feedback_message = self.decision
            self.context.record("gate", node=self.name, decision=self.decision)
            if self.decision is GateState.REJECT:
                self.stop(Status.FAILURE)
                yield self
                return
        self.current_child = self.branch
        yield from self.branch.tick()
        status = self.branch.status
        if status != Status.RUNNING:
            self.stop(status)
        self.status = status
        yield self
