"""One bench episode: a whole ``tracer-bt run`` through the run API, reported as a record.

Not a skill (it lives in the core, beside the run API it drives): each episode goes through
:func:`tracer_bt.launch.run_task`, so the bench imports no skill, backend or perception module
itself; the providers are found by name through their entry points in the process that runs
the episode.

:func:`run_episode` is what every executor calls. It never raises for a run that went wrong:
a failed, timed-out or crashed run is an :class:`EpisodeResult` with its reason. Bad input
(an unknown texture or provider, a tree with errors, a missing extra) is different: the same
input fails every episode, so it comes back as an :class:`InputProblem` and the bench stops.
Bad input shows in a cell's first episode (episode 0 of every cell runs first); a later
episode that fails to open is recorded as an ``error`` episode instead (a night's bench is not
lost to one seed whose scene cannot be built).
"""

from __future__ import annotations

import io
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tracer_bt.bench.plan import Episode, repeat_words
from tracer_bt.errors import TracerError

__all__ = ["EpisodeResult", "InputProblem", "run_episode"]


@dataclass(frozen=True)
class EpisodeResult:
    """What one episode did (one entry of the bench's JSON ``episodes``).

    Attributes:
        index: position in the work list.
        task, texture, perception, vlm: its table cell (``texture`` is the family label).
        episode: episode number within the cell.
        seed: the seed it ran with.
        object: the object folded.
        texture_used: the texture the backend reports (a drawn one's name, or the file).
        outcome: ``success`` | ``failure`` | ``timeout`` | ``error`` | ``interrupted`` (as
            ``tracer-bt run``; the bench keeps interrupted episodes out of its table).
        passed: the tree succeeded and the task's success measure passed.
        reason: why it failed ("" when it passed).
        measure: the success measure's name ("" without one).
        value: the measure's value (``None`` without one).
        figures: the measure's figures (``value`` and the criterion's detail).
        sim_time_s: tree time [s].
        wall_time_s: wall time of the tick loop [s].
        episode_wall_s: wall time of the whole episode, scene building included [s].
        actions: skill leaves that succeeded.
        ticks: ticks run.
        run_dir: its run folder.
        repeat: the ``tracer-bt run`` command line that repeats it.
    """

    index: int
    task: str
    texture: str
    perception: str
    vlm: str
    episode: int
    seed: int
    object: str
    texture_used: str
    outcome: str
    passed: bool
    reason: str
    measure: str
    value: float | None
    sim_time_s: float
    wall_time_s: float
    episode_wall_s: float
    actions: int
    ticks: int
    run_dir: str
    repeat: str
    figures: dict[str, float] = field(default_factory=dict)

    @property
    def cell(self) -> tuple[str, str, str, str]:
        """``(task, texture family, perception, vlm)``."""
        return (self.task, self.texture, self.perception, self.vlm)


@dataclass(frozen=True)
class InputProblem:
    """Bad input met by an episode: the bench stops and reports ``message`` (exit 2).

    ``module`` names the missing module of an ``ImportError`` (the CLI then says what to
    install), else it is ``""``.
    """

    index: int
    message: str
    module: str = ""


def _header(run_dir: Path) -> dict[str, Any]:
    try:
        with (run_dir / "journal.jsonl").open(encoding="utf-8") as f:
            header = json.loads(f.readline())
    except (OSError, ValueError):
        return {}
    return header if isinstance(header, dict) else {}


def _record(episode: Episode, start: float, **values: Any) -> EpisodeResult:
    import shlex

    base: dict[str, Any] = dict(
        index=episode.index, task=episode.task, texture=episode.texture.family,
        perception=episode.perception, vlm=episode.vlm, episode=episode.episode,
        seed=episode.seed, object=episode.object or "", texture_used=episode.texture.value or "",
        measure="", value=None, sim_time_s=0.0, wall_time_s=0.0, actions=0, ticks=0,
        run_dir=episode.run_dir, repeat=shlex.join(repeat_words(episode)),
    )  # fmt: skip
    base.update(values)
    return EpisodeResult(**base, episode_wall_s=round(time.perf_counter() - start, 2))


def run_episode(episode: Episode) -> EpisodeResult | InputProblem:
    """Run ``episode`` (quiet, into its own run folder) and report it."""
    from tracer_bt.launch import run_task
    from tracer_bt.run_folder import free_run_dir

    start = time.perf_counter()
    run_dir = free_run_dir(Path(episode.run_dir))  # a run folder holds one run
    episode = _with_run_dir(episode, str(run_dir))
    try:
        result = run_task(episode.tree, episode.options(run_dir), stream=io.StringIO(), live=False)
    except TracerError as exc:
        if episode.episode == 0:  # the cell's first scene: bad input, the same for every episode
            return InputProblem(episode.index, str(exc))
        # a later one: its cell's first episode opened with the same input, so it is this
        # seed's scene (or variant) that failed to open; recorded, the bench goes on
        return _record(episode, start, outcome="error", passed=False, reason=str(exc))
    except ImportError as exc:
        return InputProblem(episode.index, str(exc), exc.name or "")
    except Exception as exc:  # a crash of this episode: recorded, the bench goes on
        return _record(episode, start, outcome="error", passed=False,
                       reason=f"{type(exc).__name__}: {exc}")  # fmt: skip
    session = _header(run_dir).get("session", {})
    measure = result.measure
    return _record(
        episode,
        start,
        object=str(session.get("object", episode.object or "")),
        texture_used=str(session.get("texture", episode.texture.value or "")),
        outcome=result.outcome,
        passed=result.exit_code == 0,
        reason=result.reason,
        measure="" if measure is None else measure.name,
        value=None if measure is None else round(float(measure.value), 6),
        figures={} if measure is None else {k: float(v) for k, v in measure.detail.items()},
        sim_time_s=round(result.sim_time_s, 3),
        wall_time_s=round(result.wall_time_s, 2),
        actions=result.actions,
        ticks=result.ticks,
    )


def _with_run_dir(episode: Episode, run_dir: str) -> Episode:
    import dataclasses

    return dataclasses.replace(episode, run_dir=run_dir)
