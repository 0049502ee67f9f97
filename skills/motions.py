"""A motion sequence as a small state machine driven by ticks.

A pick-and-place is eight robot commands in a row (approach, descend, close, lift, carry,
lower, open, retreat) with checks in between (is the cloth still held?). None of them may block
a tick, so the sequence is a list of :class:`Step` values and :meth:`MotionSequence.poll` does at
most a little work per call: look at the running handle; when it is done, run the step's check
and start the next step. ``cancel`` brakes whatever is running.

The robot's handles (:class:`tracer_bt.protocols.MotionHandle`) carry their own failures, so a
failed step names itself and the backend's reason: ``"descend: joint limit left_joint_3"``,
and keeps the backend's kind (:class:`tracer_bt.failures.FailureKind`) for the skill to branch
on.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import Enum

import numpy as np

from tracer_bt.errors import TracerError
from tracer_bt.failures import Failure, FailureKind
from tracer_bt.protocols import MotionHandle, Robot

__all__ = [
    "AllHandles",
    "MotionSequence",
    "SequenceState",
    "Step",
    "Wait",
    "beyond",
    "edge_places",
    "handle_failure",
    "holding_check",
    "laying_points",
    "linear_to",
]


def holding_check(
    robot: Robot, arms: str | Sequence[str], doing: str
) -> Callable[[], Failure | None]:
    """A step check: every arm of ``arms`` (one name or several) still holds cloth, else a
    ``grasp_lost`` failure "grasp lost (the arms that let go) ``doing``".
    """
    names = (arms,) if isinstance(arms, str) else tuple(arms)

    def check() -> Failure | None:
        state = robot.state().arms
        lost = tuple(a for a in names if not state[a].holding)
        if not lost:
            return None
        return Failure(FailureKind.GRASP_LOST, f"grasp lost ({', '.join(lost)}) {doing}", lost)

    return check


def linear_to(robot: Robot, arm: str, pose: object) -> Callable[[], MotionHandle]:
    """A step start: a straight TCP line of ``arm`` to ``pose`` (arms at rest)."""
    return lambda: robot.move_poses({arm: pose}, linear=True)


def handle_failure(handle: MotionHandle) -> Failure | None:
    """A handle's failure; a handle that only has ``error`` (no ``failure``) reads as a fault."""
    failure = getattr(handle, "failure", None)
    if failure is not None:
        return failure
    return Failure(FailureKind.FAULT, handle.error) if handle.error else None


class SequenceState(Enum):
    """Where a :class:`MotionSequence` is."""

    RUNNING = "running"
    DONE = "done"
    FAILED = "failed"
    CANCELLED = "cancelled"


@dataclass(frozen=True)
class Step:
    """One command of a sequence.

    Attributes:
        name: shown in the journal and in failure reasons (``"lift"``).
        begin: starts the command and returns its handle (``None`` for an instant step, e.g. a
            bookkeeping action); called once, when the previous step has finished.
        check: called when the command is done without error; returns ``None`` when all is
            well, otherwise the failure (``grasp_lost``, ``"grasp lost (left)"``).
    """

    name: str
    begin: Callable[[], MotionHandle | None]
    check: Callable[[], Failure | None] | None = None


class AllHandles:
    """Several handles as one (e.g. both grippers): done when all are; the first error wins."""

    def __init__(self, handles: Sequence[MotionHandle]):
        self.handles = tuple(handles)

    @property
    def done(self) -> bool:
        return all(h.done for h in self.handles)

    @property
    def progress(self) -> float:
        return min((h.progress for h in self.handles), default=1.0)

    @property
    def error(self) -> str | None:
        failure = self.failure
        return failure.message if failure is not None else None

    @property
    def failure(self) -> Failure | None:
        return next((f for f in map(handle_failure, self.handles) if f is not None), None)

    def cancel(self) -> None:
        for h in self.handles:
            h.cancel()


