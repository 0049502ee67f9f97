"""Motion handles: polled, never blocking (tracer_bt.protocols.MotionHandle).

A handle only holds the status of one command; its backend advances it as the backend's time
passes (MuJoCo: simulated time inside ``spin``, so a run is deterministic; ABB: the EGM cycle).
A failed command ends with a :class:`~tracer_bt.failures.Failure`: a kind to branch on and the
message (``error``) to read.
"""

from __future__ import annotations

from collections.abc import Callable

from tracer_bt.failures import Failure, FailureKind

__all__ = ["Handle", "failed"]


class Handle:
    """Status of one command: ``done``, ``progress`` in [0, 1], ``failure`` / ``error``;
    ``cancel`` brakes it.
    """

    def __init__(
        self, what: str, duration: float, on_cancel: Callable[[Handle], None] | None = None
    ):
        self.what = what
        self.duration = max(float(duration), 0.0)
        self.elapsed = 0.0
        self._done = False
        self._failure: Failure | None = None
        self._on_cancel = on_cancel

    @property
    def done(self) -> bool:
        return self._done

    @property
    def progress(self) -> float:
        if self._done and self._failure is None:
            return 1.0
        if self.duration <= 0.0:
            return 0.0 if not self._done else 1.0
        return min(self.elapsed / self.duration, 1.0)

    @property
    def error(self) -> str | None:
        """Why the command failed, in words (``None`` while fine or when it succeeded)."""
        return self._failure.message if self._failure is not None else None

    @property
    def failure(self) -> Failure | None:
        """Why the command failed: kind and message (``None`` while fine or on success)."""
        return self._failure

    def cancel(self, failure: Failure | None = None) -> None:
        """Brake to rest; the handle ends with ``failure`` (default: kind ``cancelled``) once
        the arms stand still (a backend's fault brakes with its own reason).
        """
        if self._done:
            return
        if self._failure is None:
            self._failure = failure or Failure(FailureKind.CANCELLED, "cancelled")
        if self._on_cancel is not None:
            callback, self._on_cancel = self._on_cancel, None
            callback(self)
        else:
            self._done = True

    # -- used by the backend ------------------------------------------------------------
    def finish(
        self, error: Failure | str | None = None, kind: FailureKind = FailureKind.FAULT
    ) -> None:
        """Mark the command ended (successfully when ``error`` is None and none was set).

        Args:
            error: the failure, or its message (then of ``kind``); the first one set stays.
            kind: the kind of a failure given as a message.
        """
        if error is not None and self._failure is None:
            self._failure = error if isinstance(error, Failure) else Failure(kind, error)
        self._done = True
        self._on_cancel = None

    def __repr__(self) -> str:
        state = "done" if self._done else f"{self.progress:.0%}"
        return f"Handle({self.what!r}, {state}, failure={self._failure!r})"


def failed(what: str, error: Failure | str, kind: FailureKind = FailureKind.REFUSED) -> Handle:
    """A handle that is already done with ``error`` (a command refused at once)."""
    h = Handle(what, 0.0)
    h.finish(error, kind)
    return h
