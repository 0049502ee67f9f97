"""The ``ask`` leaf: put a question to the VLM without blocking the tick.

A VLM answer takes hundreds of milliseconds to seconds; the tick loop must keep its rate so that
a halt stops the robot within one tick. ``initialise`` grabs the camera image (on the tick
thread, where the backend is safe to touch) and starts ``vlm.ask`` on a daemon thread;
``update`` returns RUNNING until the future is done, then checks the answer against the allowed
answers and the key's declaration and writes it to the blackboard.
"""

from __future__ import annotations

import concurrent.futures
import threading
from collections.abc import Callable, Sequence
from typing import Any

import py_trees

from tracer_bt.blackboard import TypedBlackboard
from tracer_bt.protocols import VLMQuery, camera_frame
from tracer_bt.tacot._context import ContextMixin

__all__ = ["Ask"]

Status = py_trees.common.Status


def _submit(ask: Callable[[VLMQuery], Any], query: VLMQuery) -> concurrent.futures.Future:
    """Run ``ask(query)`` on a daemon thread; the future holds its answer or exception.

    A daemon thread per query (not a pool): a VLM call that hangs must never keep the process
    alive after a halt or Ctrl-C, and a thread costs microseconds against a VLM's latency.
    """
    future: concurrent.futures.Future = concurrent.futures.Future()

    def work() -> None:
        if not future.set_running_or_notify_cancel():
            return  # cancelled before it started
        try:
            future.set_result(ask(query))
        except BaseException as exc:  # noqa: BLE001 - handed to the tick thread, never lost
            future.set_exception(exc)

    threading.Thread(target=work, name=f"tracer-ask-{query.topic}", daemon=True).start()
    return future


class Ask(ContextMixin, py_trees.behaviour.Behaviour):
    """Ask ``question``, accept one of ``answers``, store it under blackboard ``key``.

    Attributes:
        answer: the last accepted answer (``None`` before one arrives).
        reason: why the last query failed (empty when it did not).
    """

    def __init__(
        self,
        name: str,
        question: str,
        answers: Sequence[str],
        key: str,
        blackboard: TypedBlackboard,
    ):
        super().__init__(name=name)
        self.question = question
        self.answers = tuple(answers)
        self.key = key
        self.blackboard = blackboard
        self.answer: str | None = None
        self.reason = ""
        self._future: concurrent.futures.Future | None = None
        self._fresh = False  # the query was started in this tick

    def initialise(self) -> None:
        self.reason, self.answer = "", None
        vlm = self.context.vlm
        if vlm is None:
            self.reason = "no VLM in the run context"
            return
        image = None
        if self.context.robot is not None:
            image = camera_frame(self.context.robot, depth=False, segmentation=False).rgb
        query = VLMQuery(self.question, self.answers, topic=self.key, image=image)
        self._future = _submit(vlm.ask, query)
        self._fresh = True

    def update(self) -> Status:
        future = self._future
        if future is None:
            return self._fail(self.reason or "no query in flight")
        if self._fresh or not future.done():
            # the tick that asked always returns RUNNING, however fast the answer: the tick
            # count of a run then does not depend on thread scheduling (replays stay identical)
            self._fresh = False
            return Status.RUNNING
        self._future = None
        try:
            reply = future.result()
        except Exception as exc:  # noqa: BLE001 - any backend failure fails the leaf, named
            return self._fail(f"VLM failed: {type(exc).__name__}: {exc}")
        answer = getattr(reply, "answer", None)
        if answer not in self.answers:
            return self._fail(f"VLM answered {answer!r}, not one of {list(self.answers)}")
        problem = self.blackboard.specs[self.key].problem(answer)
        if problem:
            return self._fail(f"answer for {self.key!r}: {problem}")
        self.blackboard.set(self.key, answer)
        self.answer = answer
        self.feedback_message = f"{self.key} = {answer}"
        self.context.record(
            "vlm_answer",
            node=self.name,
            key=self.key,
            question=self.question,
            answer=answer,
            confidence=getattr(reply, "confidence", None),
        )
        return Status.SUCCESS

    def background(self) -> concurrent.futures.Future | None:
        """The query in flight; the runner's fast mode waits on it so a run is repeatable."""
        return self._future

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and self._future is not None:
            self._future.cancel()  # a query already running is left to finish, its answer dropped
            self._future = None

    def _fail(self, reason: str) -> Status:
        self.reason = reason
        self.feedback_message = reason
        self.context.record("vlm_failure", node=self.name, key=self.key, reason=reason)
        return Status.FAILURE
