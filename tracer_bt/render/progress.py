"""One line per action started and finished, with its elapsed time: the quiet run's progress.

``tracer-bt run --quiet`` (or a run into a log) draws no tree, but a fold takes minutes and a
user must still see that it moves and where the time goes::

    t=   0.42s  start  pick -> place (skill pick_place)
    t=   2.62s  done   pick -> place: SUCCESS in 2.20 s (wall 0.31 s)

An action is a skill leaf. Lines are escaped like every drawn name
(:func:`~tracer_bt.terminal.printable`); a closed pipe silences the lines, never the run.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, TextIO

from tracer_bt.render.model import NodeInfo, TreeView
from tracer_bt.terminal import printable

if TYPE_CHECKING:  # watch imports render.model; a runtime import here would be circular
    from tracer_bt.watch import TickChanges

__all__ = ["ActionProgress"]

_DONE = ("SUCCESS", "FAILURE", "INVALID")


class ActionProgress:
    """Prints the start and the end of every skill leaf (see the module docstring).

    Args:
        stream: where the lines go.
    """

    def __init__(self, stream: TextIO):
        self.stream = stream
        self.lines = 0
        self.closed = False
        self._nodes: dict[str, NodeInfo] = {}
        self._started: dict[str, tuple[float, float]] = {}  # path -> (tree time, wall time)

    def update(self, view: TreeView, changes: TickChanges, tick: int, time_s: float) -> None:
        """Print the actions that started or finished in the tick just run."""
        if len(self._nodes) != len(view.nodes):
            self._nodes = {n.path: n for n in view.nodes}
        for record in changes.status:
            node = self._nodes.get(record["node"])
            if node is None or node.kind != "skill":
                continue
            if record["new"] == "RUNNING" and record["old"] != "RUNNING":
                self._started[node.path] = (time_s, time.monotonic())
                skill = node.detail.get("skill", "")
                kind = f" (skill {skill})" if skill and skill != node.name else ""
                self._write(f"t={time_s:7.2f}s  start  {node.name}{kind}")
            elif record["new"] in _DONE and node.path in self._started:
                began, wall = self._started.pop(node.path)
                outcome = "halted" if record["new"] == "INVALID" else record["new"]
                reason = view.messages.get(node.path, "") if outcome == "FAILURE" else ""
                self._write(
                    f"t={time_s:7.2f}s  done   {node.name}: {outcome} in {time_s - began:.2f} s "
                    f"(wall {time.monotonic() - wall:.2f} s)" + (f" -- {reason}" if reason else "")
                )

    def final(self, view: TreeView) -> None:
        """Nothing to draw at the end: the summary follows."""

    def _write(self, line: str) -> None:
        if self.closed:
            return
        try:
            self.stream.write(printable(line) + "\n")
            self.stream.flush()
            self.lines += 1
        except (BrokenPipeError, ValueError):  # the reader went away: the run goes on
            self.closed = True
