"""The success-rate bench: named tasks over seeds in the simulator, passes counted.

Not a skill (it lives in the core, beside the run API it drives): each run is a whole
``tracer-bt run`` through :func:`tracer_bt.launch.run_task`, so the bench imports no skill,
backend or perception module itself. ``tracer-bt bench`` is :mod:`tracer_bt.bench.cli`,
registered in the ``tracer_bt.verbs`` entry-point group.
"""

from tracer_bt.bench.harness import (
    DEFAULT_TASKS,
    BenchRun,
    bench_table,
    object_for,
    print_progress,
    run_bench,
    run_one,
    summarise,
    to_json,
)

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
