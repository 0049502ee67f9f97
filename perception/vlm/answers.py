"""Reading an answer out of a model's free text: "Yes.", "**yes**", "The answer is: long".

A server without constrained decoding (or a model that ignores it) replies in prose. The rules,
in order, over the reply lower-cased with markdown emphasis, quotes and trailing punctuation
removed:

1. the whole reply is an answer (``"Yes."`` -> ``yes``);
2. a JSON object with an ``answer`` field (what ``response_format`` asks for);
3. the text after the last "answer is" / "answer:" starts with an answer;
4. exactly one answer occurs as a whole word (``long_T-shirt`` and ``short_T-shirt`` both
   contain ``T-shirt``: whole-word matches of the longer answers win over their parts).

Anything else, including two different answers mentioned ("not long but short"), is
unusable: the caller re-asks rather than guess.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence

__all__ = ["match_answer"]

# markdown emphasis and quotes; underscores only at a word's edge (``long_T-shirt`` keeps its own)
_NOISE = re.compile(r"[*`\"'“”‘’]+|(?<!\w)_+|_+(?!\w)")
_LEAD = re.compile(r"(?:final\s+)?answer\s*(?:is|:)\s*:?\s*", re.IGNORECASE)


def _clean(text: str) -> str:
    return _NOISE.sub("", text).strip().strip(".!?,;: \n\t").lower()


def _word(answer: str) -> re.Pattern:
    return re.compile(r"(?<![\w-])" + re.escape(answer.lower()) + r"(?![\w-])")


def match_answer(text: str, answers: Sequence[str]) -> str | None:
    """The one allowed answer that ``text`` gives, or None when it gives none or several."""
    by_lower = {a.lower(): a for a in answers}
    cleaned = _clean(text)
    if cleaned in by_lower:
        return by_lower[cleaned]
    try:
        data = json.loads(text.strip().removeprefix("```json").strip("`\n "))
    except (ValueError, TypeError):
        data = None
    if isinstance(data, dict) and isinstance(data.get("answer"), str):
        return by_lower.get(_clean(data["answer"]))
    leads = list(_LEAD.finditer(text))
    if leads:
        tail = _clean(text[leads[-1].end() :])
        for answer in sorted(by_lower, key=len, reverse=True):
            if tail == answer or re.match(re.escape(answer) + r"(?![\w-])", tail):
                return by_lower[answer]
    lowered = _NOISE.sub("", text).lower()
    found: list[str] = []
    for answer in sorted(by_lower, key=len, reverse=True):
        spans = [m.span() for m in _word(answer).finditer(lowered)]
        if spans:
            found.append(answer)
            for start, end in spans:  # blank it so a shorter answer inside it is not counted
                lowered = lowered[:start] + " " * (end - start) + lowered[end:]
    return by_lower[found[0]] if len(found) == 1 else None