class Wait:
    """A pause measured on the robot's own clock (simulated time in simulation).

    Lets cloth settle after a release without blocking a tick: done once
    ``robot.state().time`` has advanced by ``seconds`` since the handle was made, or sooner
    once a robot that can tell (``cloth_at_rest()``: the simulator, ``robots.mujoco.rest``)
    says the cloth lies still (``until_rest=False``, or a robot whose ``settle_at_rest`` is
    False, waits the full time). A real robot cannot see the cloth's speed and always waits
    ``seconds``.
    """

    def __init__(self, robot: Robot, seconds: float, *, until_rest: bool = True):
        self.robot = robot
        self.seconds = float(seconds)
        self.start = robot.state().time
        until_rest = until_rest and getattr(robot, "settle_at_rest", True)
        self._at_rest = getattr(robot, "cloth_at_rest", None) if until_rest else None
        self._rested = False
        self._cancelled = False

    def _elapsed(self) -> float:
        return self.robot.state().time - self.start

    @property
    def done(self) -> bool:
        if self._cancelled:
            return True
        if not self._rested and self._at_rest is not None:
            self._rested = bool(self._at_rest())
        return self._rested or self._elapsed() >= self.seconds

    @property
    def progress(self) -> float:
        if self.seconds <= 0 or self._rested:
            return 1.0
        return min(1.0, self._elapsed() / self.seconds)

    @property
    def error(self) -> str | None:
        return None

    @property
    def failure(self) -> Failure | None:
        return None

    def cancel(self) -> None:
        self._cancelled = True


class MotionSequence:
    """Run steps one after the other, one short look per :meth:`poll`.

    Args:
        steps: the commands in order.
        on_step: called as ``on_step(name)`` whenever a step starts (journal hook).
    """

    def __init__(self, steps: Sequence[Step], on_step: Callable[[str], None] | None = None):
        if not steps:
            raise ValueError("a MotionSequence needs at least one step")
        self.steps = tuple(steps)
        self.on_step = on_step
        self.index = -1
        self.handle: MotionHandle | None = None
        self.state = SequenceState.RUNNING
        self.failure: Failure | None = None  # why it failed or was cancelled, step named
        self._advance()

    @property
    def reason(self) -> str:
        """Why the sequence failed or was cancelled, step named ("" while fine)."""
        return self.failure.message if self.failure is not None else ""

    @property
    def step(self) -> str:
        """Name of the current step (the last one once done)."""
        return self.steps[min(max(self.index, 0), len(self.steps) - 1)].name

    def _advance(self) -> None:
        """Start the next step, skipping through instant ones."""
        while self.state is SequenceState.RUNNING:
            self.index += 1
            if self.index >= len(self.steps):
                self.state = SequenceState.DONE
                self.handle = None
                return
            step = self.steps[self.index]
            if self.on_step is not None:
                self.on_step(step.name)
            try:
                self.handle = step.begin()
            except TracerError as exc:  # e.g. RobotError: IK found no solution
                self.handle = None
                failure = getattr(exc, "failure", None) or Failure(FailureKind.ERROR, str(exc))
                self._fail(step, failure)
                return
            if self.handle is not None:
                return
            if not self._check(step):
                return

    def _fail(self, step: Step, failure: Failure) -> None:
        self.state = SequenceState.FAILED
        self.failure = failure.prefixed(step.name)

    def _check(self, step: Step) -> bool:
        failure = step.check() if step.check is not None else None
        if failure is not None:
            self._fail(step, failure)
            return False
        return True

    def poll(self) -> SequenceState:
        """Look at the running step once; start the next when it is done. Never blocks."""
        if self.state is not SequenceState.RUNNING:
            return self.state
        handle = self.handle
        if handle is not None and not handle.done:
            return self.state
        step = self.steps[self.index]
        failure = handle_failure(handle) if handle is not None else None
        if failure is not None:
            self._fail(step, failure)
            return self.state
        if self._check(step):
            self._advance()
        return self.state

    def cancel(self) -> None:
        """Cancel the running command (the robot brakes); the sequence ends CANCELLED."""
        if self.state is SequenceState.RUNNING:
            if self.handle is not None:
                self.handle.cancel()
            self.state = SequenceState.CANCELLED
            self.failure = Failure(FailureKind.CANCELLED, f"{self.step}: cancelled")


