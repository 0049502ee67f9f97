"""The tick loop: tick at a fixed rate, advance the robot, halt cleanly, say how it went.

Leaves never block a tick (design.md), so the loop can promise that a halt - the run timeout,
Ctrl-C or SIGTERM - reaches the robot within one tick: the tree is stopped with
``root.stop(INVALID)`` (every running leaf gets ``terminate`` and a skill its ``halt()``), then
``robot.stop()`` brakes both arms and the loop keeps spinning the robot until the brake is done
(bounded), and the journal is flushed and closed.

Time: after each tick the robot advances exactly ``1 / rate_hz`` seconds (``robot.spin``). A
simulation in fast mode does not sleep (a run goes as fast as the physics computes); in
realtime mode, or with a session that sets ``realtime = True`` (a real robot), the loop sleeps
to hold the rate.

Background work in fast mode: a leaf that computes off the tick (a VLM query on a worker
thread) may expose ``background() -> concurrent.futures.Future | None``. In fast mode the loop
waits for those futures before advancing the simulation, so such work takes exactly one tick of
simulated time whatever the thread scheduling: a seeded simulated run is reproducible. In
realtime mode nothing waits (the tick must keep its rate).

Blocking leaves are caught, not assumed away: a tick of the tree that takes longer than
``1 / rate_hz`` of wall time counts in ``RunResult.slow_ticks`` and (the first
:data:`SLOW_TICKS_JOURNALLED`) gets a ``slow_tick`` journal event naming the leaves it ticked.
"""

from __future__ import annotations

import concurrent.futures
import signal
import threading
import time
import traceback
from collections.abc import Callable
from typing import Any

import py_trees

from tracer_bt.context import RunContext
from tracer_bt.protocols import Measure
from tracer_bt.providers import RunOptions
from tracer_bt.result import EXIT_BAD_INPUT, EXIT_FAILURE, EXIT_INTERRUPTED, EXIT_OK, RunResult
from tracer_bt.watch import TreeWatch

__all__ = ["EXIT_BAD_INPUT", "EXIT_FAILURE", "EXIT_INTERRUPTED", "EXIT_OK", "RunResult", "Runner"]

Status = py_trees.common.Status

#: Longest a brake may take before the runner gives up waiting [s of robot time].
BRAKE_LIMIT_S = 5.0
#: How many slow ticks (longer than ``1 / rate_hz`` of wall time) get a journal event each.
SLOW_TICKS_JOURNALLED = 20
#: Longest fast mode waits for a leaf's background work in one tick [s of wall time].
BACKGROUND_WAIT_S = 120.0
#: How often that wait looks for a stop request (Ctrl-C, SIGTERM) [s of wall time].
BACKGROUND_SLICE_S = 0.05


