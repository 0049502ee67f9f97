"""A one-line progress bar on stderr (dataset rendering, training, evaluation)."""

from __future__ import annotations

import sys
import time

__all__ = ["Progress"]


class Progress:
    """``Progress(total, "render")``; ``update(k, **info)`` redraws ``[####  ] 12/40 eta 31 s``."""

    def __init__(
        self, total: int, label: str, *, done: int = 0, stream=None, width: int = 24
    ):  # ``done``: steps finished before (a resumed run), left out of the rate
        self.total, self.label, self.width = max(int(total), 1), label, width
        self.stream = stream or sys.stderr
        self.start = time.monotonic()
        self.done = self.first = int(done)

    def update(self, step: int = 1, **info: object) -> None:
        """Advance by ``step`` and redraw, with ``info`` as ``key=value`` after the bar."""
        self.done = min(self.done + step, self.total)
        elapsed = time.monotonic() - self.start
        rate = elapsed / max(self.done - self.first, 1)
        eta = rate * (self.total - self.done)
        fill = int(self.width * self.done / self.total)
        extra = " ".join(
            f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in info.items()
        )
        self.stream.write(
            f"\r{self.label} [{'#' * fill}{' ' * (self.width - fill)}] {self.done}/{self.total} "
            f"{elapsed:.0f} s, eta {eta:.0f} s {extra}"
        )
        if self.done >= self.total:
            self.stream.write("\n")
        self.stream.flush()
