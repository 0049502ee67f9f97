"""Start-up time of ``tracer-bt validate`` and ``show`` (target: < 0.5 s each).

Each command runs in a fresh interpreter N times; the median wall time is compared with the
baseline ``python -c pass`` measured in the same run, so the numbers travel between machines.
Prints a JSON object and a short table.

    python benchmarks/bench_startup.py [--repeat 7] [--tree fold_towel]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

TARGET_S = 0.5
ROOT = Path(__file__).resolve().parents[1]


def measure(cmd: list[str], repeat: int) -> dict:
    times = []
    code = None
    for _ in range(repeat):
        start = time.perf_counter()
        done = subprocess.run(cmd, capture_output=True, cwd=ROOT)
        times.append(time.perf_counter() - start)
        code = done.returncode
    return {"median_s": statistics.median(times), "min_s": min(times), "exit_code": code}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--tree", default="fold_towel", help="installed tree to validate/show")
    args = parser.parse_args()
    py = sys.executable
    cases = {
        "baseline: python -c pass": [py, "-c", "pass"],
        "import tracer_bt": [py, "-c", "import tracer_bt"],
        "tracer-bt --help": [py, "-m", "tracer_bt", "--help"],
        f"tracer-bt validate {args.tree}": [py, "-m", "tracer_bt", "validate", args.tree],
        f"tracer-bt show {args.tree}": [py, "-m", "tracer_bt", "show", args.tree],
        f"tracer-bt show {args.tree} --format xml": [
            py, "-m", "tracer_bt", "show", args.tree, "--format", "xml",
        ],
    }  # fmt: skip
    results = {name: measure(cmd, args.repeat) for name, cmd in cases.items()}
    base = results["baseline: python -c pass"]["median_s"]
    for r in results.values():
        r["over_baseline_s"] = r["median_s"] - base
        r["ratio"] = r["median_s"] / base if base > 0 else float("inf")
        r["within_target"] = r["median_s"] < TARGET_S
    print(json.dumps({"repeat": args.repeat, "target_s": TARGET_S, "results": results}, indent=2))
    print(f"\n{'command':<44} {'median':>8} {'x base':>7} {'exit':>5}  < {TARGET_S} s")
    for name, r in results.items():
        ok = "yes" if r["within_target"] else "NO"
        print(f"{name:<44} {r['median_s']:>7.3f}s {r['ratio']:>6.1f}x {r['exit_code']:>5}  {ok}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
