"""What the runner adds to a tick: bare ``root.tick_once()`` vs the runner's watched tick.

The runner diffs every node's status, the TA-CoT labels and the blackboard after each tick and
writes the journal. This measures that overhead on trees of N trivial leaves (the baseline is
py_trees alone, in the same run) and prints JSON and a table.

    python benchmarks/bench_runner_overhead.py [--leaves 10 100 1000] [--ticks 200]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import py_trees

from tracer_bt.journal import Journal
from tracer_bt.tacot import Check, Gate
from tracer_bt.watch import TreeWatch


def make_tree(leaves: int) -> py_trees.behaviour.Behaviour:
    """Gates of (check, running leaf) under a parallel: every leaf ticks every tick."""
    children = [
        Gate(f"g{i}", Check(f"c{i}", "true", lambda: True), py_trees.behaviours.Running(f"r{i}"))
        for i in range(max(1, leaves // 2))
    ]
    return py_trees.composites.Parallel(
        "root", policy=py_trees.common.ParallelPolicy.SuccessOnAll(), children=children
    )


def per_tick(fn, ticks: int) -> float:
    start = time.perf_counter()
    for _ in range(ticks):
        fn()
    return (time.perf_counter() - start) / ticks


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--leaves", type=int, nargs="+", default=[10, 100, 1000])
    parser.add_argument("--ticks", type=int, default=200)
    args = parser.parse_args()
    rows = []
    for n in args.leaves:
        bare = make_tree(n)
        base = per_tick(bare.tick_once, args.ticks)
        root = make_tree(n)
        watch = TreeWatch(root)
        with tempfile.TemporaryDirectory() as tmp:
            journal = Journal(Path(tmp) / "journal.jsonl")

            def watched(watch: TreeWatch = watch, journal: Journal = journal) -> None:
                watch.tick()
                for record in watch.diff().records():
                    journal.write(record)
                journal.flush()

            cost = per_tick(watched, args.ticks)
            journal.close()
        nodes = sum(1 for _ in root.iterate())
        rows.append(
            {"leaves": n, "nodes": nodes, "bare_tick_us": base * 1e6, "runner_tick_us": cost * 1e6,
             "ratio": cost / base, "overhead_us_per_node": (cost - base) * 1e6 / nodes}
        )  # fmt: skip
    print(json.dumps({"ticks": args.ticks, "results": rows}, indent=2))
    print(f"\n{'nodes':>6} {'bare':>10} {'runner':>10} {'ratio':>6} {'+us/node':>9}")
    for r in rows:
        print(
            f"{r['nodes']:>6} {r['bare_tick_us']:>8.0f}us {r['runner_tick_us']:>8.0f}us "
            f"{r['ratio']:>5.2f}x {r['overhead_us_per_node']:>9.2f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
