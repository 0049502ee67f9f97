"""Scoring TA-CoT answers: per question, per layer, and whole paths (the paper's comparison).

A scene state's *path* is the questions the universal tree asks on its way through that state,
given the truth: the category; then, for a hoodie, hood, hood folded, sleeve length, cuffs at
hem, final fold; for a tissue only whether it is pulled out. A path is right when every answer
along it is. Per-question and per-layer accuracy count each question on the paths where the
tree asks it; the layer of a question is the TA-CoT layer its ``ask`` sits in.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["Question", "Score", "confusion_png", "path_topics", "score", "tree_questions"]

_TOPS = ("cloth_hat", "long_T-shirt", "short_T-shirt", "cloth_sleeveless", "dress")
_SINGLE = {
    "tissue": "tissue_pulled",
    "curtains": "curtains_pulled",
    "mask": "lifted",
    "hat": "lifted",
    "bag": "lifted",
    "socks": "lifted",
    "tie": "rolled",
}


@dataclass(frozen=True)
class Question:
    """One ``ask`` of the tree: its topic, question text, answers and TA-CoT layer."""

    topic: str
    question: str
    answers: tuple[str, ...]
    layer: str


def tree_questions(tree: str = "tacot") -> dict[str, Question]:
    """Topic -> the first ``ask`` of ``tree`` that writes it (the universal tree by default)."""
    from tracer_bt.loader import load_tree
    from tracer_bt.tacot import Ask

    root = load_tree(tree).root
    out: dict[str, Question] = {}
    for node in root.iterate():
        if isinstance(node, Ask) and node.key not in out:
            layer = node.tacot_context()["layer"]
            out[node.key] = Question(node.key, node.question, node.answers, layer)
    return out


def path_topics(truth: Mapping[str, str | None]) -> tuple[str, ...]:
    """The topics the universal tree asks, in order, in a state with this truth."""
    category = truth.get("category")
    if category in _SINGLE:
        return ("category", _SINGLE[category])
    if category in _TOPS:
        path = ["category", "hood"]
        if truth.get("hood") == "yes":
            path.append("hood_folded")
        path.append("sleeve")
        path.append("cuffs_at_hem" if truth.get("sleeve") == "long" else "sleeves_at_center")
        return (*path, "final_fold")
    if category in ("pants", "shorts"):
        legs = ("legs_folded",) if truth.get("leg") == "long" else ()
        return ("category", "leg", *legs, "final_fold")
    if category == "towel":
        return ("category", "final_fold")
    return ("category",)


@dataclass
class Score:
    """Counts of one backend over a set of states."""

    per_question: dict[str, list[int]] = field(default_factory=dict)  # topic -> [right, asked]
    per_layer: dict[str, list[int]] = field(default_factory=dict)
    paths: list[int] = field(default_factory=lambda: [0, 0])
    confusion: dict[str, dict[tuple[str, str], int]] = field(default_factory=dict)

    def accuracy(self) -> dict:
        """The JSON summary: accuracies (None where nothing was asked) and the counts."""

        def ratio(c: Sequence[int]) -> float | None:
            return c[0] / c[1] if c[1] else None

        asked = sum(c[1] for c in self.per_question.values())
        right = sum(c[0] for c in self.per_question.values())
        return {
            "per_question": {t: ratio(c) for t, c in self.per_question.items()},
            "per_layer": {k: ratio(c) for k, c in self.per_layer.items()},
            "question_mean": (
                float(np.mean([ratio(c) for c in self.per_question.values()]))
                if self.per_question
                else None
            ),
            "all_questions": right / asked if asked else None,
            "whole_path": ratio(self.paths),
            "counts": {
                "questions": {t: c[1] for t, c in self.per_question.items()},
                "paths": self.paths[1],
            },
        }


def score(
    items: Iterable[tuple[Mapping[str, str | None], Mapping[str, str | None]]],
    layers: Mapping[str, str],
) -> Score:
    """Score (truth, answers) pairs; ``answers[topic]`` None counts as wrong (a failed ask)."""
    out = Score()
    for truth, answers in items:
        path_ok = True
        for topic in path_topics(truth):
            want, got = truth.get(topic), answers.get(topic)
            if want is None:
                continue
            ok = got == want
            path_ok &= ok
            for table, key in ((out.per_question, topic), (out.per_layer, layers.get(topic, "?"))):
                counts = table.setdefault(key, [0, 0])
                counts[0] += ok
                counts[1] += 1
            cell = (want, got if got is not None else "(failed)")
            matrix = out.confusion.setdefault(topic, {})
            matrix[cell] = matrix.get(cell, 0) + 1
        out.paths[0] += path_ok
        out.paths[1] += 1
    return out


def confusion_png(matrix: Mapping[tuple[str, str], int], title: str, path: Path | str) -> None:
    """Draw a confusion matrix (rows: truth, columns: answer) as a PNG with counts."""
    import cv2

    labels = sorted({a for pair in matrix for a in pair})
    n, cell, left, top = len(labels), 44, 150, 150
    img = np.full((top + n * cell + 10, left + n * cell + 10, 3), 255, np.uint8)
    peak = max(matrix.values(), default=1)
    font = cv2.FONT_HERSHEY_SIMPLEX
    cv2.putText(img, title, (8, 20), font, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, "truth \\ answer", (8, top - 8), font, 0.4, (80, 80, 80), 1, cv2.LINE_AA)
    for i, label in enumerate(labels):
        y = top + i * cell + cell // 2 + 4
        cv2.putText(img, label[:18], (6, y), font, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
        col = np.zeros((20, 140, 3), np.uint8) + 255
        cv2.putText(col, label[:18], (2, 14), font, 0.4, (0, 0, 0), 1, cv2.LINE_AA)
        rot = cv2.rotate(col, cv2.ROTATE_90_COUNTERCLOCKWISE)
        x = left + i * cell + cell // 2 - 10
        img[top - 145 : top - 5, x : x + 20] = rot
    for (truth, answer), count in matrix.items():
        i, j = labels.index(truth), labels.index(answer)
        shade = int(255 - 200 * count / peak)
        colour = (255, shade, shade) if i != j else (shade, 255, shade)  # RGB: wrong red
        y0, x0 = top + i * cell, left + j * cell
        cv2.rectangle(img, (x0, y0), (x0 + cell - 2, y0 + cell - 2), colour, -1)
        cv2.putText(
            img, str(count), (x0 + 6, y0 + cell // 2 + 5), font, 0.45, (0, 0, 0), 1, cv2.LINE_AA
        )
    cv2.imwrite(str(path), img[..., ::-1])
