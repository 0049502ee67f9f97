"""Scores of the vision network on saved states: answers chosen as the backend chooses them.

``vision_train`` reports these for its training, validation and held-out folders (and for
given weights with ``--evaluate``): the path scores of ``eval-cot`` and, for the states a run
recorded at an ask, the accuracy of the question asked there and its two kinds of error.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import numpy as np
from tracer_bt.perception.vlm.vision_model import HEADS, choose, probabilities
from tracer_bt.perception.vlm.vision_tables import split, tables

__all__ = ["evaluate", "predict", "reports", "yes_thresholds"]


def predict(net, grids: np.ndarray, scalars: np.ndarray) -> list[dict[str, dict[str, float]]]:
    """Per state: topic -> {answer: probability}."""
    probs = probabilities(net, grids, scalars)
    return [
        {t: dict(zip(HEADS[t], map(float, probs[t][i]))) for t in HEADS} for i in range(len(grids))
    ]


def evaluate(net, grids, scalars, truths, metas=None, yes_thresholds=None) -> dict:
    """The path scores of ``cot_eval`` (answers chosen as the backend chooses them, with
    ``yes_thresholds``); for states a run recorded at an ask (step ``ask TOPIC k``), also
    ``asked``: the accuracy of the question the tree asked there, per topic, and for yes / no
    topics ``asked_errors``: its false "yes" and false "no" (they cost a run differently).
    """
    from tracer_bt.perception.vlm.cot_eval import score, tree_questions

    layers = {t: q.layer for t, q in tree_questions().items()}
    answers = []
    for p in predict(net, grids, scalars):
        category = max(p["category"], key=p["category"].get)  # as the tree concludes it
        answers.append({t: choose(t, d, tuple(d), yes_thresholds, category) for t, d in p.items()})
    out = score(zip(truths, answers), layers).accuracy()
    asked: dict[str, list[int]] = {}
    errors: dict[str, dict[str, int]] = {}
    for truth, got, meta in zip(truths, answers, metas or ()):
        step = meta.get("step", "").split()
        if len(step) == 3 and step[0] == "ask" and truth.get(step[1]) is not None:
            topic, want = step[1], truth[step[1]]
            counts = asked.setdefault(topic, [0, 0])
            counts[0] += got[topic] == want
            counts[1] += 1
            if HEADS[topic] == ("yes", "no"):
                kinds = errors.setdefault(topic, {"false_yes": 0, "false_no": 0})
                if got[topic] != want:
                    kinds[f"false_{got[topic]}"] += 1
    if asked:
        out["asked"] = {t: c[0] / c[1] for t, c in asked.items()}
        out["asked_all"] = sum(c[0] for c in asked.values()) / sum(c[1] for c in asked.values())
        out["asked_errors"] = errors
        out["counts"]["asked"] = {t: c[1] for t, c in asked.items()}
    return out


def reports(net, args: argparse.Namespace, yes_thresholds: dict[str, float]) -> dict:
    """Validation (every folder, then each alone) and held-out accuracy of ``net``: each state
    once, grippers painted out as a run paints its arms.
    """
    report: dict = {}
    folders = list(dict.fromkeys(args.data))  # each once, in order
    if args.validate:
        part = split(tables(folders), args.validate)[1]
        report["validation"] = evaluate(net, *part, yes_thresholds)
        for folder in folders:
            part = split(tables([folder]), args.validate)[1]
            if len(part[0]):
                report[f"validation {folder}"] = evaluate(net, *part, yes_thresholds)
    for folder in args.heldout:
        report[f"heldout {folder}"] = evaluate(net, *tables([folder]), yes_thresholds)
    return report


def yes_thresholds(items: Sequence[str]) -> dict[str, float]:
    """``TOPIC=P`` or ``TOPIC:CATEGORY=P`` items of ``--yes-threshold`` as {key: P}.

    Raises:
        ValueError: not KEY=P, a topic that is not a yes / no head, an unknown category, or P
            outside (0, 1).
    """
    from tracer_bt.errors import did_you_mean

    yes_no = [t for t, classes in HEADS.items() if classes == ("yes", "no")]
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        topic, _, category = key.partition(":")
        try:
            p = float(value) if sep else float("nan")
        except ValueError:
            p = float("nan")
        if not 0.0 < p < 1.0:
            raise ValueError(f"--yes-threshold {item!r}: expected TOPIC[:CATEGORY]=P, 0 < P < 1")
        for name, known, what in (
            (topic, yes_no, "a yes / no topic"),
            (category or None, HEADS["category"], "a category"),
        ):
            if name is not None and name not in known:
                hint = did_you_mean(name, known)
                raise ValueError(
                    f"--yes-threshold {item!r}: {name!r} is not {what}"
                    f"{'; ' + hint if hint else ''} ({', '.join(known)})"
                )
        out[key] = p
    return out
