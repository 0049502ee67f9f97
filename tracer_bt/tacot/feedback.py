"""The TA-CoT feedback node: verify -> act -> verify, until the target holds or attempts run out.

The paper's attribute layer confirms each fold visually before and after acting; a target that
already holds skips the action entirely (no redundant motion). ``max_attempts`` bounds the acts;
an act that fails still counts as an attempt and is followed by a fresh verify, since a partial
fold may already meet the target.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import ClassVar

import py_trees

from tracer_bt.node_kinds import NodeKind
from tracer_bt.tacot._context import ContextMixin
from tracer_bt.tacot.states import FeedbackOutcome, GateState

__all__ = ["Feedback"]

Status = py_trees.common.Status


class Feedback(ContextMixin, py_trees.composites.Composite):
    """Two children, ``verify`` and ``act``.

    Attributes:
        attempts: acts started in the current run of this node.
        max_attempts: the most acts allowed (>= 1).
        outcome: a :class:`FeedbackOutcome` (``met``: verify held at once; ``reached``: held
            after acts; ``exhausted``), or ``None`` while working / not started.
    """

    node_kind: ClassVar[NodeKind] = NodeKind.FEEDBACK

    def __init__(
        self,
        name: str,
        verify: py_trees.behaviour.Behaviour,
        act: py_trees.behaviour.Behaviour,
        max_attempts: int = 3,
    ):
        if max_attempts < 1:
            raise ValueError(f"max_attempts must be >= 1, got {max_attempts}")
        super().__init__(name=name, children=[verify, act])
        self.verify = verify
        self.act = act
        self.max_attempts = max_attempts
        self.attempts = 0
        self.outcome: FeedbackOutcome | None = None
        self._acting = False

    def tacot_state(self) -> str | None:
        if self.outcome in (FeedbackOutcome.MET, FeedbackOutcome.EXHAUSTED):
            return self.outcome
        if self.outcome is None and self.status == Status.INVALID and not self.attempts:
            return None
        return f"{GateState.FEEDBACK} {self.attempts}/{self.max_attempts}"

    def tick(self) -> Iterator[py_trees.behaviour.Behaviour]:  # noqa: D102 - py_trees' generator
        if self.status != Status.RUNNING:
            for child in self.children:
                if child.status != Status.INVALID:
                    child.stop(Status.INVALID)
            self.attempts, self.outcome, self._acting = 0, None, False
            self.initialise()
        while True:
            if self._acting:
                self.current_child = self.act
                yield from self.act.tick()
                if self.act.status == Status.RUNNING:
                    break
                self._acting = False
                continue
            self.current_child = self.verify
            yield from self.verify.tick()
            verdict = self.verify.status
            if verdict == Status.RUNNING:
                break
            if verdict == Status.SUCCESS:
                met = self.attempts == 0
                outcome = FeedbackOutcome.MET if met else FeedbackOutcome.REACHED
                self._finish(outcome, Status.SUCCESS)
                yield self
                return
            if self.attempts >= self.max_attempts:
                self.feedback_message = f"attempts exhausted ({self.attempts}/{self.max_attempts})"
                self._finish(FeedbackOutcome.EXHAUSTED, Status.FAILURE)
                yield self
                return
            self.attempts += 1
            self._acting = True
            self.context.record(
                "feedback_attempt", node=self.name, attempt=self.attempts, of=self.max_attempts
            )
        self.status = Status.RUNNING
        yield self

    def _finish(self, outcome: FeedbackOutcome, status: Status) -> None:
        self.outcome = outcome
        self.context.record("feedback", node=self.name, outcome=outcome, attempts=self.attempts)
        self.stop(status)
