"""Re-draw a run from its journal alone: the tree's status over time, tick by tick.

The journal header stores the tree's structure (node paths, kinds, children), and every later
status / label record names a node path, so the tree can be rebuilt as a
:class:`~tracer_bt.render.model.TreeView` without loading the tree file or any skill - a run
from another machine, or from a tree that has since changed, replays as it ran.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from tracer_bt.journal import JournalError, read_journal
from tracer_bt.render.live import LiveDisplay
from tracer_bt.render.model import NodeInfo, TreeView
from tracer_bt.render.text import render_text

__all__ = ["Frame", "Replay", "play"]


@dataclass(frozen=True)
class Frame:
    """The tree after one tick that changed something."""

    tick: int
    time_s: float
    view: TreeView
    records: tuple[dict[str, Any], ...] = field(default=())


class Replay:
    """A journal, read once, replayable to any tick.

    Args:
        path: ``journal.jsonl`` or the run folder holding it.

    Raises:
        JournalError: no journal there, or one without a tree structure in its header.
    """

    def __init__(self, path: str | Path):
        records = list(read_journal(path))
        self.header = records[0]
        if "structure" not in self.header:
            raise JournalError(f"{path}: the header holds no tree structure; cannot replay")
        self.nodes = tuple(NodeInfo.from_dict(n) for n in self.header["structure"])
        self.records = records[1:]
        self.summary = next((r for r in reversed(self.records) if r["type"] == "summary"), None)
        self.last_tick = max((int(r.get("tick", 0)) for r in self.records), default=0)

    @property
    def tree(self) -> str:
        return str(self.header.get("tree", "?"))

    def frames(self) -> Iterator[Frame]:
        """One frame per tick that has records, in order."""
        status = {n.path: "INVALID" for n in self.nodes}
        labels: dict[str, str] = {}
        messages: dict[str, str] = {}
        pending: list[dict[str, Any]] = []
        tick, t = None, 0.0

        def frame() -> Frame:
            view = TreeView(self.nodes, dict(status), dict(labels), dict(messages))
            return Frame(tick or 0, t, view, tuple(pending))

        for record in self.records:
            if "tick" not in record:
                continue
            if tick is not None and record["tick"] != tick and pending:
                yield frame()
                pending = []
            tick, t = int(record["tick"]), float(record.get("t", 0.0))
            kind = record["type"]
            node = record.get("node")
            if kind == "status" and node in status:
                status[node] = record["new"]
                if record.get("label"):
                    labels[node] = record["label"]
                if record["new"] != "FAILURE":
                    messages.pop(node, None)
            elif kind == "label" and node in status:
                if record["new"]:
                    labels[node] = record["new"]
                else:
                    labels.pop(node, None)
            elif kind == "outcome" and node in status and record.get("reason"):
                messages[node] = record["reason"]
            pending.append(record)
        if pending:
            yield frame()

    def view_at(self, tick: int) -> TreeView:
        """The tree as it was after ``tick`` (the last tick when ``tick`` is past the end).

        Raises:
            JournalError: a negative tick.
        """
        if tick < 0:
            raise JournalError(
                f"tick must be >= 0, got {tick} (the run has ticks 0..{self.last_tick})"
            )
        view = TreeView(self.nodes, {n.path: "INVALID" for n in self.nodes})
        for frame in self.frames():
            if frame.tick > tick:
                break
            view = frame.view
        return view


def play(
    replay: Replay,
    stream: TextIO,
    *,
    speed: float = 1.0,
    at: int | None = None,
    style: str = "ascii",
    tty: bool | None = None,
) -> int:
    """Print a replay: the tree at one tick (``at``), or every changing tick in time order.

    Args:
        replay: the journal.
        stream: where to draw.
        speed: playback speed (2 = twice as fast as the run's tree time; 0 = no waiting).
        at: draw only the tree after this tick.
        style: ``ascii`` or ``unicode``.
        tty: redraw in place (ANSI) instead of printing frame after frame; default: stream.isatty().

    Returns:
        The number of frames drawn.
    """
    if at is not None:
        view = replay.view_at(at)
        head = f"{replay.tree} at tick {min(at, replay.last_tick)}"
        if at > replay.last_tick:
            head += f" (the last: the run has ticks 0..{replay.last_tick})"
        stream.write(f"{head}\n{render_text(view, style=style)}\n")
        return 1
    if tty is None:
        isatty = getattr(stream, "isatty", None)
        tty = bool(isatty()) if callable(isatty) else False
    screen = LiveDisplay(stream, style=style, tty=True) if tty else None
    drawn, last_t = 0, None
    for frame in replay.frames():
        if speed > 0 and last_t is not None:
            time.sleep(max(0.0, (frame.time_s - last_t) / speed))
        last_t = frame.time_s
        head = f"{replay.tree}  tick {frame.tick}  t={frame.time_s:.2f}s"
        if screen is not None:  # in place, cut to the terminal like the live view
            screen.frame(frame.view, head)
        else:
            stream.write(head + "\n" + render_text(frame.view, style=style) + "\n")
            stream.flush()
        drawn += 1
    if replay.summary is not None:
        s = replay.summary
        stream.write(
            f"result: {s.get('outcome')} ({s.get('reason') or 'ok'}), {s.get('ticks')} ticks\n"
        )
    return drawn
