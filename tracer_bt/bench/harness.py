"""Success-rate bench: run named tasks over seeds in the simulator and count the passes.

The bar of the first end-to-end fold: with oracle perception and the oracle VLM, at least 90 %
of 10 seeds fold for ``fold_towel``, ``fold_tshirt`` (short and long sleeves alternate by seed)
and ``fold_hoodie``. Each run is a full ``tracer-bt run`` (tree, providers, run folder) in a
worker process, so runs are independent and ``jobs`` of them can share the cores.
"""

from __future__ import annotations

import concurrent.futures
import json
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, TextIO

from tracer_bt.vocabulary import object_spec

__all__ = [
    "DEFAULT_TASKS",
    "BenchRun",
    "bench_table",
    "object_for",
    "print_progress",
    "run_bench",
    "run_one",
    "summarise",
    "to_json",
]

#: Tasks of the bar, and the object each seed uses (``None``: the tree's own object).
DEFAULT_TASKS: tuple[str, ...] = ("fold_towel", "fold_tshirt", "fold_hoodie")
_OBJECT_BY_SEED: dict[str, tuple[str, ...]] = {
    "fold_tshirt": tuple(object_spec(n).name for n in ("short_T-shirt", "long_T-shirt"))
}


@dataclass(frozen=True)
class BenchRun:
    """One run of the bench."""

    task: str
    seed: int
    object: str
    texture: str
    outcome: str
    passed: bool
    reason: str
    measure: float | None
    sim_time_s: float
    wall_time_s: float
    actions: int
    run_dir: str
    figures: dict[str, float] = field(default_factory=dict)  # the success measure's figures


def object_for(task: str, seed: int) -> str | None:
    """The object a seed of ``task`` folds (alternating variants), or ``None`` for the tree's."""
    variants = _OBJECT_BY_SEED.get(task)
    return variants[seed % len(variants)] if variants else None


def run_one(
    task: str,
    seed: int,
    out_dir: str,
    perception: str = "oracle",
    vlm: str = "oracle",
    timeout_s: float = 240.0,
) -> BenchRun:
    """Run ``task`` with ``seed`` (a whole ``tracer-bt run``, quiet) and report it."""
    import io

    from tracer_bt.launch import run_task
    from tracer_bt.providers import RunOptions
    from tracer_bt.run_folder import free_run_dir

    obj = object_for(task, seed)
    extra = {"object": obj} if obj else {}
    run_dir = free_run_dir(Path(out_dir) / f"{task}-s{seed}")  # a run folder holds one run
    options = RunOptions(
        perception=perception, vlm=vlm, seed=seed, run_dir=run_dir, timeout_s=timeout_s, extra=extra
    )
    result = run_task(task, options, stream=io.StringIO(), live=False)
    header = _header(run_dir)
    session = header.get("session", {})
    return BenchRun(
        task=task,
        seed=seed,
        object=str(session.get("object", obj or "")),
        texture=str(session.get("texture", "")),
        outcome=result.outcome,
        passed=result.exit_code == 0,
        reason=result.reason,
        measure=None if result.measure is None else round(float(result.measure.value), 4),
        sim_time_s=round(result.sim_time_s, 2),
        wall_time_s=round(result.wall_time_s, 2),
        actions=result.actions,
        run_dir=str(run_dir),
        figures={} if result.measure is None else dict(result.measure.detail),
    )


def _header(run_dir: Path) -> dict[str, Any]:
    try:
        with (run_dir / "journal.jsonl").open(encoding="utf-8") as f:
            return json.loads(f.readline())
    except (OSError, ValueError):
        return {}


def run_bench(
    tasks: Sequence[str],
    seeds: Sequence[int],
    out_dir: Path,
    *,
    jobs: int = 1,
    perception: str = "oracle",
    vlm: str = "oracle",
    timeout_s: float = 240.0,
    progress: Callable[[BenchRun, int, int], None] | None = None,
) -> list[BenchRun]:
    """Every (task, seed) run, ``jobs`` at a time in worker processes; progress per finished run."""
    out_dir.mkdir(parents=True, exist_ok=True)
    work = [(t, s) for t in tasks for s in seeds]
    results: list[BenchRun] = []
    with concurrent.futures.ProcessPoolExecutor(max_workers=max(1, jobs)) as pool:
        futures = [
            pool.submit(run_one, t, s, str(out_dir), perception, vlm, timeout_s) for t, s in work
        ]
        for future in concurrent.futures.as_completed(futures):
            run = future.result()
            results.append(run)
            if progress is not None:
                progress(run, len(results), len(work))
    order = {w: i for i, w in enumerate(work)}
    return sorted(results, key=lambda r: order[(r.task, r.seed)])


def summarise(runs: Sequence[BenchRun], bar: float = 0.9) -> dict[str, Any]:
    """Per task: runs, passes, success rate, whether it meets ``bar``, mean/max times, actions."""
    out: dict[str, Any] = {}
    for task in dict.fromkeys(r.task for r in runs):
        rs = [r for r in runs if r.task == task]
        passes = sum(r.passed for r in rs)
        out[task] = {
            "runs": len(rs),
            "passed": passes,
            # the former coverage-band + keypoint check on the same final states
            "band_check_passed": sum(r.figures.get("band_pass") == 1.0 for r in rs),
            "success_rate": passes / len(rs),
            "meets_bar": passes / len(rs) >= bar,
            "wall_s_mean": round(statistics.fmean(r.wall_time_s for r in rs), 1),
            "wall_s_max": round(max(r.wall_time_s for r in rs), 1),
            "sim_s_mean": round(statistics.fmean(r.sim_time_s for r in rs), 1),
            "actions_mean": round(statistics.fmean(r.actions for r in rs), 2),
            "failures": [
                f"seed {r.seed} ({r.object}): {r.reason or r.outcome}" for r in rs if not r.passed
            ],
        }
    return out


def bench_table(summary: dict[str, Any]) -> str:
    """A short fixed-width table of :func:`summarise`'s result."""
    lines = [
        f"{'task':<14} {'pass':>7} {'rate':>6} {'bar':>4} {'wall s':>7} {'max s':>6} "
        f"{'sim s':>6} {'acts':>5}"
    ]
    for task, s in summary.items():
        lines.append(
            f"{task:<14} {s['passed']:>3}/{s['runs']:<3} {100 * s['success_rate']:>5.0f}% "
            f"{'ok' if s['meets_bar'] else 'NO':>4} {s['wall_s_mean']:>7.1f} "
            f"{s['wall_s_max']:>6.1f} {s['sim_s_mean']:>6.1f} {s['actions_mean']:>5.1f}"
        )
    return "\n".join(lines)


def print_progress(stream: TextIO = sys.stdout) -> Callable[[BenchRun, int, int], None]:
    """A progress callback printing one line per finished run."""
    start = time.monotonic()

    def show(run: BenchRun, done: int, total: int) -> None:
        verdict = "pass" if run.passed else "FAIL"
        print(
            f"[{done:>3}/{total}] {run.task:<12} seed {run.seed:<3} {run.object:<14} "
            f"{verdict} measure={run.measure} band={run.figures.get('band_pass')} "
            f"actions={run.actions} wall={run.wall_time_s:.0f}s "
            f"(elapsed {time.monotonic() - start:.0f}s)"
            + (f"  {run.reason}" if not run.passed else ""),
            file=stream,
            flush=True,
        )

    return show


def to_json(runs: Sequence[BenchRun], summary: dict[str, Any]) -> str:
    """The bench's JSON: the summary and every run."""
    return json.dumps({"summary": summary, "runs": [asdict(r) for r in runs]}, indent=2)
