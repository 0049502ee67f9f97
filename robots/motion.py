"""Arm motions in flight, shared by every backend: plan, supersede, brake, sample, finish.

A backend owns the clock and asks ``MotionStreamer.sample(arm, t)`` for each arm's setpoint
(q, dq, ddq) at its cycle. Commands become segments (robots.trajectory, robots.cartesian) that
start at the arms' current setpoint state, so a new command while moving blends from the
current velocity and acceleration. Rules: a command for arms that are already moving supersedes
their motion (its handle ends with an error; arms of that motion not in the new command brake);
``cancel`` and ``stop`` brake with Ruckig to rest; a handle ends when its arms stand still.
MujocoRobot drives it with simulated time, AbbRobot with the EGM cycle on the wall clock.

Threads: a command returns its handle at once; IK, lines, Ruckig and the collision check (20-400
ms together) run on one planning thread (robots.plans), in command order, outside ``lock``;
until a plan is ready its arms hold their setpoint. ``lock`` guards only installing a motion,
cancelling and braking. ``sample`` never takes it, reading an immutable snapshot of the
motions, so a streaming thread keeps its 4 ms cycle; ``advance`` skips a cycle rather than wait.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping, Sequence

import numpy as np
from tracer_bt.robots.cartesian import plan_linear
from tracer_bt.robots.collision import CollisionChecker
from tracer_bt.robots.handles import Handle, failed
from tracer_bt.robots.kinematics import arm_kinematics
from tracer_bt.robots.limits import JointLimits, arm_limits, cartesian_limits, cell_limits
from tracer_bt.robots.models import ARMS, check_arm
from tracer_bt.robots.plans import Motion, Plan, PlanQueue, Replay, State, plan_error, sample_in
from tracer_bt.robots.trajectory import Chain, Segment, plan_brake, plan_joint_motion

from tracer_bt.errors import RobotError
from tracer_bt.failures import Failure, FailureKind
from tracer_bt.geometry import Pose

__all__ = ["MotionStreamer"]

_PLAN_TRIES = 4  # plans of a command for moving arms redone when late, with a longer lead
_CANCELLED = Failure(FailureKind.CANCELLED, "cancelled")


def _failure(reason: Failure | str, kind: FailureKind) -> Failure:
    return reason if isinstance(reason, Failure) else Failure(kind, reason)


class MotionStreamer:
    """Setpoints of both arms over time; backends call ``sample`` and ``advance``.

    Thread-safe: the ABB backend samples on its EGM thread while commands come from the tick.

    Args:
        hold: joints (6,) [rad] each arm stands at initially.
        cycle_s: the backend's cycle [s] (linear moves are sampled at it).
        clock: the backend's time [s] (simulated or monotonic wall time).
        collisions: checker of arm-arm and arm-table clearance of every planned motion
            (None: no check).
        plan_lead_s: how far ahead [s] a command for moving arms is planned from, so that it
            can blend in exactly then; 0 suits a clock that stands still while planning
            (the simulator waits, see ``wait_planned``), ~0.1 a wall clock.
        carrying: whether an arm's gripper is closed (it may hold cloth); a command whose
            arms all carry nothing is planned with the free-space limits
            (``robots.limits``, ``free=True``). None: the handling limits for every command.
    """

    def __init__(
        self,
        hold: Mapping[str, np.ndarray],
        cycle_s: float,
        clock: Callable[[], float],
        collisions: CollisionChecker | None = None,
        plan_lead_s: float = 0.0,
        carrying: Callable[[str], bool] | None = None,
    ):
        self.carrying = carrying
        self.cycle_s = float(cycle_s)
        self.collisions = collisions
        self.clock = clock
        self.lock = threading.RLock()
        self.plan_lead_s = float(plan_lead_s)
        self._plans = PlanQueue(self.lock)
        self._hold = {a: np.asarray(hold[a], dtype=float).copy() for a in ARMS}
        self._limits = {(a, free): arm_limits(a, free=free) for a in ARMS for free in (False, True)}
        self._motions: tuple[Motion, ...] = ()  # replaced whole, never mutated: see sample()
        self._stop_waits: list[tuple[Handle, list[Motion]]] = []
        self._unaccounted_dt = 0.0
        self.refusal: str | None = None  # when set, every new command fails with it (a fault)

    # ------------------------------------------------------------------ queries
    def sample(self, arm: str, now: float | None = None) -> State:
        """Setpoint (q, dq, ddq), each (6,), of ``arm`` at time ``now`` [s] (default: the clock).

        Lock-free: writers set an arm's hold before they drop its motion from the snapshot,
        so a reader sees either the motion or the hold it ended at, never a gap.
        """
        now = self.clock() if now is None else now
        return sample_in(self._motions, self._hold, arm, now)

    def moving(self, arm: str) -> bool:
        """Whether a motion (or brake) of ``arm`` is in flight."""
        return any(arm in m.arms for m in self._motions)

    # ------------------------------------------------------------------ commands
    def move_joints(self, targets: Mapping[str, Sequence[float]]) -> Handle:
        """Time-synchronised Ruckig motion of the named arms to joint targets [rad].

        Returns at once; the motion is planned on the planning thread (see ``_run_plan``).
        """
        goals = {a: np.asarray(q, dtype=float).copy() for a, q in targets.items()}
        return self._submit(
            "move_joints", targets, lambda arms, t: self._plan_joints(arms, goals, t)
        )

    def _plan_joints(self, arms: tuple[str, ...], goals: Mapping[str, np.ndarray], t: float):
        start = [self.sample(a, t) for a in arms]
        q0, dq0, ddq0 = (np.concatenate([s[k] for s in start]) for k in range(3))
        goal = np.concatenate([goals[a] for a in arms])
        # A blend that would pass a joint limit raises OvershootError: braking first would
        # not help (it decelerates no harder), so the command is refused and the running
        # motion, planned within the limits, carries on.
        return plan_joint_motion(q0, goal, self.limits(arms), start_dq=dq0, start_ddq=ddq0)

    def move_poses(self, targets: Mapping[str, Pose], *, linear: bool = False) -> Handle:
        """TCP targets in world: IK seeded from the current setpoint, then a joint motion; or a
        straight TCP line sampled at the cycle when ``linear`` (the arms must be at rest).

        Returns at once; IK, the line and the collision check run on the planning thread.
        """
        poses = dict(targets)
        if linear:
            return self._submit("move_poses(linear)", targets, lambda a, t: self._line(a, poses, t))

        def compute(arms: tuple[str, ...], t: float):
            goals = {a: arm_kinematics(a).solve(poses[a], self.sample(a, t)[0]).q for a in arms}
            return self._plan_joints(arms, goals, t)

        return self._submit("move_poses", targets, compute)

    def _line(self, arms: tuple[str, ...], poses: Mapping[str, Pose], t: float):
        moving = [a for a in arms if self.moving(a)]
        if moving:
            raise RobotError(f"a linear move needs the arms at rest; {moving} are moving")
        start = {a: self.sample(a, t)[0] for a in arms}
        free = self.free(arms)
        return plan_linear(
            start,
            {a: poses[a] for a in arms},
            self.cycle_s,
            limits=cartesian_limits(free=free),
            joint_limits=self.limits(arms),
        )

    def _submit(self, what: str, targets: Mapping[str, object], compute) -> Handle:
        """Check the command now (arm names, faults), queue its planning, return its handle."""
        with self.lock:
            try:
                arms = self._check(targets)
            except RobotError as e:
                return failed(what, e.failure)
            plan = Plan(arms, compute, Handle(what, 0.0))
            plan.handle._on_cancel = lambda _h, p=plan: self._cancel_plan(p)
            self._plans.submit(plan, self._run_plan)
        return plan.handle

    def wait_planned(self, timeout_s: float | None = None) -> bool:
        """Block until every queued command is planned (started or failed); False on timeout."""
        return self._plans.wait_idle(timeout_s)

    def planning(self) -> bool:
        """Whether a command is queued or being planned (its arms hold still meanwhile)."""
        return bool(self._plans.pending())

    def _run_plan(self, plan: Plan) -> None:
        """Planning thread: plan, check clearance, start the motion (in queue order).

        Arms standing still (the usual case: skills command when the last move is done)
        start from where they stand when the plan is ready. If any arm is moving, the plan
        starts from the setpoints at ``t0 = now + plan_lead_s``: installed before t0, it
        replays the current motions up to t0 and then takes over, so the stream stays smooth;
        a plan ready after t0, or whose arms were braked meanwhile, is redone with more lead.
        """
        lead = self.plan_lead_s
        for _ in range(_PLAN_TRIES):
            began = self.clock()
            basis = {id(m) for m in self._motions}
            timed = bool(self._motions)
            t0 = began + (lead if timed else 0.0)
            try:
                seg = plan.compute(plan.arms, t0)
                self._check_collisions(plan.arms, seg, t0)
                error = None
            except Exception as e:  # noqa: BLE001 - every failure must reach the handle
                seg, error = None, plan_error(e)
            with self.lock:
                if plan.cancelled or self._plans.closed:
                    return
                now = self.clock()
                if error is None and timed:
                    braked = any(id(m) not in basis for m in self._motions)
                    if now > t0 + 1e-12 or braked:  # late: the arms have gone past t0
                        lead = max(2 * lead, 2 * (now - began), self.cycle_s)
                        continue
                    if t0 - now > 1e-12:  # early: the current motions lead up to t0
                        replay = Replay(self._motions, dict(self._hold), plan.arms, now, t0 - now)
                        seg = Chain([replay, seg])
                self._plans.drop(plan)
                if error is not None:
                    plan.handle.finish(error)
                else:
                    self._start(plan.arms, seg, plan.handle, now)
                return
        with self.lock:
            self._plans.drop(plan)
            plan.handle.finish(
                f"planning did not keep up with the moving arms ({_PLAN_TRIES} tries)",
                FailureKind.TIMEOUT,
            )

    def _cancel_plan(self, plan: Plan) -> None:
        """Cancel a command still planning: the arms it names brake (if moving) and rest."""
        with self.lock:
            plan.cancelled = True
            self._plans.drop(plan)
            for m in [m for m in self._motions if set(m.arms) & set(plan.arms) and not m.brake]:
                m.handle.cancel()
            braking = [m for m in self._motions if set(m.arms) & set(plan.arms)]
            if braking:
                self._stop_waits.append((plan.handle, braking))
            else:
                plan.handle.finish()

    def _drop_plans(self, reason: Failure) -> None:
        for plan in self._plans.pending():
            plan.cancelled = True
            self._plans.drop(plan)
            plan.handle.finish(reason)

    def close(self) -> None:
        """Cancel queued commands and stop the planning thread."""
        with self.lock:
            self._drop_plans(_CANCELLED)
        self._plans.close()

    def stop(self, failure: Failure | None = None) -> Handle:
        """Brake every moving arm to rest; the handle ends when all stand still.

        The commands braked (and those still planning) end with ``failure``, default kind
        ``cancelled``; a backend's fault passes its own, so the skills see why.
        """
        with self.lock:
            return self._stop(self.clock(), failure or _CANCELLED)

    def _stop(self, now: float, failure: Failure = _CANCELLED) -> Handle:
        self._drop_plans(failure)
        for m in [m for m in self._motions if not m.brake]:
            m.handle.cancel(failure)  # -> _cancel: brake from the current setpoint
        braking = list(self._motions)
        left = max((m.segment.duration - (now - m.start) for m in braking), default=0.0)
        handle = Handle("stop", left)
        if braking:
            self._stop_waits.append((handle, braking))
        else:
            handle.finish()
        return handle

    def abort(self, reason: Failure | str, kind: FailureKind = FailureKind.FAULT) -> None:
        """End every motion with ``reason`` (of ``kind`` when a message), holding each arm
        where its setpoint is now.
        """
        with self.lock:
            self._abort(_failure(reason, kind), self.clock())

    def _abort(self, reason: Failure, now: float) -> None:
        self._drop_plans(reason)
        ended = self._motions
        for m in ended:
            for a in m.arms:
                self._hold[a] = self.sample(a, now)[0]
        self._motions = ()
        for m in ended:
            m.handle.finish(reason)
        for handle, _ in self._stop_waits:
            handle.finish(reason)
        self._stop_waits.clear()

    def rehome(
        self,
        hold: Mapping[str, np.ndarray],
        reason: Failure | str,
        kind: FailureKind = FailureKind.FAULT,
    ) -> None:
        """End every motion with ``reason`` (of ``kind`` when a message) and stand the arms at
        ``hold`` (e.g. measured joints after a fault, when the setpoints and the real arms may
        have parted).
        """
        with self.lock:
            self._abort(_failure(reason, kind), self.clock())
            for a, q in hold.items():
                self._hold[a] = np.asarray(q, dtype=float).copy()

    def free(self, arms: tuple[str, ...]) -> bool:
        """Whether the named arms all carry nothing (their motions use the free-space limits)."""
        return self.carrying is not None and not any(self.carrying(a) for a in arms)

    def limits(self, arms: tuple[str, ...]) -> JointLimits:
        """Planning limits of the named arms stacked (6 or 12 joints), free-space ones when
        none of them carries (see ``carrying``).
        """
        free = self.free(arms)
        return cell_limits(arms, free=free) if len(arms) > 1 else self._limits[arms[0], free]

    # ------------------------------------------------------------------ time
    def advance(self, dt: float) -> None:
        """Account ``dt`` [s] of elapsed time up to the clock's now: progress, ended motions.

        If a command is being planned, the time is kept for the next call instead of waiting.
        """
        if not self.lock.acquire(blocking=False):
            self._unaccounted_dt += dt
            return
        try:
            dt, self._unaccounted_dt = dt + self._unaccounted_dt, 0.0
            self._advance(self.clock(), dt)
        finally:
            self.lock.release()

    def _advance(self, now: float, dt: float) -> None:
        ended = []
        for m in self._motions:
            m.handle.elapsed += dt
            if now - m.start >= m.segment.duration - 1e-9:
                q, _, _ = m.segment.at(m.segment.duration)
                for k, a in enumerate(m.arms):
                    self._hold[a] = q[6 * k : 6 * k + 6].copy()
                ended.append(m)
        if ended:
            self._motions = tuple(m for m in self._motions if m not in ended)
            for m in ended:
                m.handle.finish()
        for handle, braking in list(self._stop_waits):
            handle.elapsed += dt
            if all(b not in self._motions for b in braking):
                handle.finish()
                self._stop_waits.remove((handle, braking))

    def refusal_for(self, arm: str) -> Failure | None:
        """Why a command for ``arm`` (a gripper's, say) must be refused now (``None`` if not)."""
        try:
            self._check({arm: None})
        except RobotError as e:
            return e.failure
        return None

    # ------------------------------------------------------------------ internals
    def _check(self, targets: Mapping[str, object]) -> tuple[str, ...]:
        if not targets:
            raise RobotError(f"no targets given; name one or more of {list(ARMS)}")
        for a in targets:
            check_arm(a)
        if self.refusal:
            raise RobotError(f"robot is in fault: {self.refusal}", FailureKind.FAULT)
        return tuple(a for a in ARMS if a in targets)

    def _check_collisions(self, arms: tuple[str, ...], seg: Segment, now: float) -> None:
        """Raise RobotError (kind ``collision``, the two parts) if the motion (with the other
        arm on its own plan) collides.
        """
        if self.collisions is None:
            return

        def at(t: float) -> dict[str, np.ndarray]:
            q = seg.at(t)[0]
            out = {a: q[6 * k : 6 * k + 6] for k, a in enumerate(arms)}
            for a in ARMS:
                if a not in out:
                    out[a] = self.sample(a, now + t)[0]
            return out

        why = self.collisions.motion_problem(at, seg.duration)
        if why is not None:
            raise RobotError(f"motion of {list(arms)} refused: {why}", why.kind, why.parts)

    def _start(self, arms: tuple[str, ...], seg: Segment, handle: Handle, now: float) -> Handle:
        old = [m for m in self._motions if set(m.arms) & set(arms)]
        added = []
        for m in old:
            rest = tuple(a for a in m.arms if a not in arms)
            if rest:  # the superseded motion's other arms brake from where they are
                added.append(
                    self._brake_motion(rest, self._states(m, now), Handle("brake", 0.0), now)
                )
        handle.duration = seg.duration
        motion = Motion(arms, seg, now, handle)
        motion.handle._on_cancel = lambda _h, m=motion: self._cancel(m)
        added.append(motion)
        self._motions = tuple(m for m in self._motions if m not in old) + tuple(added)
        for m in old:
            if not m.brake:
                m.handle.finish("superseded by a new motion command", FailureKind.SUPERSEDED)
        return motion.handle

    def _states(self, m: Motion, now: float) -> dict[str, State]:
        q, dq, ddq = m.segment.at(now - m.start)
        return {
            a: (q[6 * k : 6 * k + 6], dq[6 * k : 6 * k + 6], ddq[6 * k : 6 * k + 6])
            for k, a in enumerate(m.arms)
        }

    def _cancel(self, m: Motion) -> None:
        with self.lock:
            if m not in self._motions:
                m.handle.finish()
                return
            now = self.clock()
            brake = self._brake_motion(m.arms, self._states(m, now), m.handle, now)
            self._motions = tuple(x for x in self._motions if x is not m) + (brake,)

    def _brake_motion(
        self, arms: tuple[str, ...], state: Mapping[str, State], handle: Handle, now: float
    ) -> Motion:
        """A Ruckig brake of ``arms`` from ``state`` to rest, ending ``handle``."""
        seg = plan_brake(
            np.concatenate([state[a][0] for a in arms]),
            np.concatenate([state[a][1] for a in arms]),
            np.concatenate([state[a][2] for a in arms]),
            self.limits(arms),
        )
        handle.duration = handle.elapsed + seg.duration
        return Motion(arms, seg, now, handle, brake=True)
