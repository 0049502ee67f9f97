"""Tick cost of a tree loaded from YAML vs the same tree built directly with py_trees.

Every node of a ~1000-node tree (sequences, selectors, check and skill leaves) is ticked on every
tick. The variants run alternately in the same process (rounds of ticks each), and the median
per-tick times are compared. Target: YAML / py_trees <= 1.15.

    python benchmarks/bench_tick.py [--nodes 1000] [--rounds 15] [--ticks 20]
"""

from __future__ import annotations

import argparse
import json
import pathlib
import statistics
import sys
import tempfile
import time

import py_trees

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from _trees import SKILLS, count, tree_direct, tree_yaml  # noqa: E402

from tracer_bt.loader import load_tree  # noqa: E402

TARGET = 1.15


def per_tick_s(root: py_trees.behaviour.Behaviour, ticks: int) -> float:
    start = time.perf_counter()
    for _ in range(ticks):
        for _node in root.tick():
            pass
    return (time.perf_counter() - start) / ticks


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nodes", type=int, default=1000)
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--ticks", type=int, default=20)
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as folder:
        path = pathlib.Path(folder) / "bench.yaml"
        path.write_text(tree_yaml(args.nodes))
        loaded = load_tree(str(path), skills=SKILLS).root
    variants = {
        "yaml": loaded,
        "py_trees": tree_direct(args.nodes, checks="py_trees"),
        "py_trees_closure": tree_direct(args.nodes, checks="closure"),
    }
    sizes = {name: count(root) for name, root in variants.items()}
    for root in variants.values():  # warm up, and check every variant succeeds
        per_tick_s(root, 3)
        assert root.status == py_trees.common.Status.SUCCESS, root.status
    samples: dict[str, list[float]] = {name: [] for name in variants}
    for _ in range(args.rounds):
        for name, root in variants.items():
            samples[name].append(per_tick_s(root, args.ticks))
    median = {name: statistics.median(values) for name, values in samples.items()}
    ratio = median["yaml"] / median["py_trees"]
    ratio_closure = median["yaml"] / median["py_trees_closure"]
    result = {
        "nodes": sizes,
        "median_tick_ms": {name: round(value * 1e3, 3) for name, value in median.items()},
        "us_per_node": {name: round(median[name] * 1e6 / sizes[name], 3) for name in median},
        "ratio_yaml_over_py_trees": round(ratio, 3),
        "ratio_yaml_over_closure_checks": round(ratio_closure, 3),
        "target": TARGET,
        "passed": ratio <= TARGET and ratio_closure <= TARGET,
        "rounds": args.rounds,
        "ticks_per_round": args.ticks,
    }
    print(json.dumps(result, indent=2))
    print(f"\n{'variant':<18}{'nodes':>7}{'tick ms':>10}{'us/node':>9}")
    for name in variants:
        print(
            f"{name:<18}{sizes[name]:>7}{median[name] * 1e3:>10.3f}"
            f"{result['us_per_node'][name]:>9.3f}"
        )
    verdict = "PASS" if result["passed"] else "FAIL"
    print(
        f"yaml/py_trees {ratio:.3f}, yaml/closure-checks {ratio_closure:.3f} "
        f"(target <= {TARGET}): {verdict}"
    )
    return 0 if result["passed"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
