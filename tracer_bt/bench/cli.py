"""``tracer-bt bench``: the success-rate bench of the simulated tasks (see
:mod:`tracer_bt.bench.harness`).

Example::

    tracer-bt bench --seeds 10 --jobs 2            # fold_towel, fold_tshirt, fold_hoodie
    tracer-bt bench fold_hoodie --seeds 3 --json out.json
"""

from __future__ import annotations

import argparse
from pathlib import Path

from tracer_bt.bench.harness import (
    DEFAULT_TASKS,
    bench_table,
    print_progress,
    run_bench,
    summarise,
    to_json,
)

__all__ = ["EXAMPLES", "HELP", "add_arguments", "main"]

HELP = "benchmark skills and trees in simulation"
EXAMPLES = """examples:
  tracer-bt bench                                 every task, 10 seeds each
  tracer-bt bench fold_towel --seeds 3 --jobs 2 --json towel.json"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The bench's options."""
    parser.add_argument("tasks", nargs="*", default=list(DEFAULT_TASKS), help="task trees")
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0..N-1 per task")
    parser.add_argument("--first-seed", type=int, default=0, help="first seed")
    parser.add_argument("--jobs", type=int, default=1, help="runs at a time (processes)")
    parser.add_argument("--perception", default="oracle", help="affordance model")
    parser.add_argument("--vlm", default="oracle", help="VLM")
    parser.add_argument("--timeout", type=float, default=240.0, help="tree-time limit per run [s]")
    parser.add_argument("--bar", type=float, default=0.9, help="success rate each task must reach")
    parser.add_argument("--out", type=Path, default=Path("runs/bench"), help="run folders")
    parser.add_argument("--json", type=Path, help="also write the JSON result here")


def main(args: argparse.Namespace) -> int:
    """Run the bench; exit 0 when every task meets the bar, 1 otherwise."""
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    runs = run_bench(
        args.tasks,
        seeds,
        args.out,
        jobs=args.jobs,
        perception=args.perception,
        vlm=args.vlm,
        timeout_s=args.timeout,
        progress=print_progress(),
    )
    summary = summarise(runs, args.bar)
    text = to_json(runs, summary)
    print(text if args.json is None else f"JSON: {args.json}")
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(text, encoding="utf-8")
    print(bench_table(summary))
    return 0 if all(s["meets_bar"] for s in summary.values()) else 1
