"""Load + validate time of a generated ~1000-node tree file. Target: under 200 ms.

Measured in the same run: YAML composing alone (libyaml's C composer when present), and the
pure-Python PyYAML ``safe_load`` of the same text, as a baseline for what parsing alone costs.

    python benchmarks/bench_loader.py [--nodes 1000] [--repeats 15]
"""

from __future__ import annotations

import argparse
import json
import pathlib
import statistics
import sys
import tempfile
import time

import yaml

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from _trees import SKILLS, count, tree_yaml  # noqa: E402

from tracer_bt.loader import load_tree, validate_files  # noqa: E402
from tracer_bt.loader.yamlpos import compose  # noqa: E402

TARGET_MS = 200.0


def median_ms(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times) * 1e3


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nodes", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    text = tree_yaml(args.nodes)
    with tempfile.TemporaryDirectory() as folder:
        path = pathlib.Path(folder) / "bench.yaml"
        path.write_text(text)
        nodes = count(load_tree(str(path), skills=SKILLS).root)
        assert validate_files([str(path)], skills=SKILLS) == []
        timings = {
            "load_tree": median_ms(lambda: load_tree(str(path), skills=SKILLS), args.repeats),
            "validate_files": median_ms(
                lambda: validate_files([str(path)], skills=SKILLS), args.repeats
            ),
            "compose_with_positions": median_ms(lambda: compose(text, "bench.yaml"), args.repeats),
            "pyyaml_safe_load_python": median_ms(
                lambda: yaml.load(text, Loader=yaml.SafeLoader), args.repeats
            ),
        }
    worst = max(timings["load_tree"], timings["validate_files"])
    result = {
        "nodes": nodes,
        "lines": text.count("\n"),
        "libyaml": bool(getattr(yaml, "__with_libyaml__", False)),
        "median_ms": {k: round(v, 2) for k, v in timings.items()},
        "ratio_load_over_python_safe_load": round(
            timings["load_tree"] / timings["pyyaml_safe_load_python"], 3
        ),
        "target_ms": TARGET_MS,
        "passed": worst < TARGET_MS,
    }
    print(json.dumps(result, indent=2))
    print(f"\n{'step':<26}{'median ms':>10}")
    for name, value in timings.items():
        print(f"{name:<26}{value:>10.2f}")
    print(
        f"{nodes} nodes: load {timings['load_tree']:.1f} ms (target < {TARGET_MS:.0f}): "
        + ("PASS" if result["passed"] else "FAIL")
    )
    return 0 if result["passed"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
