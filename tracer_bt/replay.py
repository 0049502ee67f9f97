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
from tracer_bt.terminal import printable

__all__ = ["MAX_PAUSE_S", "Frame", "Replay", "play"]

#: Longest wait between two frames [s of wall time]: a record at t = 1e9 (a clock jump, a
#: hand-edited journal) must not put the replay to sleep for years.
MAX_PAUSE_S = 2.0
_STATUSES = ("SUCCESS", "FAILURE", "RUNNING", "INVALID")


def _nodes(structure: Any, where: str) -> tuple[NodeInfo, ...]:
    """The header's tree structure, or a JournalError saying which entry is malformed."""
    if not isinstance(structure, list):
        raise JournalError(f"{where}: the header's structure is not a list; cannot replay")
    nodes = []
    for i, entry in enumerate(structure):
        try:
            node = NodeInfo.from_dict(entry)
            fields = (node.path, node.name, node.cls, node.kind, *node.children)
            if not all(isinstance(text, str) for text in fields):
                raise TypeError("path, name, cls, kind and children are strings")
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise JournalError(
                f"{where}: structure entry {i} of the header is malformed ({exc}); cannot replay"
            ) from exc
        nodes.append(node)
    return tuple(nodes)


def _shape_problem(record: dict[str, Any], known: dict[str, str]) -> str | None:
    """Why a record cannot change the drawn tree (``None``: it can, or it does not try)."""
    kind, node = record["type"], record.get("node")
    if kind not in ("status", "label", "outcome"):
        return None
    if not isinstance(node, str):
        return f"a {kind} record names its node by path, got {node!r}"
    if node not in known:
        return f"a {kind} record for {node!r}, which is not in the header's tree"
    new = record.get("new")
    if kind == "status" and new not in _STATUSES:
        return f"a status record's 'new' is one of {', '.join(_STATUSES)}, got {new!r}"
    if kind == "label" and new is not None and not isinstance(new, str):
        return f"a label record's 'new' is a string or null, got {new!r}"
    return None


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
        #: the journal's lines that were skipped, as ``file:line: why``.
        self.problems: list[str] = []
        records = list(read_journal(path, self.problems))
        self.header = records[0]
        if "structure" not in self.header:
            raise JournalError(f"{path}: the header holds no tree structure; cannot replay")
        self.nodes = _nodes(self.header["structure"], str(path))
        known = {n.path: n.kind for n in self.nodes}
        self.records: list[dict[str, Any]] = []
        for number, record in enumerate(records[1:], 2):
            problem = _shape_problem(record, known)
            if problem:
                self.problems.append(f"{path}: record {number}: {problem}; skipped")
            else:
                self.records.append(record)
        summaries = [r for r in self.records if r["type"] == "summary"]
        self.summary: dict[str, Any] | None = summaries[-1] if summaries else None
        self.last_tick = max((int(r.get("tick", 0)) for r in self.records), default=0)

    @property
    def cut_short(self) -> bool:
        """The journal has no summary: the run was killed, or its machine stopped."""
        return self.summary is None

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
                    labels[node] = str(record["label"])
                if record["new"] != "FAILURE":
                    messages.pop(node, None)
            elif kind == "label" and node in status:
                if record["new"]:
                    labels[node] = record["new"]
                else:
                    labels.pop(node, None)
            elif kind == "outcome" and node in status and record.get("reason"):
                messages[node] = str(record["reason"])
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
    tree = printable(replay.tree)
    if at is not None:
        view = replay.view_at(at)
        head = f"{tree} at tick {min(at, replay.last_tick)}"
        if at > replay.last_tick:
            head += f" (the last: the run has ticks 0..{replay.last_tick})"
        stream.write(f"{head}\n{render_text(view, style=style)}\n")
        _ending(replay, stream)
        return 1
    if tty is None:
        isatty = getattr(stream, "isatty", None)
        tty = bool(isatty()) if callable(isatty) else False
    screen = LiveDisplay(stream, style=style, tty=True) if tty else None
    drawn, last_t = 0, None
    for frame in replay.frames():
        note = ""
        if speed > 0 and last_t is not None:
            pause = (frame.time_s - last_t) / speed
            if pause > MAX_PAUSE_S:
                note = f"  ({frame.time_s - last_t:.3g} s of the run shortened to {MAX_PAUSE_S:g})"
            time.sleep(min(max(0.0, pause), MAX_PAUSE_S))
        last_t = frame.time_s
        head = f"{tree}  tick {frame.tick}  t={frame.time_s:.2f}s{note}"
        if screen is not None:  # in place, cut to the terminal like the live view
            screen.frame(frame.view, head)
        else:
            stream.write(head + "\n" + render_text(frame.view, style=style) + "\n")
            stream.flush()
        drawn += 1
    _ending(replay, stream)
    return drawn


def _ending(replay: Replay, stream: TextIO) -> None:
    """The run's result (or that it was cut short), then every skipped journal line."""
    s = replay.summary
    if s is not None:
        reason = printable(s.get("reason") or "ok")
        stream.write(f"result: {printable(s.get('outcome'))} ({reason}), {s.get('ticks')} ticks\n")
    else:
        stream.write(
            f"the run was cut short: the journal ends at tick {replay.last_tick} without a "
            "summary (the run was killed, or its machine stopped)\n"
        )
    for problem in replay.problems:
        stream.write(f"warning: {printable(problem)}\n")
