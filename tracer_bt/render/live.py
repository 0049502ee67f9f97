"""The status tree during ``tracer-bt run``: redrawn in place on a terminal, logged otherwise.

On a TTY the tree is redrawn in place (cursor home, each line cleared to its end, the rest of
the screen cleared: no flicker) only when a status or TA-CoT label changed, or when a running
leaf's progress message changed and ``min_interval_s`` has passed, so a 50 Hz tick loop does not
flood the terminal. A frame taller or wider than the terminal cannot be redrawn in place (it
scrolls), and fold_hoodie has over 100 nodes: the frame is cut to the terminal's height around
the running leaf, with a line saying how much is hidden, and long lines are cut to its width.
The final tree is drawn whole. When stdout is a pipe or a file, each status / label change is
one plain line (``t=  1.24s  TA-CoT/Type layer: RUNNING -> SUCCESS after 1.20 s``: a node that
stops running says how long it ran), which reads well in CI logs. Names and messages are
escaped (:func:`~tracer_bt.terminal.printable`): only this module's own cursor moves reach the
terminal.
"""

from __future__ import annotations

import os
import sys
import time
from typing import TYPE_CHECKING, TextIO

from tracer_bt.render.model import TreeView
from tracer_bt.render.text import render_text, running_marker
from tracer_bt.tacot.states import GateState
from tracer_bt.terminal import printable

if TYPE_CHECKING:  # watch imports render.model; a runtime import here would be circular
    from tracer_bt.watch import TickChanges

__all__ = ["LiveDisplay", "fit_to_height"]

_HOME_CLEAR = "\x1b[H\x1b[2J"
_HOME, _CLEAR_LINE, _CLEAR_BELOW = "\x1b[H", "\x1b[K", "\x1b[J"


def fit_to_height(lines: list[str], rows: int, marker: str) -> list[str]:
    """At most ``rows`` lines: all of them, or a window around the first line holding ``marker``.

    Args:
        lines: the frame, one entry per screen line.
        rows: the terminal's height [lines].
        marker: text of the line to keep in view (the running leaf).

    Returns:
        The lines to draw; a cut frame ends with a line saying how many lines are hidden.
    """
    if len(lines) <= rows:
        return lines
    keep = max(1, rows - 1)  # one line for the note
    focus = next((i for i, line in enumerate(lines) if marker in line), 0)
    start = max(0, min(focus - keep // 3, len(lines) - keep))
    above, below = start, len(lines) - start - keep
    return [*lines[start : start + keep], f"... {above} lines above, {below} below"]


class LiveDisplay:
    """Shows a running tree.

    Args:
        stream: where to draw (stdout by default).
        style: ``"ascii"`` or ``"unicode"`` for the TTY drawing.
        tty: force TTY (True) or line mode (False); default: ``stream.isatty()``.
        min_interval_s: least wall time [s] between redraws caused only by progress messages.
        size: the terminal's ``(columns, lines)``; default: asked of the terminal (80 x 24 if
            it cannot say).
        title: shown before the tick in each frame's header (the tree's name).
    """

    def __init__(
        self,
        stream: TextIO | None = None,
        *,
        style: str = "ascii",
        tty: bool | None = None,
        min_interval_s: float = 0.1,
        size: tuple[int, int] | None = None,
        title: str = "",
    ):
        self.stream = stream if stream is not None else sys.stdout
        self.style = style
        isatty = getattr(self.stream, "isatty", None)
        self.tty = bool(isatty()) if tty is None and callable(isatty) else bool(tty)
        self.min_interval_s = min_interval_s
        self.size = size
        self.title = title
        self._last_draw = -float("inf")
        self.draws = 0
        self.closed = False  # the reader went away (a closed pipe): draw nothing more
        self._started: dict[str, float] = {}  # node path -> tree time it started running

    def update(self, view: TreeView, changes: TickChanges, tick: int, time_s: float) -> None:
        """Draw what changed in the tick just run."""
        if self.tty:
            now = time.monotonic()
            due = changes.messages_changed and now - self._last_draw >= self.min_interval_s
            if changes.structural or due or self.draws == 0:
                head = f"tick {tick}  t={time_s:.2f}s"
                self.frame(view, f"{self.title}  {head}" if self.title else head)
                self._last_draw = now
            return
        for record in changes.status + changes.labels:
            if record["type"] == "status":
                text = f"{record['old']} -> {record['new']}"
                if record["new"] == "RUNNING":
                    self._started[record["node"]] = time_s
                elif record["old"] == "RUNNING" and record["node"] in self._started:
                    text += f" after {time_s - self._started.pop(record['node']):.2f} s"
                if record.get("label"):
                    text += f" [{record['label']}]"
                message = view.messages.get(record["node"], "")
                if record["new"] == "FAILURE" and message and message != record.get("label"):
                    text += f" -- {message}"
            elif GateState.DORMANT in (record["old"], record["new"]):
                continue  # implied by the status lines; the journal keeps them (fold_hoodie: 100+)
            else:
                text = f"label {record['old'] or '-'} -> {record['new'] or '-'}"
            line = printable(f"t={time_s:7.2f}s  {record['node']}: {text}")  # names from files
            self._write(line + "\n", flush=False)
            self.draws += 1
        if changes.structural:
            self._write("")

    def frame(self, view: TreeView, head: str) -> None:
        """Redraw the screen in place: ``head``, then the tree cut to the terminal's size."""
        columns, rows = self._size()
        tree = render_text(view, style=self.style).splitlines()
        # the header stays; one row is left free so that the last newline cannot scroll
        tree = fit_to_height(tree, rows - 2, running_marker(self.style))
        head = printable(head)  # the tree's name comes from a file; the tree is escaped already
        text = "".join(f"{line[: columns - 1]}{_CLEAR_LINE}\n" for line in [head, *tree])
        start = _HOME_CLEAR if self.draws == 0 else _HOME  # start on a clean screen
        self._write(start + text + _CLEAR_BELOW)
        self.draws += 1

    def _size(self) -> tuple[int, int]:
        """``(columns, lines)`` of the terminal, asked each frame (the user may resize it)."""
        if self.size is not None:
            return self.size
        try:
            size = os.get_terminal_size(self.stream.fileno())
        except (AttributeError, OSError, ValueError):  # not a real terminal (tests, wrappers)
            return 80, 24
        return (size.columns or 80, size.lines or 24)

    def final(self, view: TreeView) -> None:
        """Draw the final tree: redrawn in place on a TTY, appended to a log otherwise."""
        prefix = _HOME_CLEAR if self.tty else ""
        self._write(prefix + render_text(view, style=self.style) + "\n")

    def _write(self, text: str, flush: bool = True) -> None:
        """Write unless the reader has gone (a closed pipe: ``tracer-bt run ... | head``).

        That must not stop the robot mid-fold: the display goes quiet and the run (and its
        journal) goes on.
        """
        if self.closed:
            return
        try:
            if text:
                self.stream.write(text)
            if flush:
                self.stream.flush()
        except (BrokenPipeError, ValueError):  # ValueError: the stream was closed
            self.closed = True
