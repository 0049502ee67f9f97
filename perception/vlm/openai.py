"""``--vlm openai``: any OpenAI-compatible chat-completions server (vLLM, LMDeploy, SGLang,
Ollama) behind the ``ask`` nodes.

One query is one ``POST {url}/chat/completions``: the TA-CoT prompt (tracer_bt/perception/vlm/
prompts.py) as text and the camera image as a base64 PNG data URL in the user message; the
answer is ``choices[0].message.content``, constrained on the server where it can be
(openai_config.py) and otherwise read out of free text (answers.py). Standard library HTTP
only: one request at a time needs no client library.

Failures say what happened and never show the key: a refused connection (with the URL), a
timeout, HTTP 4xx / 5xx with the server's own message (vLLM's "At most 1 image(s)" gets the
option that lifts it), a body that is not JSON, no choices. Timeouts, refused connections,
HTTP 429 and 5xx are retried with exponential backoff; a per-run budget caps the queries.
A reply that names no allowed answer raises
:class:`~tracer_bt.tacot.asking.UnusableReply`, which the ask node re-asks once.
"""

from __future__ import annotations

import base64
import json
import socket
import threading
import time
import urllib.error
import urllib.request
from typing import Any

import numpy as np
from tracer_bt.perception.vlm.answers import match_answer
from tracer_bt.perception.vlm.openai_config import OpenAIConfig, load_config
from tracer_bt.perception.vlm.prompts import Prompts, load_prompts

from tracer_bt.errors import VLMError
from tracer_bt.protocols import VLMAnswer, VLMQuery
from tracer_bt.tacot.asking import UnusableReply

__all__ = ["OpenAIVLM", "png_data_url"]


def png_data_url(image: np.ndarray, max_side: int = 640) -> str:
    """``data:image/png;base64,...`` of an (H, W, 3) uint8 RGB image, downscaled to fit."""
    import cv2

    h, w = image.shape[:2]
    if max(h, w) > max_side:
        s = max_side / max(h, w)
        image = cv2.resize(image, (round(w * s), round(h * s)), interpolation=cv2.INTER_AREA)
    ok, png = cv2.imencode(".png", cv2.cvtColor(np.ascontiguousarray(image), cv2.COLOR_RGB2BGR))
    if not ok:
        raise VLMError("could not encode the camera image as PNG")
    return "data:image/png;base64," + base64.b64encode(png.tobytes()).decode("ascii")


class _Retry(Exception):
    """A failure worth another try (timeout, refused, 429, 5xx)."""


