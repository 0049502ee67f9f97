"""The ``ask`` leaf: put a question to the VLM without blocking the tick.

A VLM answer takes hundreds of milliseconds to seconds; the tick loop must keep its rate so that
a halt stops the robot within one tick. ``initialise`` grabs the camera image (on the tick
thread, where the backend is safe to touch; RGB-D when the VLM says ``needs_depth``, never the
simulator's segmentation) and starts the query on a daemon thread; ``update`` returns RUNNING
until the future is done, then checks the answer against the allowed answers and the key's
declaration and writes it to the blackboard.

The query carries the TA-CoT context: the layer the question sits in and what the tree's other
questions have concluded so far (``{"layer": "attribute", "concluded": {"category": "dress"}}``).
It goes through :func:`tracer_bt.tacot.asking.ask_checked` (one re-ask on an unusable reply)
and a per-run :class:`~tracer_bt.tacot.asking.AnswerCache` (one answer per question and
observation). The journal gets a ``vlm_query`` event when the query starts, a ``vlm_reply``
(every attempt's raw reply and latency) when it ends, then ``vlm_answer`` or ``vlm_failure``.
"""

from __future__ import annotations

import concurrent.futures
import threading
import weakref
from collections.abc import Callable, Sequence
from typing import Any, ClassVar

import py_trees

from tracer_bt.blackboard import TypedBlackboard
from tracer_bt.context import RunContext
from tracer_bt.node_kinds import NodeKind
from tracer_bt.protocols import VLMQuery, camera_frame
from tracer_bt.tacot._context import ContextMixin
from tracer_bt.tacot.asking import AnswerCache, Attempt, UnusableReply, ask_checked

__all__ = ["Ask"]

Status = py_trees.common.Status

_CACHES: dict[int, AnswerCache] = {}  # id(RunContext) -> its cache, dropped with the context


def _cache_of(context: RunContext) -> AnswerCache:
    """The answer cache of one run (a RunContext is unhashable, hence the id and finalizer)."""
    cache = _CACHES.get(id(context))
    if cache is None:
        cache = _CACHES[id(context)] = AnswerCache()
        weakref.finalize(context, _CACHES.pop, id(context), None)
    return cache


def _ask_cached(vlm: Any, query: VLMQuery, cache: AnswerCache) -> tuple[Any, list[Attempt], bool]:
    """(answer, attempts, from_cache) of ``query``; runs on the query's thread."""
    cacheable = bool(getattr(vlm, "cache_answers", False))
    hit = cache.get(query) if cacheable else None
    if hit is not None:
        return hit, [], True
    reply, attempts = ask_checked(vlm, query)
    if cacheable:
        cache.put(query, reply)
    return reply, attempts, False


def _submit(ask: Callable[[VLMQuery], Any], query: VLMQuery) -> concurrent.futures.Future[Any]:
    """Run ``ask(query)`` on a daemon thread; the future holds its answer or exception.

    A daemon thread per query (not a pool): a VLM call that hangs must never keep the process
    alive after a halt or Ctrl-C, and a thread costs microseconds against a VLM's latency.
    """
    future: concurrent.futures.Future[Any] = concurrent.futures.Future()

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

    providers: ClassVar[tuple[str, ...]] = ("vlm",)  # what a run must open for it
    node_kind: ClassVar[NodeKind] = NodeKind.ASK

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
        self._future: concurrent.futures.Future[Any] | None = None
        self._fresh = False  # the query was started in this tick
        self._asked_keys: tuple[str, ...] | None = None  # keys the tree's asks write

    def tacot_context(self) -> dict[str, Any]:
        """The layer this question is in and what the tree's other asks concluded so far."""
        layer, node = "", self.parent
        while node is not None and not layer:
            layer = getattr(node, "layer_kind", "")
            node = node.parent
        if self._asked_keys is None:
            root: py_trees.behaviour.Behaviour = self
            while root.parent is not None:
                root = root.parent
            keys = dict.fromkeys(n.key for n in root.iterate() if isinstance(n, Ask))
            self._asked_keys = tuple(k for k in keys if k != self.key)
        concluded = {}
        for key in self._asked_keys:
            value = self.blackboard.get(key) if key in self.blackboard.specs else None
            if value is not None:
                concluded[key] = value
        return {"layer": layer, "concluded": concluded}

    def initialise(self) -> None:
        self.reason, self.answer = "", None
        vlm = self.context.vlm
        if vlm is None:
            self.reason = "no VLM in the run context"
            return
        image = frame = None
        if self.context.robot is not None:
            depth = bool(getattr(vlm, "needs_depth", False))
            got = camera_frame(self.context.robot, depth=depth, segmentation=False)
            image, frame = got.rgb, (got if depth else None)
        context = self.tacot_context()
        query = VLMQuery(
            self.question, self.answers, topic=self.key, image=image, context=context, frame=frame
        )
        self.context.record(
            "vlm_query",
            node=self.name,
            key=self.key,
            question=self.question,
            answers=list(self.answers),
            context=context,
        )
        cache = _cache_of(self.context)
        self._future = _submit(lambda q: _ask_cached(vlm, q, cache), query)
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
            reply, attempts, cached = future.result()
        except UnusableReply as exc:
            self.context.record("vlm_reply", node=self.name, key=self.key, raw=exc.raw)
            return self._fail(str(exc))
        except Exception as exc:  # noqa: BLE001 - any backend failure fails the leaf, named
            return self._fail(f"VLM failed: {type(exc).__name__}: {exc}")
        answer = reply.answer
        self.context.record(
            "vlm_reply",
            node=self.name,
            key=self.key,
            answer=answer,
            confidence=reply.confidence,
            raw=reply.raw,
            latency_s=reply.latency_s,
            cached=cached,
            attempts=[a.to_dict() for a in attempts],
        )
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

    def background(self) -> concurrent.futures.Future[Any] | None:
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
