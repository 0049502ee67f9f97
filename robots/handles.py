"""Motion handles: polled, never blocking (tracer_bt.protocols.MotionHandle).

A handle only holds the status of one command; its backend advances it as the backend's time
passes (MuJoCo: simulated time inside ``spin``, so a run is deterministic; ABB: the EGM cycle).
"""

from __future__ import annotations

from collections.abc import Callable

__all__ = ["Handle", "failed"]


class Handle:
    """Status of one command: ``done``, ``progress`` in [0, 1], ``error``; ``cancel`` brakes it."""

    def __init__(
        self, what: str, duration: float, on_cancel: Callable[[Handle], None] | None = None
    ):
        self.what = what
        self.duration = max(float(duration), 0.0)
        self.elapsed = 0.0
        self._done = False
        self._error: str | None = None
        self._on_cancel = on_cancel

    @property
    def done(self) -> bool:
        return self._done

    @property
    def progress(self) -> float:
        if self._done and self._error is None:
            return 1.0
        if self.duration <= 0.0:
            return 0.0 if not self._done else 1.0
        return min(self.elapsed / self.duration, 1.0)

    @property
    def error(self) -> str | None:
        return self._error

    def cancel(self) -> None:
        """Brake to rest; the handle ends with error ``cancelled`` once the arms stand still."""
        if self._done:
            return
        if self._error is None:
            self._error = "cancelled"
        if self._on_cancel is not None:
            callback, self._on_cancel = self._on_cancel, None
            callback(self)
        else:
            self._done = True

    # -- used by the backend ------------------------------------------------------------
    def finish(self, error: str | None = None) -> None:
        """Mark the command ended (successfully when ``error`` is None and none was set)."""
        if error is not None and self._error is None:
            self._error = error
        self._done = True
        self._on_cancel = None

    def __repr__(self) -> str:
        state = "done" if self._done else f"{self.progress:.0%}"
        return f"Handle({self.what!r}, {state}, error={self._error!r})"


def failed(what: str, error: str) -> Handle:
    """A handle that is already done with ``error`` (a command refused at once)."""
    h = Handle(what, 0.0)
    h.finish(error)
    return h
