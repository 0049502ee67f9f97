"""The stop path of a run: brake the arms first, then everything else; nothing may stop the brake.

A halt (Ctrl-C, SIGTERM, the run timeout, a leaf that raised) must reach the robot whatever
else is broken: a leaf whose ``halt()`` raises, a journal on a full disk, a display whose
terminal went away. So :meth:`StopPath.halt` brakes both arms (``robot.stop()``) before it
touches the tree, then stops every node with each ``terminate`` guarded, then journals and draws
the halt, each step guarded; what failed is kept in :attr:`StopPath.problems` and journalled
after the brake.

Signals: the handler only records the reason and wakes a brake thread (it must not take a lock
the interrupted code may hold, nor write the journal). That thread calls ``robot.stop()`` at
once, so a leaf that blocks the tick (a ``start()`` that sleeps 10 s) does not delay the brake;
if the tick still blocks :data:`TICK_GRACE_S` later, the thread interrupts the main thread
again and the handler raises :class:`TickAborted` out of the blocking leaf, so the run ends too.
A second Ctrl-C during a blocking tick does the same at once. ``robot.stop()`` may therefore
run on the brake thread and again on the main thread: backends make it thread-safe and
idempotent (the second call finds the arms braking).
"""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Callable
from typing import Any, cast

import py_trees

__all__ = ["BRAKE_LIMIT_S", "TICK_GRACE_S", "StopPath", "TickAborted", "guarded"]

Status = py_trees.common.Status

#: Longest a brake may take before the runner gives up waiting [s of robot time].
BRAKE_LIMIT_S = 5.0
#: How long a tick may go on blocking after a stop request before it is aborted [s of wall time].
TICK_GRACE_S = 1.0


class TickAborted(BaseException):
    """Raised out of a leaf that blocked the tick past a stop request (not an ``Exception``, so
    a leaf's ``except Exception`` does not swallow it).
    """


def guarded(problems: list[str], what: str, fn: Callable[..., Any], *args: Any, **kw: Any) -> Any:
    """Call ``fn``; on an exception note ``what: Type: message`` in ``problems``, return None."""
    try:
        return fn(*args, **kw)
    except Exception as exc:  # the stop path records failures; it never raises them
        problems.append(f"{what}: {type(exc).__name__}: {exc}")
        return None


