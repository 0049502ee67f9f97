"""The status tree during ``tracer-bt run``: redrawn in place on a terminal, logged otherwise.

On a TTY the tree is redrawn (ANSI home + clear) only when a status or TA-CoT label changed, or
when a running leaf's progress message changed and ``min_interval_s`` has passed, so a 50 Hz
tick loop does not flood the terminal. When stdout is a pipe or a file, each status / label
change is one plain line (``t=  1.24s  TA-CoT/Type layer: RUNNING -> SUCCESS``), which reads
well in CI logs.
"""

from __future__ import annotations

import sys
import time
from typing import TYPE_CHECKING, TextIO

from tracer_bt.render.model import TreeView
from tracer_bt.render.text import render_text

if TYPE_CHECKING:  # watch imports render.model; a runtime import here would be circular
    from tracer_bt.watch import TickChanges

__all__ = ["LiveDisplay"]

_HOME_CLEAR = "\x1b[H\x1b[2J"


class LiveDisplay:
    """Shows a running tree.

    Args:
        stream: where to draw (stdout by default).
        style: ``"ascii"`` or ``"unicode"`` for the TTY drawing.
        tty: force TTY (True) or line mode (False); default: ``stream.isatty()``.
        min_interval_s: least wall time [s] between redraws caused only by progress messages.
    """

    def __init__(
        self,
        stream: TextIO | None = None,
        *,
        style: str = "ascii",
        tty: bool | None = None,
        min_interval_s: float = 0.1,
    ):
        self.stream = stream if stream is not None else sys.stdout
        self.style = style
        isatty = getattr(self.stream, "isatty", None)
        self.tty = bool(isatty()) if tty is None and callable(isatty) else bool(tty)
        self.min_interval_s = min_interval_s
        self._last_draw = -float("inf")
        self.draws = 0

    def update(self, view: TreeView, changes: TickChanges, tick: int, time_s: float) -> None:
        """Draw what changed in the tick just run."""
        if self.tty:
            now = time.monotonic()
            due = changes.messages_changed and now - self._last_draw >= self.min_interval_s
            if changes.structural or due or self.draws == 0:
                head = f"tick {tick}  t={time_s:.2f}s\n"
                self.stream.write(_HOME_CLEAR + head + render_text(view, style=self.style) + "\n")
                self.stream.flush()
                self._last_draw = now
                self.draws += 1
            return
        for record in changes.status + changes.labels:
            if record["type"] == "status":
                text = f"{record['old']} -> {record['new']}"
                if record.get("label"):
                    text += f" [{record['label']}]"
                if record["new"] == "FAILURE" and view.messages.get(record["node"]):
                    text += f" -- {view.messages[record['node']]}"
            else:
                text = f"label {record['old'] or '-'} -> {record['new'] or '-'}"
            self.stream.write(f"t={time_s:7.2f}s  {record['node']}: {text}\n")
            self.draws += 1
        if changes.structural:
            self.stream.flush()

    def final(self, view: TreeView) -> None:
        """Draw the final tree: redrawn in place on a TTY, appended to a log otherwise."""
        prefix = _HOME_CLEAR if self.tty else ""
        self.stream.write(prefix + render_text(view, style=self.style) + "\n")
        self.stream.flush()