class OpenAIVLM:
    """The VLM seam over an OpenAI-compatible server; ``factory(session)`` of ``--vlm``."""

    cache_answers = True  # the answer is a function of the image and the prompt

    def __init__(self, session: Any = None, *, config: OpenAIConfig | None = None):
        if config is None:
            extra = getattr(getattr(session, "options", None), "extra", None) or {}
            config = load_config(extra.get("vlm_config"))
        self.config = config
        from tracer_bt.perception.vlm.scenes import TOPICS

        self.prompts: Prompts = load_prompts(config.prompts or None, topics=TOPICS)
        self.endpoint = config.url.rstrip("/") + "/chat/completions"
        self.queries = 0
        self._lock = threading.Lock()

    def describe(self) -> dict[str, Any]:
        """Settings without the key (safe to journal)."""
        return {"vlm": "openai", **self.config.describe()}

    # -- request -----------------------------------------------------------------------------
    def request_body(self, query: VLMQuery) -> dict[str, Any]:
        """The chat-completions body of ``query`` (the constraint as configured)."""
        system, user = self.prompts.render(
            query.topic, query.question, query.answers, query.context
        )
        content: list[dict[str, Any]] = [{"type": "text", "text": user}]
        for image in query.images:
            url = png_data_url(image, self.config.image_max_side)
            content.append({"type": "image_url", "image_url": {"url": url}})
        body: dict[str, Any] = {
            "model": self.config.model,
            "messages": [
                {"role": "system", "content": system},
                {"role": "user", "content": content},
            ],
            "max_tokens": self.config.max_tokens,
            "temperature": self.config.temperature,
        }
        answers = list(query.answers)
        if self.config.constrain == "structured_outputs":
            body["structured_outputs"] = {"choice": answers}
        elif self.config.constrain == "guided_choice":
            body["guided_choice"] = answers
        elif self.config.constrain == "json_schema":
            schema = {
                "type": "object",
                "properties": {"answer": {"type": "string", "enum": answers}},
                "required": ["answer"],
                "additionalProperties": False,
            }
            body["response_format"] = {
                "type": "json_schema",
                "json_schema": {"name": "answer", "schema": schema, "strict": True},
            }
        return body

    # -- the seam ----------------------------------------------------------------------------
    def ask(self, query: VLMQuery) -> VLMAnswer:
        """Put ``query`` to the server; the reply mapped onto one of ``query.answers``.

        Raises:
            UnusableReply: the reply names no allowed answer (quoted).
            VLMError: the server could not be reached or answered with an error.
        """
        with self._lock:
            if self.config.budget and self.queries >= self.config.budget:
                raise VLMError(
                    f"VLM query budget spent: {self.config.budget} queries this run "
                    "(raise 'budget' in the vlm config, 0 = no limit)"
                )
            self.queries += 1
        start = time.perf_counter()
        data = json.dumps(self.request_body(query)).encode()
        text = self._post_with_retries(data)
        latency = time.perf_counter() - start
        content = self._content(text)
        answer = match_answer(content, query.answers)
        if answer is None:
            raise UnusableReply(
                f"VLM reply names none of {list(query.answers)}: {content[:200]!r}", content
            )
        exact = content.strip() == answer or _json_answer(content) == answer
        return VLMAnswer(answer, 1.0 if exact else 0.5, content, latency)

    # -- transport ---------------------------------------------------------------------------
    def _post_with_retries(self, data: bytes) -> str:
        delay, tries = self.config.backoff_s, self.config.retries + 1
        for attempt in range(tries):
            try:
                return self._post(data)
            except _Retry as exc:
                if attempt == tries - 1:
                    raise VLMError(f"{exc} (tried {tries} times)") from None
                time.sleep(delay)
                delay *= 2
        raise AssertionError("unreachable")

    def _post(self, data: bytes) -> str:
        headers = {"Content-Type": "application/json"}
        if self.config.api_key:
            headers["Authorization"] = "Bearer " + self.config.api_key.reveal()
        request = urllib.request.Request(self.endpoint, data=data, headers=headers, method="POST")
        where = f"VLM server {self.endpoint}"
        try:
            with urllib.request.urlopen(request, timeout=self.config.timeout_s) as response:
                return response.read().decode("utf-8", "replace")
        except urllib.error.HTTPError as exc:
            message = _server_message(exc.read().decode("utf-8", "replace"))
            text = f"{where}: HTTP {exc.code} {exc.reason}: {message}"
            if "at most" in message.lower() and "image" in message.lower():
                text += " (start vLLM with --limit-mm-per-prompt image=2 to allow more)"
            if exc.code == 429 or exc.code >= 500:
                raise _Retry(self._redact(text)) from None
            raise VLMError(self._redact(text)) from None
        except TimeoutError:
            raise _Retry(f"{where}: no reply within {self.config.timeout_s:g} s") from None
        except urllib.error.URLError as exc:
            reason = exc.reason
            if isinstance(reason, (TimeoutError, socket.timeout)):
                raise _Retry(f"{where}: no reply within {self.config.timeout_s:g} s") from None
            if isinstance(reason, ConnectionRefusedError):
                raise _Retry(
                    f"{where}: connection refused (is the server running? docs/vlm.md shows "
                    "how to start one)"
                ) from None
            raise _Retry(self._redact(f"{where}: cannot connect: {reason}")) from None
        except ConnectionError as exc:
            raise _Retry(f"{where}: connection failed: {type(exc).__name__}") from None

    def _content(self, text: str) -> str:
        where = f"VLM server {self.endpoint}"
        try:
            body = json.loads(text)
        except ValueError:
            raise VLMError(self._redact(f"{where}: reply is not JSON: {text[:200]!r}")) from None
        choices = body.get("choices") if isinstance(body, dict) else None
        if not choices:
            raise VLMError(self._redact(f"{where}: reply has no choices: {text[:200]!r}"))
        try:
            content = choices[0]["message"]["content"]
        except (KeyError, TypeError, IndexError):
            raise VLMError(
                self._redact(f"{where}: reply has no choices[0].message.content: {text[:200]!r}")
            ) from None
        return content if isinstance(content, str) else ""

    def _redact(self, text: str) -> str:
        key = self.config.api_key.reveal()
        return text.replace(key, "***") if key else text


def _server_message(text: str) -> str:
    """The message of an error body (OpenAI ``{"error": {"message"}}``, FastAPI ``detail``)."""
    try:
        body = json.loads(text)
    except ValueError:
        return text[:300].strip() or "(empty body)"
    if isinstance(body, dict):
        error = body.get("error")
        if isinstance(error, dict) and error.get("message"):
            return str(error["message"])
        for key in ("message", "detail", "error"):
            if body.get(key):
                return str(body[key])
    return text[:300]


def _json_answer(content: str) -> str | None:
    try:
        data = json.loads(content)
    except ValueError:
        return None
    return data.get("answer") if isinstance(data, dict) else None