class StopPath:
    """Brake, signals and the guarded halt of one run.

    Args:
        robot: the run's robot (``None``: nothing to brake).
        journal: where the halt is recorded (``None``: nowhere).
        grace_s: how long a tick may block after a stop request before it is aborted.
    """

    def __init__(self, robot: Any, journal: Any, *, grace_s: float = TICK_GRACE_S):
        self.robot = robot
        self.journal = journal
        self.grace_s = grace_s
        self.problems: list[str] = []  # what failed on the stop path, in order
        self.reason: str | None = None  # the first stop request's reason
        self.requested_at: float | None = None  # time.monotonic() of that request
        self.braked_at: float | None = None  # time.monotonic() when robot.stop() returned
        self.ticking = False  # the main thread is inside a tick of the tree
        self.aborted = False  # a blocking tick was aborted
        self._brake_lock = threading.Lock()
        self._wake = threading.Event()
        self._closed = False
        # ident is None only for a thread not started yet; the main thread always runs.
        self._main = cast(int, threading.main_thread().ident)
        self._previous: dict[int, Any] = {}
        self._thread: threading.Thread | None = None

    # -- requests ---------------------------------------------------------------------------
    def request(self, reason: str) -> None:
        """Ask for a halt (threads and signal handlers): the first reason is kept, the brake
        thread wakes and brakes.
        """
        if self.reason is None:
            self.reason, self.requested_at = reason, time.monotonic()
        self._wake.set()

    @property
    def requested(self) -> bool:
        """Whether a halt was requested (lock-free, so safe everywhere)."""
        return self.reason is not None

    def _on_signal(self, reason: str) -> None:
        if self.reason is not None and self.ticking and not self.aborted:
            self.aborted = True  # a repeated signal while the tick still blocks: abort it
            raise TickAborted(self.reason)
        self.request(reason)

    # -- life cycle -------------------------------------------------------------------------
    def start(self) -> StopPath:
        """Install SIGINT / SIGTERM handlers (main thread only) and start the brake thread."""
        if threading.current_thread() is threading.main_thread():
            names = {signal.SIGINT: "interrupted (SIGINT)", signal.SIGTERM: "terminated (SIGTERM)"}
            for sig, reason in names.items():
                self._previous[sig] = signal.signal(sig, lambda *_a, r=reason: self._on_signal(r))
        self._thread = threading.Thread(target=self._watch, name="stop-path", daemon=True)
        self._thread.start()
        return self

    def close(self) -> None:
        """Restore the signal handlers and end the brake thread."""
        self._closed = True
        self._wake.set()
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous.clear()
        if self._thread is not None:
            self._thread.join(timeout=1.0)

    def _watch(self) -> None:
        self._wake.wait()
        if self._closed:
            return
        self.brake()
        end = time.monotonic() + self.grace_s
        while not self._closed and self.ticking and time.monotonic() < end:
            time.sleep(0.01)
        if not self._closed and self.ticking and self._previous and not self.aborted:
            signal.pthread_kill(self._main, signal.SIGINT)  # -> _on_signal raises TickAborted

    # -- braking ----------------------------------------------------------------------------
    def brake(self) -> Any:
        """``robot.stop()``, guarded; returns its handle (None without a robot or on failure).

        Called by the brake thread as soon as a stop is requested, and by :meth:`halt` before
        and after it stops the tree (a leaf may have commanded a motion in between).
        """
        if self.robot is None:
            return None
        with self._brake_lock:
            handle = guarded(self.problems, "robot.stop()", self.robot.stop)
            if self.braked_at is None:
                self.braked_at = time.monotonic()
            return handle

    def halt(
        self,
        root: py_trees.behaviour.Behaviour,
        reason: str,
        *,
        watch: Any = None,
        draw: Callable[[Any], None] | None = None,
        dt: float = 0.02,
        realtime: bool = False,
    ) -> None:
        """Brake, stop every node, journal and draw the halt, wait (bounded) for rest."""
        self.ticking = False
        self.brake()
        running = [n for n in root.iterate() if n.status == Status.RUNNING]
        self._stop_tree(root)
        handle = self.brake()  # again: catches a motion commanded since the first brake
        journal = self.journal
        if journal is not None:
            record = {"type": "halt", "reason": reason, "running": [n.name for n in running]}
            guarded(self.problems, "journal", journal.write, record)
        if watch is not None:  # the halt is a status change too: journal and draw it
            changes = guarded(self.problems, "status", _halted_changes, watch, running)
            if changes is not None and journal is not None:
                guarded(self.problems, "journal", _write_all, journal, changes.records())
            if changes is not None and draw is not None:
                guarded(self.problems, "display", draw, changes)
        self._settle(handle, dt, realtime)
        if journal is not None:
            for problem in list(self.problems):
                guarded([], "journal", journal.event, "halt_problem", problem=problem)
            guarded(self.problems, "journal", journal.flush)

    def settle(self, dt: float = 0.02, realtime: bool = False) -> None:
        """Brake and wait (bounded) for rest after a tree that failed: a failed command may
        leave the other arm moving, or a fault's brake still running.
        """
        self._settle(self.brake(), dt, realtime)

    def _settle(self, handle: Any, dt: float, realtime: bool) -> None:
        at_rest, spun = self._wait_at_rest(handle, dt, realtime)
        if self.journal is not None and self.robot is not None:
            stopped = {"brake_s": round(spun, 6), "at_rest": at_rest}
            guarded(self.problems, "journal", self.journal.event, "robot_stopped", **stopped)

    def _stop_tree(self, root: py_trees.behaviour.Behaviour) -> None:
        """``root.stop(INVALID)`` with every node's ``terminate`` guarded (one raising halt
        must not keep the others from theirs).
        """
        nodes = list(root.iterate())
        for node in nodes:
            original = node.terminate

            def terminate(
                new_status: Status,
                node: py_trees.behaviour.Behaviour = node,
                original: Callable[[Status], None] = original,
            ) -> None:
                guarded(self.problems, f"{node.name}: halt", original, new_status)

            node.terminate = terminate  # type: ignore[method-assign]
        try:
            guarded(self.problems, "stopping the tree", root.stop, Status.INVALID)
            for node in nodes:  # interrupted inside start(): never RUNNING, so root.stop skipped it
                if getattr(node, "in_progress", False):
                    node.terminate(Status.INVALID)
        finally:
            for node in nodes:
                node.__dict__.pop("terminate", None)
                node.status = Status.INVALID

    def _wait_at_rest(self, handle: Any, dt: float, realtime: bool) -> tuple[bool, float]:
        robot, spun = self.robot, 0.0
        if robot is None or handle is None:
            return False, spun
        while not handle.done and spun < BRAKE_LIMIT_S:
            try:
                robot.spin(dt)
            except Exception as exc:  # recorded; the brake already runs on the backend
                self.problems.append(f"robot.spin(): {type(exc).__name__}: {exc}")
                break
            spun += dt
            if realtime:
                time.sleep(dt)
        return bool(handle.done), spun


def _halted_changes(watch: Any, running: list[Any]) -> Any:
    watch.mark_halted(running)
    return watch.diff()


def _write_all(journal: Any, records: Any) -> None:
    for record in records:
        journal.write(record)
    journal.flush()
