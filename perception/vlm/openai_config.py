"""Settings of ``--vlm openai``: a YAML file and the environment, the key kept secret.

Where each setting comes from, later ones winning: the defaults below; the YAML file named by
``--set vlm_config=FILE`` or ``TRACER_VLM_CONFIG``; the environment (``TRACER_VLM_URL``,
``TRACER_VLM_MODEL``, ``TRACER_VLM_API_KEY``). The key is read from the environment, or from
the variable that the file's ``api_key_env`` names; a key written into the file itself is
refused (files get committed and journalled). It is held in a :class:`Secret`, whose ``repr``
and ``str`` never show it, so it reaches no journal, traceback or error message.

Constrained answers (``constrain``), by what the server supports:

- ``structured_outputs``: vLLM >= 0.12, ``"structured_outputs": {"choice": [...]}``;
- ``guided_choice``: older vLLM, ``"guided_choice": [...]``;
- ``json_schema``: ``response_format`` with a JSON schema whose ``answer`` is an enum (vLLM,
  LMDeploy, SGLang, Ollama's ``/v1``);
- ``none``: free text, read by :func:`tracer_bt.perception.vlm.answers.match_answer`.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from tracer_bt.errors import VLMError, did_you_mean

__all__ = ["CONSTRAINTS", "OpenAIConfig", "Secret", "load_config"]

CONSTRAINTS = ("structured_outputs", "guided_choice", "json_schema", "none")


class Secret:
    """A string that prints as ``***``; ``reveal()`` gives it to the HTTP header only."""

    __slots__ = ("_value",)

    def __init__(self, value: str):
        self._value = value

    def reveal(self) -> str:
        """The secret itself."""
        return self._value

    def __bool__(self) -> bool:
        return bool(self._value)

    def __repr__(self) -> str:
        return "Secret('***')" if self._value else "Secret('')"

    __str__ = __repr__


@dataclass(frozen=True)
class OpenAIConfig:
    """One server and how to talk to it.

    Attributes:
        url: base URL of the API (``http://127.0.0.1:8000/v1``); ``/chat/completions`` is added.
        model: the served model name.
        api_key: bearer token (empty: no ``Authorization`` header).
        constrain: how answers are constrained (see :data:`CONSTRAINTS`).
        timeout_s: one HTTP request's time limit [s].
        retries: further tries after a timeout, refused connection, HTTP 429 or 5xx.
        backoff_s: wait before the first retry [s], doubled each time.
        budget: most queries per run (0: no limit); a spent budget fails the ask.
        max_tokens: reply length limit.
        temperature: sampling temperature (0: the most likely answer).
        image_max_side: images are downscaled so their longer side is at most this [px].
        prompts: the prompts file (empty: the installed ``tacot.prompts.yaml``).
    """

    url: str = "http://127.0.0.1:8000/v1"
    model: str = ""
    api_key: Secret = field(default_factory=lambda: Secret(""), repr=False)
    constrain: str = "json_schema"
    timeout_s: float = 30.0
    retries: int = 2
    backoff_s: float = 0.5
    budget: int = 0
    max_tokens: int = 32
    temperature: float = 0.0
    image_max_side: int = 640
    prompts: str = ""

    def describe(self) -> dict[str, Any]:
        """Everything but the key (for the journal): whether a key is set."""
        out = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "api_key"}
        out["api_key_set"] = bool(self.api_key)
        return out


_NUMBERS = {"timeout_s": float, "backoff_s": float, "temperature": float}
_INTS = ("retries", "budget", "max_tokens", "image_max_side")


def _from_file(path: Path) -> dict[str, Any]:
    import yaml

    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise VLMError(f"vlm config {path}: cannot read it: {exc}") from None
    if not isinstance(data, dict):
        raise VLMError(f"vlm config {path}: expected a mapping of settings, got {data!r}")
    return data


def load_config(
    path: str | Path | None = None, env: Mapping[str, str] | None = None
) -> OpenAIConfig:
    """Settings from ``path`` (or ``TRACER_VLM_CONFIG``), then the environment.

    Raises:
        VLMError: an unreadable file, an unknown or mistyped setting (named, with "did you
            mean"), a key written into the file, a bad ``constrain`` or no model.
    """
    env = os.environ if env is None else env
    path = path or env.get("TRACER_VLM_CONFIG") or None
    data = _from_file(Path(path)) if path else {}
    where = f"vlm config {path}" if path else "vlm settings"
    if "api_key" in data:
        raise VLMError(
            f"{where}: 'api_key' must not be written in a file; set TRACER_VLM_API_KEY or name "
            "the variable that holds it with 'api_key_env'"
        )
    key_env = str(data.pop("api_key_env", "TRACER_VLM_API_KEY"))
    known = [f.name for f in fields(OpenAIConfig) if f.name != "api_key"]
    values: dict[str, Any] = {}
    for name, value in data.items():
        if name not in known:
            hint = did_you_mean(str(name), known) or f"settings: {', '.join(known)}, api_key_env"
            raise VLMError(f"{where}: unknown setting {name!r} ({hint})")
        values[name] = value
    for name, var in (("url", "TRACER_VLM_URL"), ("model", "TRACER_VLM_MODEL")):
        if env.get(var):
            values[name] = env[var]
    for name in values:
        kind = _NUMBERS.get(name) or (int if name in _INTS else str)
        try:
            values[name] = kind(values[name])
        except (TypeError, ValueError):
            raise VLMError(
                f"{where}: {name} must be {kind.__name__}, got {values[name]!r}"
            ) from None
    config = OpenAIConfig(**values, api_key=Secret(env.get(key_env, "")))
    if config.constrain not in CONSTRAINTS:
        hint = did_you_mean(config.constrain, CONSTRAINTS)
        raise VLMError(
            f"{where}: constrain {config.constrain!r} is not one of {list(CONSTRAINTS)}"
            + (f" ({hint})" if hint else "")
        )
    if not config.model:
        raise VLMError(
            f"{where}: no model named; set TRACER_VLM_MODEL or 'model:' in the file "
            "(the name the server serves, e.g. OpenGVLab/InternVL2-2B)"
        )
    if not config.url.startswith(("http://", "https://")):
        raise VLMError(f"{where}: url must start with http:// or https://, got {config.url!r}")
    return config
