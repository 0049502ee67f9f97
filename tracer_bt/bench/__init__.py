"""The success-rate bench: tasks x texture families x providers over derived seeds.

Not a skill (it lives in the core, beside the run API it drives): each episode is a whole
``tracer-bt run`` through :func:`tracer_bt.launch.run_task`, so the bench imports no skill,
backend or perception module itself. ``tracer-bt bench`` is :mod:`tracer_bt.bench.cli`,
registered in the ``tracer_bt.verbs`` entry-point group.

- :mod:`~tracer_bt.bench.plan`: the episodes and their seeds;
- :mod:`~tracer_bt.bench.harness`: one episode, run and recorded;
- :mod:`~tracer_bt.bench.executors`: a process pool or Ray;
- :mod:`~tracer_bt.bench.table`, :mod:`~tracer_bt.bench.plot`: the table, its JSON,
  Markdown and PNG; :mod:`~tracer_bt.bench.progress`: the bar and ETA.
"""

from tracer_bt.bench.executors import EXECUTORS, BenchInputError, execute
from tracer_bt.bench.harness import EpisodeResult, InputProblem, run_episode
from tracer_bt.bench.plan import (
    DEFAULT_TASKS,
    Episode,
    Texture,
    derive_seed,
    object_for,
    plan,
    repeat_words,
    texture_of,
    thread_env,
)
from tracer_bt.bench.table import markdown, success_table, timing, to_json, wilson

__all__ = [
    "DEFAULT_TASKS",
    "EXECUTORS",
    "BenchInputError",
    "Episode",
    "EpisodeResult",
    "InputProblem",
    "Texture",
    "derive_seed",
    "execute",
    "markdown",
    "object_for",
    "plan",
    "repeat_words",
    "run_episode",
    "success_table",
    "texture_of",
    "thread_env",
    "timing",
    "to_json",
    "wilson",
]
