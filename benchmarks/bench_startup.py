"""Start-up time of ``tracer-bt validate`` and ``show`` (target: < 0.5 s each).

Each command runs in a fresh interpreter N times; the median wall time is compared with the
baseline ``python -c pass`` measured in the same run, so the numbers travel between machines.
Prints a JSON object and a short table.

Two conditions, because this workspace sets ``PYTHONDONTWRITEBYTECODE=1``: *cached* is what an
installed user sees (bytecode compiled once, here into a temporary ``PYTHONPYCACHEPREFIX`` so
the checkout stays clean, after one warm-up run); *no cache* compiles every project module on
every start (tens of milliseconds more). The target applies to *cached*.

    python benchmarks/bench_startup.py [--repeat 7] [--tree fold_towel]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET_S = 0.5
ROOT = Path(__file__).resolve().parents[1]


def measure(cmd: list[str], repeat: int, env: dict[str, str]) -> dict:
    subprocess.run(cmd, capture_output=True, cwd=ROOT, env=env)  # warm-up (fills the cache)
    times = []
    code = None
    for _ in range(repeat):
        start = time.perf_counter()
        done = subprocess.run(cmd, capture_output=True, cwd=ROOT, env=env)
        times.append(time.perf_counter() - start)
        code = done.returncode
    return {"median_s": statistics.median(times), "min_s": min(times), "exit_code": code}


def environments(cache_dir: str) -> dict[str, dict[str, str]]:
    """``cached``: bytecode kept (outside the checkout); ``no cache``: never written."""
    cached = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    cached["PYTHONPYCACHEPREFIX"] = cache_dir
    return {"cached": cached, "no cache": {**os.environ, "PYTHONDONTWRITEBYTECODE": "1"}}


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
    with tempfile.TemporaryDirectory() as cache_dir:
        envs = environments(cache_dir)
        results = {
            name: {cond: measure(cmd, args.repeat, env) for cond, env in envs.items()}
            for name, cmd in cases.items()
        }
    for cond in envs:
        base = results["baseline: python -c pass"][cond]["median_s"]
        for by_cond in results.values():
            r = by_cond[cond]
            r["over_baseline_s"] = r["median_s"] - base
            r["ratio"] = r["median_s"] / base if base > 0 else float("inf")
            r["within_target"] = r["median_s"] < TARGET_S
    report = {"repeat": args.repeat, "target_s": TARGET_S, "applies_to": "cached"}
    print(json.dumps({**report, "results": results}, indent=2))
    head = f"{'command':<40} {'cached':>8} {'min':>7} {'x base':>7} {'no cache':>9} {'exit':>5}"
    print(f"\n{head}  < {TARGET_S} s (cached median)")
    for name, by_cond in results.items():
        c, n = by_cond["cached"], by_cond["no cache"]
        ok = "yes" if c["within_target"] else "NO"
        print(
            f"{name:<40} {c['median_s']:>7.3f}s {c['min_s']:>6.3f}s {c['ratio']:>6.1f}x"
            f" {n['median_s']:>8.3f}s {c['exit_code']:>5}  {ok}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
