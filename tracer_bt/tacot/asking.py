"""Putting one question to a VLM: the answer constrained to the choices, one re-ask, a cache.

The ``ask`` leaf (tracer_bt/tacot/ask.py) runs :func:`ask_checked` off the tick. A backend may
reply with something that maps to none of the allowed answers (a free-text model rambling, a
server ignoring its constrained-decoding option): that reply is *unusable*, and one unusable
reply is common enough with small VLMs that the query is asked once more, with the previous
reply in the context so a prompt can say "answer with one word". A second unusable reply
fails the leaf with the reply quoted, so the journal shows what the model said.

Errors that are not about the reply (a refused connection, an HTTP 500, a spent query budget)
are not re-asked here: the backend has already retried what is worth retrying.

:class:`AnswerCache` keeps the answers of one observation: the same question about the same
frame (byte-identical RGB and depth, i.e. nothing moved: one step of the task) is answered
once. A new frame clears it; a query without an image is never cached. Only backends whose
answer is a function of the image and the question say so (``cache_answers = True``: the
vision and OpenAI-compatible backends); a scripted or oracle backend may answer differently
about an unchanged image (a test's fake camera, a state the camera cannot see) and is asked
every time.
"""

from __future__ import annotations

import dataclasses
import hashlib
import threading
import time
from collections.abc import Hashable, Mapping
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from tracer_bt.errors import VLMError
from tracer_bt.protocols import VLM, VLMAnswer, VLMQuery

__all__ = ["AnswerCache", "Attempt", "UnusableReply", "ask_checked", "observation_digest"]

#: How many times a question is put before an unusable reply fails it (the first + one re-ask).
TRIES = 2


class UnusableReply(VLMError):
    """The backend replied, but with no allowed answer; ``raw`` is what it said."""

    def __init__(self, message: str, raw: str = ""):
        super().__init__(message)
        self.raw = raw


@dataclass(frozen=True)
class Attempt:
    """One try of a query: the answer (None when unusable), the raw reply, latency [s], why."""

    answer: str | None
    raw: str
    latency_s: float
    problem: str = ""

    def to_dict(self) -> dict[str, Any]:
        """Journal form."""
        return dataclasses.asdict(self)


def ask_checked(vlm: VLM, query: VLMQuery) -> tuple[VLMAnswer, list[Attempt]]:
    """``vlm.ask(query)``, re-asked once on an unusable reply; the answer is one of the choices.

    Returns:
        The accepted answer (``latency_s`` filled in from the wall clock when the backend left
        it 0) and every attempt, the accepted one last.

    Raises:
        UnusableReply: two unusable replies; the message quotes the last one.
        VLMError: the backend failed otherwise (passed through unchanged).
    """
    attempts: list[Attempt] = []
    current = query
    for _ in range(TRIES):
        start = time.perf_counter()
        try:
            reply = vlm.ask(current)
        except UnusableReply as exc:
            attempts.append(Attempt(None, exc.raw, time.perf_counter() - start, str(exc)))
        else:
            latency = getattr(reply, "latency_s", 0.0) or time.perf_counter() - start
            answer = getattr(reply, "answer", None)
            raw = str(getattr(reply, "raw", ""))
            if answer in query.answers:
                attempts.append(Attempt(answer, raw, latency))
                confidence = float(getattr(reply, "confidence", 1.0))
                return VLMAnswer(answer, confidence, raw, latency), attempts
            problem = f"answered {answer!r}, not one of {list(query.answers)}"
            attempts.append(Attempt(None, raw, latency, problem))
        context = {**query.context, "previous_reply": attempts[-1].raw}
        current = dataclasses.replace(query, context=context)
    last = attempts[-1]
    raise UnusableReply(
        f"VLM {last.problem} (asked {TRIES} times; last reply: {_quote(last.raw)})", last.raw
    )


def _quote(raw: str, limit: int = 200) -> str:
    text = raw if len(raw) <= limit else raw[:limit] + "..."
    return repr(text)


def observation_digest(query: VLMQuery) -> str:
    """A digest of what the query looks at (RGB, and depth when present): equal = same state."""
    h = hashlib.blake2b(digest_size=16)
    for array in (query.image, getattr(query.frame, "depth", None)):
        if array is not None:
            a = np.ascontiguousarray(array)
            h.update(str(a.shape).encode())
            h.update(a.data)
    return h.hexdigest()


class AnswerCache:
    """Answers of the current observation, keyed by the question; thread-safe."""

    def __init__(self) -> None:
        self._digest: str | None = None
        self._answers: dict[Hashable, VLMAnswer] = {}
        self._lock = threading.Lock()

    @staticmethod
    def key(query: VLMQuery) -> tuple[str, Hashable]:
        """(observation digest, question key) of a query."""
        # Ask.tacot_context puts the other asks' answers there as a mapping (key -> answer).
        concluded = cast(Mapping[Any, Any], query.context.get("concluded", {}))
        items = tuple(sorted((str(k), str(v)) for k, v in dict(concluded).items()))
        return observation_digest(query), (query.topic, query.question, query.answers, items)

    def get(self, query: VLMQuery) -> VLMAnswer | None:
        """The cached answer of this question about this observation, if any.

        A query without an image has no observation to compare: never cached.
        """
        if query.image is None:
            return None
        digest, question = self.key(query)
        with self._lock:
            return self._answers.get(question) if digest == self._digest else None

    def put(self, query: VLMQuery, answer: VLMAnswer) -> None:
        """Keep ``answer``; a query about a new observation drops the old observation's."""
        if query.image is None:
            return
        digest, question = self.key(query)
        with self._lock:
            if digest != self._digest:
                self._digest, self._answers = digest, {}
            self._answers[question] = answer
