"""Motions in flight, plans waiting for (or on) the planning thread, and that one thread.

Why a thread: planning a straight TCP line (IK every cycle) and checking a motion's clearance
take 20-400 ms, far more than a 20 ms tick or a 4 ms EGM cycle. ``MotionStreamer`` turns each
move command into a ``Plan`` and hands it to ``PlanQueue``; one worker computes the plans in
the order they came (FIFO), so moves issued back to back start in order, and each plan sees
the motions of the ones before it. ``wait_idle`` lets a simulator keep time still meanwhile.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
from tracer_bt.robots.handles import Handle
from tracer_bt.robots.kinematics import IKError
from tracer_bt.robots.trajectory import Segment

from tracer_bt.errors import RobotError
from tracer_bt.failures import Failure, FailureKind

__all__ = ["Motion", "Plan", "PlanQueue", "Replay", "State", "plan_error", "sample_in"]

State = tuple[np.ndarray, np.ndarray, np.ndarray]

# arms, start time [s] on the backend's clock -> the motion's segment (robots.trajectory)
Compute = Callable[[tuple[str, ...], float], object]


@dataclass
class Motion:
    """One motion (or brake) in flight: ``segment`` of ``arms`` from backend time ``start``."""

    arms: tuple[str, ...]
    segment: Segment
    start: float  # backend time [s]
    handle: Handle
    brake: bool = False


def sample_in(
    motions: Sequence[Motion], hold: Mapping[str, np.ndarray], arm: str, now: float
) -> State:
    """Setpoint (q, dq, ddq) of ``arm`` at ``now`` [s]: its motion's, else its hold."""
    for m in motions:
        if arm in m.arms:
            q, dq, ddq = m.segment.at(now - m.start)
            i = m.arms.index(arm) * 6
            return q[i : i + 6], dq[i : i + 6], ddq[i : i + 6]
    return hold[arm].copy(), np.zeros(6), np.zeros(6)


@dataclass
class Replay:
    """The arms' motions of a snapshot from ``since`` [s] for ``duration`` [s], stacked: what
    they do before a plan made for their state at ``since + duration`` takes over.
    """

    motions: tuple[Motion, ...]
    hold: dict[str, np.ndarray]
    arms: tuple[str, ...]
    since: float
    duration: float

    @property
    def dof(self) -> int:
        return 6 * len(self.arms)

    def at(self, t: float) -> State:
        t = self.since + min(max(t, 0.0), self.duration)
        states = [sample_in(self.motions, self.hold, a, t) for a in self.arms]
        return tuple(np.concatenate([s[k] for s in states]) for k in range(3))


@dataclass(eq=False)
class Plan:
    """One move command until its motion starts: ``compute`` gives its segment."""

    arms: tuple[str, ...]
    compute: Compute
    handle: Handle
    cancelled: bool = False


def plan_error(e: Exception) -> Failure:
    """The handle's failure for an exception raised while planning (IK reasons kept)."""
    if isinstance(e, IKError):
        return Failure(e.kind, f"{e} [{e.reason}]", e.parts)
    if isinstance(e, RobotError):
        return e.failure
    return Failure(FailureKind.ERROR, f"planning failed: {type(e).__name__}: {e}")


class PlanQueue:
    """One planning thread (started on first use) and the plans not yet started or dropped.

    Args:
        lock: the streamer's lock; plans are added and dropped under it.
    """

    def __init__(self, lock: threading.RLock):
        self._idle = threading.Condition(lock)
        self._plans: list[Plan] = []
        self._pool: ThreadPoolExecutor | None = None
        self.closed = False

    def submit(self, plan: Plan, work: Callable[[Plan], None]) -> None:
        """Queue ``plan``; ``work(plan)`` runs on the planning thread after earlier plans."""
        with self._idle:
            if self._pool is None:
                self._pool = ThreadPoolExecutor(1, thread_name_prefix="motion-plan")
            self._plans.append(plan)
        self._pool.submit(work, plan)

    def pending(self, arms: tuple[str, ...] | None = None) -> list[Plan]:
        """Plans not yet started (of any of ``arms``, or all)."""
        return [p for p in self._plans if arms is None or set(p.arms) & set(arms)]

    def drop(self, plan: Plan) -> None:
        """Forget ``plan`` (started, failed or cancelled); call under the lock."""
        if plan in self._plans:
            self._plans.remove(plan)
        if not self._plans:
            self._idle.notify_all()

    def wait_idle(self, timeout_s: float | None = None) -> bool:
        """Block until no plan is pending (False if ``timeout_s`` [s] passed first)."""
        with self._idle:
            return self._idle.wait_for(lambda: not self._plans, timeout_s)

    def close(self) -> None:
        """Stop the thread (after the plan it is on); pending plans must be dropped first."""
        self.closed = True
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