class Runner:
    """Runs one tree to its end (success, failure, timeout or interrupt).

    Args:
        root: the tree's root behaviour (set up by :meth:`run` with ``context``).
        context: what the leaves reach (robot, VLM, journal...).
        options: rate, timeout, realtime.
        name: the tree's name (for the result and journal).
        measure: called once at the end for the task's success measure (or ``None``).
        display: called after each tick with ``(watch, changes, tick, time_s)``.
        realtime: hold the rate against the wall clock (also when ``options.realtime``).
    """

    def __init__(
        self,
        root: py_trees.behaviour.Behaviour,
        context: RunContext,
        options: RunOptions | None = None,
        *,
        name: str = "",
        measure: Callable[[], Measure | None] | None = None,
        display: Callable[..., None] | None = None,
        realtime: bool = False,
    ):
        self.root = root
        self.context = context
        self.options = options or RunOptions()
        self.name = name or root.name
        self.measure = measure
        self.display = display
        self.realtime = realtime or self.options.realtime
        self.dt = 1.0 / self.options.rate_hz
        self.watch: TreeWatch | None = None
        self._stop_reason: str | None = None
        self._ticks = 0  # ticks run so far (the halt's records are stamped with it)
        self._lock = threading.Lock()

    # -- stopping ---------------------------------------------------------------------------
    def request_stop(self, reason: str = "interrupted") -> None:
        """Ask the loop to halt before its next tick (safe from signal handlers and threads)."""
        with self._lock:
            if self._stop_reason is None:
                self._stop_reason = reason

    def _stopping(self) -> bool:
        with self._lock:
            return self._stop_reason is not None

    def _install_signals(self) -> dict[int, Any]:
        if threading.current_thread() is not threading.main_thread():
            return {}
        previous = {}
        names = {signal.SIGINT: "interrupted (SIGINT)", signal.SIGTERM: "terminated (SIGTERM)"}
        for sig, reason in names.items():
            previous[sig] = signal.signal(sig, lambda *_a, r=reason: self.request_stop(r))
        return previous

    def _halt(self, reason: str) -> None:
        """Stop every running node, brake the robot and wait (bounded) until it is at rest."""
        journal = self.context.journal
        running = [n for n in self.root.iterate() if n.status == Status.RUNNING]
        self.root.stop(Status.INVALID)
        if journal is not None:
            journal.write({"type": "halt", "reason": reason, "running": [n.name for n in running]})
        if self.watch is not None:  # the halt is a status change too: journal and draw it
            self.watch.mark_halted(running)
            changes = self.watch.diff()
            if journal is not None:
                for record in changes.records():
                    journal.write(record)
                journal.flush()
            if self.display is not None:
                self.display(self.watch, changes, self._ticks, self._ticks * self.dt)
        robot = self.context.robot
        if robot is None:
            return
        handle = robot.stop()
        spun = 0.0
        while not handle.done and spun < BRAKE_LIMIT_S:
            robot.spin(self.dt)
            spun += self.dt
            if self.realtime:
                time.sleep(self.dt)
        if journal is not None:
            journal.event("robot_stopped", brake_s=round(spun, 6), at_rest=bool(handle.done))

    # -- the loop ---------------------------------------------------------------------------
    def run(self) -> RunResult:
        """Set up the tree, tick it to the end, halt if needed, and report."""
        journal = self.context.journal
        py_trees.trees.setup(self.root, context=self.context)
        self.watch = watch = TreeWatch(self.root)
        if journal is not None and journal.records == 0:  # a bare journal: replayable anyway
            journal.header(
                tree=self.name, options=self.options, structure=[n.to_dict() for n in watch.nodes]
            )
        previous = self._install_signals()
        robot = self.context.robot
        timeout = self.options.timeout_s
        ticks, slow, outcome, reason = 0, 0, "", ""
        start = time.monotonic()
        deadline = start
        try:
            while True:
                if journal is not None:
                    journal.set_tick(ticks, ticks * self.dt)
                with self._lock:
                    stop_reason = self._stop_reason
                if stop_reason is not None:
                    outcome, reason = "interrupted", stop_reason
                    self._halt(reason)
                    break
                if timeout is not None and ticks * self.dt >= timeout - 1e-9:
                    outcome, reason = "timeout", f"timeout after {timeout:g} s"
                    self._halt(reason)
                    break
                began = time.perf_counter()
                status = watch.tick()
                spent = time.perf_counter() - began
                if spent > self.dt:
                    slow += 1
                    if journal is not None and slow <= SLOW_TICKS_JOURNALLED:
                        journal.event(
                            "slow_tick",
                            wall_ms=round(spent * 1e3, 3),
                            budget_ms=round(self.dt * 1e3, 3),
                            ticked=[n.name for n in watch.last_ticked if not n.children],
                        )
                changes = watch.diff()
                if journal is not None:
                    for record in changes.records():
                        journal.write(record)
                    journal.flush()
                if self.display is not None:
                    self.display(watch, changes, ticks, ticks * self.dt)
                ticks += 1
                self._ticks = ticks
                if not self.realtime:
                    _wait_for_background(watch.last_ticked, self._stopping)
                if robot is not None:
                    robot.spin(self.dt)
                if status in (Status.SUCCESS, Status.FAILURE):
                    outcome = "success" if status == Status.SUCCESS else "failure"
                    if status == Status.FAILURE:
                        reason = _failure_reason(watch)
                    break
                if self.realtime:
                    deadline += self.dt
                    pause = deadline - time.monotonic()
                    if pause > 0:
                        time.sleep(pause)
                    elif pause < -self.dt:  # fell behind: do not burst to catch up
                        deadline = time.monotonic()
        except Exception as exc:  # a bug in a leaf: halt safely, report, keep the traceback
            outcome, reason = "error", f"{type(exc).__name__}: {exc}"
            if journal is not None:
                journal.write(
                    {"type": "error", "reason": reason, "traceback": traceback.format_exc()}
                )
            self._halt(reason)
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
        wall = time.monotonic() - start
        measure = self.measure() if self.measure is not None else None
        if outcome == "success" and measure is not None and not measure.passed:
            outcome = "failure"
            reason = (
                f"measure {measure.name} = {measure.value:.4g} fails"
                f" (threshold {measure.threshold:.4g})"
            )
        codes = {"success": EXIT_OK, "interrupted": EXIT_INTERRUPTED}
        return RunResult(
            tree=self.name,
            outcome=outcome,
            exit_code=codes.get(outcome, EXIT_FAILURE),
            status=self.root.status.name,
            reason=reason,
            measure=measure,
            sim_time_s=ticks * self.dt,
            wall_time_s=wall,
            actions=watch.actions,
            ticks=ticks,
            slow_ticks=slow,
        )


def _wait_for_background(
    ticked: list[py_trees.behaviour.Behaviour], stopping: Callable[[], bool]
) -> None:
    """Fast mode: let the running leaves' off-tick work finish before time advances.

    The wait is cut into short slices and ends as soon as ``stopping()`` is true, so Ctrl-C
    reaches a run whose VLM hangs at once, not after :data:`BACKGROUND_WAIT_S`.
    """
    pending = set()
    for node in ticked:
        background = getattr(node, "background", None)
        if node.status == Status.RUNNING and callable(background):
            future = background()
            if future is not None:
                pending.add(future)
    deadline = time.monotonic() + BACKGROUND_WAIT_S
    while pending and not stopping() and time.monotonic() < deadline:
        _, pending = concurrent.futures.wait(pending, timeout=BACKGROUND_SLICE_S)


def _failure_reason(watch: TreeWatch) -> str:
    """Why the tree failed, e.g. ``cuffs to hem: attempt 2: lift: grasp lost (left)``.

    A failed skill, an exhausted feedback or a failed VLM query explains a run; a gate's
    condition that failed is routing (the selector moved on), so it is named only when nothing
    else failed.
    """
    view = watch.view()
    failed = [n for n in view.nodes if view.status.get(n.path) == "FAILURE"]

    def describe(node) -> str:
        message = view.messages.get(node.path, "")
        return f"{node.name}: {message}" if message else f"{node.name} failed"

    for node in reversed(failed):
        if node.kind == "skill" or node.cls == "Ask":
            return describe(node)
    for node in reversed(failed):
        if node.kind == "feedback":
            return describe(node)
    for node in reversed(failed):
        if not node.children:
            return describe(node)
    return "the tree failed"
