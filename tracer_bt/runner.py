"""The tick loop: tick at a fixed rate, advance the robot, halt cleanly, say how it went.

A halt - the run timeout, Ctrl-C or SIGTERM, a leaf that raised - goes through
:class:`tracer_bt.halt.StopPath`: ``robot.stop()`` brakes both arms first, then the tree is
stopped (every running leaf gets ``terminate``, a skill its ``halt()``), each step guarded so
that a raising ``halt()``, a failing journal or display cannot keep the arms from braking; the
loop keeps spinning the robot until the brake is done (bounded). Leaves should never block a
tick, but if one does, a signal still brakes the arms at once (from the stop path's thread) and
aborts the blocking tick after :data:`tracer_bt.halt.TICK_GRACE_S`.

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
import time
import traceback
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import py_trees

from tracer_bt.context import RunContext
from tracer_bt.halt import BRAKE_LIMIT_S, TICK_GRACE_S, StopPath, TickAborted, guarded
from tracer_bt.node_kinds import NodeKind
from tracer_bt.protocols import Measure
from tracer_bt.providers import RunOptions
from tracer_bt.result import (
    EXIT_BAD_INPUT,
    EXIT_FAILURE,
    EXIT_INTERRUPTED,
    EXIT_OK,
    RunResult,
    measure_line,
)
from tracer_bt.watch import TickChanges, TreeWatch

if TYPE_CHECKING:
    from tracer_bt.render.model import NodeInfo

__all__ = [
    "BRAKE_LIMIT_S",
    "EXIT_BAD_INPUT",
    "EXIT_FAILURE",
    "EXIT_INTERRUPTED",
    "EXIT_OK",
    "TICK_GRACE_S",
    "RunResult",
    "Runner",
]

Status = py_trees.common.Status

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
        self._ticks = 0  # ticks run so far (the halt's records are stamped with it)
        self.stop_path = StopPath(context.robot, context.journal)

    # -- stopping ---------------------------------------------------------------------------
    def request_stop(self, reason: str = "interrupted") -> None:
        """Ask the loop to halt before its next tick (safe from signal handlers and threads);
        the robot brakes at once, even while a leaf blocks the tick.
        """
        self.stop_path.request(reason)

    def _halt(self, reason: str) -> None:
        """Brake, stop every running node, journal and draw it, wait (bounded) for rest."""

        def draw(changes: TickChanges) -> None:
            if self.display is not None:  # passed below only when there is a display
                self.display(self.watch, changes, self._ticks, self._ticks * self.dt)

        self.stop_path.halt(
            self.root,
            reason,
            watch=self.watch,
            draw=draw if self.display is not None else None,
            dt=self.dt,
            realtime=self.realtime,
        )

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
        stop = self.stop_path.start()
        news: dict[str, int] = {}  # faults and warnings of the robot journalled so far
        robot = self.context.robot
        faults = getattr(robot, "faults", None)  # an optional method of a backend
        faults_before = tuple(faults()) if callable(faults) else ()
        timeout = self.options.timeout_s
        ticks, slow, outcome, reason = 0, 0, "", ""
        start = time.monotonic()
        deadline = start
        try:
            while True:
                if journal is not None:
                    journal.set_tick(ticks, ticks * self.dt)
                if stop.requested:
                    outcome, reason = "interrupted", str(stop.reason)
                    self._halt(reason)
                    break
                if timeout is not None and ticks * self.dt >= timeout - 1e-9:
                    outcome, reason = "timeout", f"timeout after {timeout:g} s"
                    self._halt(reason)
                    break
                began = time.perf_counter()
                stop.ticking = True
                status = watch.tick()
                stop.ticking = False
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
                    _wait_for_background(watch.last_ticked, lambda: stop.requested)
                if robot is not None:
                    robot.spin(self.dt)
                    if journal is not None:
                        _journal_robot_news(robot, journal, news)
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
        except TickAborted:  # a leaf blocked the tick past a stop request
            outcome = "interrupted"
            reason = f"{stop.reason} (a leaf blocked the tick; aborted it {stop.grace_s:g} s later)"
            self._halt(reason)
        except Exception as exc:  # a bug in a leaf: halt safely, report, keep the traceback
            outcome, reason = "error", f"{type(exc).__name__}: {exc}"
            if journal is not None:
                record = {"type": "error", "reason": reason, "traceback": traceback.format_exc()}
                guarded(stop.problems, "journal", journal.write, record)
            self._halt(reason)
        finally:
            stop.close()
        faults = getattr(robot, "faults", None)
        faulted = tuple(faults())[len(faults_before) :] if callable(faults) else ()
        if outcome == "success" and faulted:  # a run whose robot faulted is no success
            outcome, reason = "failure", f"robot fault: {faulted[0]}"
        if outcome == "failure" and robot is not None:
            stop.settle(self.dt, self.realtime)  # nothing may be left moving
        if robot is not None and journal is not None:  # a fault raised by the halt itself
            guarded(stop.problems, "journal", _journal_robot_news, robot, journal, news)
        wall = time.monotonic() - start
        measure = None
        if self.measure is not None:
            measure = guarded(stop.problems, "measure", self.measure)
        if outcome == "success" and measure is not None and not measure.passed:
            outcome = "failure"
            reason = f"measure {measure_line(measure)}"
        if stop.problems:
            reason += ("; " if reason else "") + "on the stop path: " + "; ".join(stop.problems)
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


def _journal_robot_news(robot: object, journal: Any, seen: dict[str, int]) -> None:
    """Journal each fault and warning the robot reports that is new since the last call (a
    backend's own: lost EGM feedback, a clamped command); ``seen`` keeps the counts.
    """
    for event, getter in (("robot_fault", "faults"), ("robot_warning", "warnings")):
        get = getattr(robot, getter, None)
        items = tuple(get()) if callable(get) else ()
        if len(items) < seen.get(event, 0):  # faults were reset
            seen[event] = 0
        for item in items[seen.get(event, 0) :]:
            journal.event(event, reason=str(item))
        seen[event] = len(items)


def _failure_reason(watch: TreeWatch) -> str:
    """Why the tree failed, e.g. ``cuffs to hem: attempt 2: lift: grasp lost (left)``.

    A failed skill, an exhausted feedback or a failed VLM query explains a run; a gate's
    condition that failed is routing (the selector moved on), so it is named only when nothing
    else failed.
    """
    view = watch.view()
    failed = [n for n in view.nodes if view.status.get(n.path) == "FAILURE"]

    def describe(node: NodeInfo) -> str:
        message = view.messages.get(node.path, "")
        return f"{node.name}: {message}" if message else f"{node.name} failed"

    for node in reversed(failed):
        if node.kind in (NodeKind.SKILL, NodeKind.ASK):
            return describe(node)
    for node in reversed(failed):
        if node.kind == NodeKind.FEEDBACK:
            return describe(node)
    for node in reversed(failed):
        if not node.children:
            return describe(node)
    return "the tree failed"
