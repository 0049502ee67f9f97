"""TA-CoT prompts from YAML: one text per question and per layer, edited beside the tree.

``trees/tacot.prompts.yaml`` (installed with the trees) holds what the OpenAI-compatible
backend says to the model. Following the paper's TA-CoT prompting, a prompt is built from:

- ``system``: the model's role;
- ``layers.<kind>``: what the question's layer (type, structure, attribute, finalization)
  decides;
- ``context``: what the earlier layers concluded (``{concluded}``: ``category = cloth_hat,
  hood = yes``), left out when nothing is concluded yet;
- ``questions.<topic>``: the question (the tree's own ``question:`` text when the topic has
  none here);
- ``answer_format``: the allowed answers;
- ``retry``: added when the query is a re-ask after an unusable reply.

Placeholders: ``{question}``, ``{answers}``, ``{concluded}``, ``{layer}``,
``{previous_reply}``. :func:`load_prompts` checks keys, layer kinds and placeholders and reports
every problem with its file, line and column.
"""

from __future__ import annotations

import string
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from tracer_bt.errors import Diagnostic, TracerError, did_you_mean

__all__ = ["DEFAULT_PROMPTS", "PromptError", "Prompts", "load_prompts"]

#: The installed universal tree's prompts (``trees/tacot.prompts.yaml``).
DEFAULT_PROMPTS = Path(str(resources.files("tracer_bt.trees") / "tacot.prompts.yaml"))
_TOP = ("system", "layers", "context", "questions", "answer_format", "retry")
_LAYERS = ("type", "structure", "attribute", "finalization")
_FIELDS = ("question", "answers", "concluded", "layer", "previous_reply")


class PromptError(TracerError):
    """A prompts file with errors; ``diagnostics`` holds each one, located."""

    def __init__(self, diagnostics: list[Diagnostic]):
        self.diagnostics = diagnostics
        super().__init__("\n".join(str(d) for d in diagnostics))


@dataclass(frozen=True)
class Prompts:
    """A validated prompt set; :meth:`render` builds one query's system and user text."""

    system: str = ""
    layers: Mapping[str, str] = field(default_factory=dict)
    context: str = "Earlier layers concluded: {concluded}."
    questions: Mapping[str, str] = field(default_factory=dict)
    answer_format: str = "Answer with exactly one of: {answers}."
    retry: str = ""

    def render(
        self, topic: str, question: str, answers: tuple[str, ...], context: Mapping
    ) -> tuple[str, str]:
        """(system text, user text) for one query."""
        concluded = dict(context.get("concluded") or {})
        values = {
            "question": question,
            "answers": ", ".join(answers),
            "concluded": ", ".join(f"{k} = {v}" for k, v in concluded.items()),
            "layer": str(context.get("layer") or ""),
            "previous_reply": str(context.get("previous_reply", "")),
        }
        parts = [self.layers.get(values["layer"], "")]
        if concluded:
            parts.append(self.context)
        parts += [self.questions.get(topic, "{question}"), self.answer_format]
        if "previous_reply" in context and self.retry:
            parts.append(self.retry)
        user = "\n".join(p.format(**values) for p in parts if p)
        return self.system.format(**values), user


def _check_text(text: object, mark, where: str, file: str, out: list[Diagnostic]) -> bool:
    line, column = (mark.line, mark.column) if mark else (0, 0)
    if not isinstance(text, str):
        out.append(Diagnostic(file, line, column, where, f"expected a string, got {text!r}"))
        return False
    try:
        names = [f for _, f, _, _ in string.Formatter().parse(text) if f is not None]
    except ValueError as exc:
        out.append(
            Diagnostic(file, line, column, where, f"bad placeholder: {exc}", "write {{ for {")
        )
        return False
    ok = True
    for name in names:
        base = name.split("!")[0].split(":")[0]
        if base not in _FIELDS:
            hint = did_you_mean(base, _FIELDS) or f"placeholders: {', '.join(_FIELDS)}"
            out.append(
                Diagnostic(file, line, column, where, f"unknown placeholder {{{name}}}", hint)
            )
            ok = False
    return ok


def load_prompts(path: Path | str | None = None, topics: tuple[str, ...] = ()) -> Prompts:
    """Read and check a prompts file (default: the installed ``tacot.prompts.yaml``).

    Args:
        path: the YAML file.
        topics: the topics a ``questions`` entry may name (empty: any).

    Raises:
        PromptError: every problem found, each with file, line, column and key.
    """
    from tracer_bt.loader.yamlpos import compose

    path = Path(path) if path is not None else DEFAULT_PROMPTS
    file = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise PromptError([Diagnostic(file, 0, 0, "", f"cannot read prompts: {exc}")]) from None
    doc, out = compose(text, file)
    if doc is not None and not isinstance(doc, dict):
        out.append(Diagnostic(file, 1, 1, "", "expected a mapping with " + ", ".join(_TOP)))
    if out or doc is None:
        raise PromptError(out)
    values: dict = {}
    for key, value in doc.items():
        mark = doc.key_marks[key]
        if key not in _TOP:
            hint = did_you_mean(str(key), _TOP) or f"keys: {', '.join(_TOP)}"
            out.append(Diagnostic(file, mark.line, mark.column, str(key), "unknown key", hint))
        elif key in ("layers", "questions"):
            allowed = _LAYERS if key == "layers" else topics
            if not isinstance(value, dict):
                m = doc.marks[key]
                out.append(Diagnostic(file, m.line, m.column, key, "expected a mapping"))
                continue
            for name, body in value.items():
                km = value.key_marks[name]
                if allowed and name not in allowed:
                    kind = "layer kind" if key == "layers" else "topic"
                    hint = did_you_mean(str(name), allowed) or f"{kind}s: {', '.join(allowed)}"
                    out.append(
                        Diagnostic(
                            file, km.line, km.column, f"{key}.{name}", f"unknown {kind}", hint
                        )
                    )
                    continue
                _check_text(body, value.marks[name], f"{key}.{name}", file, out)
            values[key] = {str(k): v for k, v in value.items()}
        elif _check_text(value, doc.marks[key], key, file, out):
            values[key] = value
    if out:
        raise PromptError(out)
    return Prompts(**values)
