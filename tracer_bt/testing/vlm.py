"""ScriptedVLM: answers from a script, one per query, and keeps every query."""

from __future__ import annotations

import threading
from collections.abc import Mapping
from typing import Any, ClassVar

from tracer_bt.errors import VLMError, did_you_mean
from tracer_bt.protocols import VLMAnswer, VLMQuery

__all__ = ["ScriptedVLM"]


class ScriptedVLM:
    """Answers from a script: ``{topic: answer}`` or ``{topic: [answer, answer, ...]}``.

    A list is consumed one answer per query (the last one repeats), so a feedback loop can see
    "not yet" then "done". A topic without a script gets the query's first answer. Every query
    is kept in ``queries``. Called as a VLM factory (``factory(session)``) it reads its script
    from ``session.options.extra["vlm_answers"]`` when present.
    """

    #: What ``--set`` may give it (tracer_bt.run_settings).
    SETTINGS: ClassVar[dict[str, type]] = {"vlm_answers": dict}

    def __init__(self, script: Any = None, delay_s: float = 0.0):
        if script is not None and not isinstance(script, Mapping):  # a session
            options = getattr(script, "options", None)
            script = (getattr(options, "extra", None) or {}).get("vlm_answers", {})
        self._script = {
            k: list(v) if isinstance(v, list | tuple) else [v] for k, v in (script or {}).items()
        }
        self.delay_s = delay_s
        self.queries: list[VLMQuery] = []
        self._lock = threading.Lock()

    def ask(self, query: VLMQuery) -> VLMAnswer:
        if self.delay_s:
            threading.Event().wait(self.delay_s)
        with self._lock:
            self.queries.append(query)
            answers = self._script.get(query.topic)
            answer = answers.pop(0) if answers and len(answers) > 1 else (answers or [None])[0]
        if answer is None:
            answer = query.answers[0]
        if answer not in query.answers:
            hint = did_you_mean(str(answer), query.answers) if isinstance(answer, str) else ""
            if isinstance(answer, bool):  # --set vlm_answers.k=yes is read as YAML: True
                hint = 'YAML reads unquoted yes/no as booleans: quote them, e.g. \'["no", "yes"]\''
            raise VLMError(
                f"scripted answer {answer!r} for {query.topic!r}: not one of {list(query.answers)}"
                + (f" ({hint})" if hint else "")
            )
        return VLMAnswer(answer=answer, confidence=1.0, raw=f"scripted: {answer}")