def laying_points(start: np.ndarray, goal: np.ndarray, top: float) -> tuple[np.ndarray, ...]:
    """The lift, carry and lower points (3,) [m] of a place that lays the cloth down.

    Three points on the laying arc (``tracer_bt.robots.world.laying.lay_path``) from ``start``
    (the grasp) to ``goal`` (the release), ``top`` [m] above their line at its middle: a quarter
    of the way forward at 87 % of the height (the lift), three quarters of the way, having
    passed over the fold line at the top (the carry), and the release (the lower, still moving
    forward). Lifting straight up, carrying at the top and lowering straight down drags the
    layer below and drops the edge.
    """
    from tracer_bt.robots.world.laying import lay_path  # lazy: the world's package imports MuJoCo

    path = lay_path(start, goal, height=top, points=6)
    return path[2], path[4], path[6]


def edge_places(
    picks: dict[str, np.ndarray], places: dict[str, np.ndarray], min_cos: float = 0.8
) -> dict[str, np.ndarray]:
    """Release points for two arms that carry one edge: both move by one shift across the edge.

    Two grasps on one edge (a T-shirt's shoulders folded onto its hem) lay it down rigidly: the
    same displacement for both keeps the edge's length and direction, where two release points
    chosen apart (the halves of a partly covered hem) squeeze or stretch it and bunch the fold.
    The shift is the mean displacement less its part along the edge: a fold about a line
    parallel to the edge moves the edge straight across it, and the sideways part (the visible
    halves of a hem the cuffs lie on are off centre) skews the fold. The arms carry one edge
    when their table-plane displacements point about the same way (cosine >= ``min_cos``), or
    when both go the same way across the edge without closing in on each other along it (a
    re-do of a nearly met fold: the hem's visible strip sends one shoulder 10 cm sideways for
    3 cm across). Arms closing in along the edge (two cuffs to the centre) keep their points.
    """
    if len(picks) != 2:
        return dict(places)
    moves = {a: np.asarray(places[a], float) - np.asarray(picks[a], float) for a in picks}
    (a, da), (b, db) = moves.items()
    edge = np.asarray(picks[b], float)[:2] - np.asarray(picks[a], float)[:2]
    norms = np.linalg.norm(da[:2]) * np.linalg.norm(db[:2])
    if norms <= 0 or float(np.linalg.norm(edge)) == 0:
        return dict(places)
    along = edge / np.linalg.norm(edge)
    across = np.array([-along[1], along[0]])
    parallel = float(da[:2] @ db[:2]) / norms >= min_cos
    same_side = float(da[:2] @ across) * float(db[:2] @ across) > 0
    closing = float(da[:2] @ along) * float(db[:2] @ along) < 0
    if not parallel and (closing or not same_side):
        return dict(places)
    shift = 0.5 * (da + db)
    shift[:2] -= float(shift[:2] @ along) * along
    out = {arm: np.asarray(picks[arm], float) + shift for arm in picks}
    for arm in out:  # heights stay those of the chosen release points
        out[arm][2] = places[arm][2]
    return out


def beyond(start: np.ndarray, goal: np.ndarray, distance: float) -> np.ndarray:
    """``goal`` (3,) moved ``distance`` [m] further along the table-plane direction start -> goal.

    Its height stays; a goal on the start (no direction) stays where it is.
    """
    goal = np.asarray(goal, float).copy()
    step = goal[:2] - np.asarray(start, float)[:2]
    norm = float(np.linalg.norm(step))
    if norm > 0:
        goal[:2] += distance * step / norm
    return goal
