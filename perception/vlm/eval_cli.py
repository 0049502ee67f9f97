"""``tracer-bt eval-cot``: how well VLM backends answer the universal tree's questions.

    tracer-bt eval-cot --vlm vision openai --n 30 --texture plaid print --json cot.json

renders ``--n`` randomised scenes (objects in turn, seeds from ``--seed``, textures cycled),
each in its initial state and after every move of its task, some only part of the way
(perception/vlm/scenes.py), and puts to every backend the questions the tree asks along the
true path, with the TA-CoT context of that backend's own earlier answers, re-asking once on an
unusable reply as the ``ask`` node does. It prints accuracy per question, per layer and for
whole paths, one column per backend (the paper's comparison of models), writes one confusion
matrix per backend and question as a PNG into ``--out-dir``, and the numbers as JSON.
``--data DIR`` scores saved states (``vision_data``) instead of rendering.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

__all__ = ["EXAMPLES", "HELP", "add_arguments", "main"]

HELP = "score VLM backends on the TA-CoT questions of rendered scenes"
EXAMPLES = """examples:
  tracer-bt eval-cot --vlm vision --n 15                  one scene per object, offline backend
  tracer-bt eval-cot --vlm vision oracle --n 30 --json cot.json   side by side
  tracer-bt eval-cot --vlm openai --n 15                  a served model (TRACER_VLM_URL, ...)"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of the ``eval-cot`` verb."""
    parser.add_argument("--vlm", nargs="+", default=["vision"], help="backends to compare")
    parser.add_argument("--n", type=int, default=15, help="scenes to render (15: one each)")
    parser.add_argument(
        "--texture",
        nargs="*",
        default=["plaid", "print"],
        help="texture kinds or image files, cycled (default: plaid print, held out in training)",
    )
    parser.add_argument("--seed", type=int, default=5000, help="first scene seed (5000)")
    parser.add_argument("--objects", nargs="*", help="objects (default: all 15)")
    parser.add_argument("--data", type=Path, help="score saved states from this folder instead")
    parser.add_argument("--json", type=Path, help="write the numbers here")
    parser.add_argument(
        "--out-dir", type=Path, default=Path("eval-cot"), help="confusion PNGs (./eval-cot)"
    )
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="backend settings, e.g. vlm_config=vlm.yaml",
    )


def _states(args: argparse.Namespace):
    if args.data is not None:
        from tracer_bt.perception.vlm.vision_data import load_states

        yield from load_states(args.data)
        return
    from tracer_bt.perception.vlm.scenes import PLANS, scene_states

    objects = args.objects or list(PLANS)
    for i in range(args.n):
        name = objects[i % len(objects)]
        texture = args.texture[i % len(args.texture)] if args.texture else None
        for s in scene_states([name], [args.seed + i], textures=[texture], size=(640, 480)):
            yield s.frame, s.truth, {"object": name, "seed": s.seed, "step": s.step}


class _Session:
    """What a VLM factory may read: ``options.extra`` (``--set``); no robot, no world."""

    robot = None
    world = None

    def __init__(self, extra: dict[str, Any]):
        self.options = type("Options", (), {"extra": extra})()


def _ask_path(vlm: Any, frame, truth: dict, questions: dict) -> tuple[dict, list[float]]:
    from tracer_bt.perception.vlm.cot_eval import path_topics

    from tracer_bt.errors import VLMError
    from tracer_bt.protocols import VLMQuery
    from tracer_bt.tacot.asking import ask_checked

    answers: dict[str, str | None] = {}
    latencies: list[float] = []
    for topic in path_topics(truth):
        q = questions[topic]
        concluded = {t: a for t, a in answers.items() if a is not None}
        context = {"layer": q.layer, "concluded": concluded}
        query = VLMQuery(q.question, q.answers, topic, frame.rgb, context, frame)
        try:
            reply, _ = ask_checked(vlm, query)
            answers[topic] = reply.answer
            latencies.append(reply.latency_s)
        except VLMError as exc:
            answers[topic] = None
            print(f"  {topic}: {exc}")
    return answers, latencies


def main(args: argparse.Namespace) -> int:
    """Run the verb: 0 when every backend was scored, 2 on a bad backend or setting."""
    import numpy as np
    from tracer_bt.perception.vlm.cot_eval import confusion_png, score, tree_questions

    from tracer_bt.errors import TracerError
    from tracer_bt.providers import VLMS

    extra = {}
    for item in args.set:
        key, sep, value = item.partition("=")
        if not sep:
            print(f"tracer-bt eval-cot: --set {item!r}: expected KEY=VALUE")
            return 2
        extra[key] = value
    questions = tree_questions()
    layers = {t: q.layer for t, q in questions.items()}
    try:
        vlms = {name: VLMS.resolve(name)(_Session(extra)) for name in args.vlm}
    except TracerError as exc:
        print(f"tracer-bt eval-cot: {exc}")
        return 2
    records: dict[str, list] = {name: [] for name in vlms}
    latency: dict[str, list[float]] = {name: [] for name in vlms}
    start = time.perf_counter()
    count = 0
    for frame, truth, meta in _states(args):
        count += 1
        for name, vlm in vlms.items():
            answers, lat = _ask_path(vlm, frame, truth, questions)
            records[name].append((truth, answers))
            latency[name] += lat
        print(f"{time.perf_counter() - start:7.1f} s  {meta['object']} {meta['step']}", flush=True)
    args.out_dir.mkdir(parents=True, exist_ok=True)
    report: dict[str, Any] = {"states": count, "textures": args.texture, "vlms": {}}
    for name in vlms:
        s = score(records[name], layers)
        acc = s.accuracy()
        acc["ms_per_question"] = float(np.mean(latency[name]) * 1000) if latency[name] else None
        report["vlms"][name] = acc
        for topic, matrix in s.confusion.items():
            confusion_png(matrix, f"{name}: {topic}", args.out_dir / f"{name}-{topic}.png")
    _print_table(report)
    if args.json:
        args.json.write_text(json.dumps(report, indent=1))
        print(f"wrote {args.json}")
    return 0


def _print_table(report: dict) -> None:
    names = list(report["vlms"])

    def cell(v: float | None) -> str:
        return "   -  " if v is None else f"{100 * v:5.1f}%"

    print(f"\n{report['states']} states    " + "  ".join(f"{n:>10}" for n in names))
    topics = sorted({t for r in report["vlms"].values() for t in r["per_question"]})
    for t in topics:
        row = [cell(report["vlms"][n]["per_question"].get(t)) for n in names]
        print(f"  {t:<18}" + "  ".join(f"{c:>10}" for c in row))
    for layer in ("type", "structure", "attribute", "finalization"):
        row = [cell(report["vlms"][n]["per_layer"].get(layer)) for n in names]
        print(f"  layer {layer:<12}" + "  ".join(f"{c:>10}" for c in row))
    for key, label in (("question_mean", "question mean"), ("whole_path", "whole path")):
        row = [cell(report["vlms"][n][key]) for n in names]
        print(f"  {label:<18}" + "  ".join(f"{c:>10}" for c in row))
    row = [
        "   -  " if r["ms_per_question"] is None else f"{r['ms_per_question']:6.1f}"
        for r in report["vlms"].values()
    ]
    print("  ms / question     " + "  ".join(f"{c:>10}" for c in row))
