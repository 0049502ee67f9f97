"""How a run ended, and the exit codes every verb of ``tracer-bt`` shares.

Kept apart from the runner so that the command line can name the exit codes without importing
the tick loop (``tracer-bt --help`` and ``validate`` start fast).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from tracer_bt.protocols import Measure

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_FAILURE",
    "EXIT_INTERRUPTED",
    "EXIT_OK",
    "RunResult",
    "measure_line",
]

#: The run succeeded (tree and success measure), or a verb did its job.
EXIT_OK = 0
#: The tree or its success measure failed, the run timed out, a leaf raised; ``validate``
#: found problems.
EXIT_FAILURE = 1
#: Bad input: a tree file with errors, an unknown provider, skill or option, a missing journal.
EXIT_BAD_INPUT = 2
#: Interrupted by Ctrl-C or SIGTERM (128 + SIGINT, as shells report it).
EXIT_INTERRUPTED = 130


def measure_line(m: Measure) -> str:
    """``final_fold: error 0.043 < 0.1 and iou 0.86 >= 0.8: pass``, from the measure's criterion.

    A measure the vocabulary does not know (a test's own) prints its value and threshold.
    """
    from tracer_bt.vocabulary.measures import CRITERIA, verdict_line

    figures = {"value": m.value, **m.detail}
    criterion = CRITERIA.get(m.name)
    if criterion is not None and all(f in figures for f in criterion.figures):
        return verdict_line(m.name, figures, m.passed)
    verdict = "pass" if m.passed else "FAIL"
    return f"{m.name} = {m.value:.4g} (threshold {m.threshold:.4g}): {verdict}"


@dataclass(frozen=True)
class RunResult:
    """How a run ended.

    Attributes:
        tree: the tree's name.
        outcome: ``success`` | ``failure`` | ``timeout`` | ``interrupted`` | ``error``.
        exit_code: 0 success, 1 failure / timeout / error, 130 interrupted.
        status: the root's final status (``SUCCESS``, ``FAILURE``, ``INVALID`` when halted).
        reason: why it failed or stopped ("" on success).
        measure: the task's success measure (``None`` without a world or a ``task.success``).
        sim_time_s: tree time [s] = ticks / rate_hz.
        wall_time_s: wall-clock time of the tick loop [s].
        actions: skill leaves that succeeded.
        ticks: ticks run.
        run_dir: the run folder (``None`` when the run kept no files).
        slow_ticks: ticks that took longer than ``1 / rate_hz`` of wall time: a leaf that
            blocks the tick (a VLM call or a computation on the tick instead of off it).
    """

    tree: str
    outcome: str
    exit_code: int
    status: str
    reason: str
    measure: Measure | None
    sim_time_s: float
    wall_time_s: float
    actions: int
    ticks: int
    run_dir: Path | None = None
    slow_ticks: int = 0

    def summary(self) -> str:
        """A few lines for the terminal."""
        lines = [
            f"{self.tree}: {self.outcome.upper()}" + (f" ({self.reason})" if self.reason else "")
        ]
        if self.measure is not None:
            lines.append(f"  measure {measure_line(self.measure)}")
        speed = self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else float("inf")
        lines.append(
            f"  time {self.sim_time_s:.2f} s simulated, {self.wall_time_s:.2f} s wall"
            f" ({speed:.2f}x real time); {self.ticks} ticks; {self.actions} actions"
        )
        if self.slow_ticks:
            lines.append(
                f"  {self.slow_ticks} tick(s) took longer than the tick period: a leaf blocks"
                " the tick (see the journal's slow_tick events)"
            )
        if self.run_dir is not None:
            lines.append(f"  run folder {self.run_dir}")
        return "\n".join(lines)
