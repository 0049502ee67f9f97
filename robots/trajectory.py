"""Jerk-limited joint trajectories with Ruckig: plan, chain, sample at a cycle, check limits.

Every motion of the robot stack is a ``Segment``: a function of time on [0, duration] giving
joint positions [rad], velocities [rad/s] and accelerations [rad/s^2] for a stacked set of
joints (6 for one arm, 12 for both). Point-to-point moves are one Ruckig ``calculate`` over all
joints with time synchronisation, so both arms start and arrive together. Ruckig's free version
has no intermediate waypoints, so longer motions are ``Chain``s of segments, each starting at
the previous one's end state. Linear TCP moves (approach, retreat) are ``SampledSegment``s
built by ``tracer_bt.robots.cartesian``. ``check_limits`` verifies any sampled stream against the
limits by finite differences, so it holds for every kind of segment alike.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from tracer_bt.robots.limits import JointLimits

from tracer_bt.errors import RobotError
from tracer_bt.failures import FailureKind

__all__ = [
    "Chain",
    "HoldSegment",
    "OvershootError",
    "RuckigSegment",
    "SampledSegment",
    "Segment",
    "TrajectoryError",
    "check_limits",
    "limit_ratios",
    "plan_brake",
    "plan_joint_motion",
    "sample",
]


class TrajectoryError(RobotError):
    """Ruckig refused the inputs, or a stream broke a limit (kind ``limit`` unless told)."""

    default_kind = FailureKind.LIMIT


class Segment(Protocol):
    """Joint motion on t in [0, duration] [s]; outside it, the end states hold."""

    duration: float
    dof: int

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, dq, ddq), each (dof,), at time t [s] from the segment's start."""
        ...


@dataclass
class RuckigSegment:
    """One Ruckig trajectory (all joints time-synchronised)."""

    trajectory: object  # ruckig.Trajectory
    dof: int
    duration: float

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = min(max(t, 0.0), self.duration)
        q, dq, ddq = self.trajectory.at_time(t)
        return np.asarray(q), np.asarray(dq), np.asarray(ddq)


@dataclass
class HoldSegment:
    """Stand still at ``q`` for ``duration`` [s] (a dwell between chained segments)."""

    q: np.ndarray
    duration: float = 0.0

    @property
    def dof(self) -> int:
        return len(self.q)

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        z = np.zeros_like(self.q)
        return self.q.copy(), z, z.copy()


@dataclass
class SampledSegment:
    """Joint positions (N, dof) sampled every ``dt`` [s]; derivatives by finite differences."""

    q: np.ndarray
    dt: float
    dq: np.ndarray = field(init=False)
    ddq: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.q = np.asarray(self.q, dtype=float)
        if len(self.q) < 2:
            self.q = np.vstack([self.q, self.q])
        self.dq = np.gradient(self.q, self.dt, axis=0)
        self.dq[0] = 0.0
        self.dq[-1] = 0.0
        self.ddq = np.gradient(self.dq, self.dt, axis=0)

    @property
    def dof(self) -> int:
        return self.q.shape[1]

    @property
    def duration(self) -> float:
        return (len(self.q) - 1) * self.dt

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        x = min(max(t / self.dt, 0.0), len(self.q) - 1.0)
        i = min(int(x), len(self.q) - 2)
        a = x - i

        def lerp(v: np.ndarray) -> np.ndarray:
            return (1 - a) * v[i] + a * v[i + 1]

        return lerp(self.q), lerp(self.dq), lerp(self.ddq)


@dataclass
class Chain:
    """Segments played one after the other (each must start where the previous ends)."""

    segments: list[Segment]

    def __post_init__(self) -> None:
        if not self.segments:
            raise TrajectoryError("a Chain needs at least one segment", FailureKind.ERROR)
        self._starts = np.cumsum([0.0] + [s.duration for s in self.segments])

    @property
    def dof(self) -> int:
        return self.segments[0].dof

    @property
    def duration(self) -> float:
        return float(self._starts[-1])

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        i = int(np.searchsorted(self._starts, t, side="right")) - 1
        i = min(max(i, 0), len(self.segments) - 1)
        return self.segments[i].at(t - self._starts[i])


def _ruckig(dof: int):
    import ruckig

    return ruckig, ruckig.Ruckig(dof), ruckig.InputParameter(dof), ruckig.Trajectory(dof)


def _set_limits(inp, limits: JointLimits) -> None:
    inp.max_velocity = limits.velocity.tolist()
    inp.max_acceleration = limits.acceleration.tolist()
    inp.max_jerk = limits.jerk.tolist()


def plan_joint_motion(
    start_q: Sequence[float],
    target_q: Sequence[float],
    limits: JointLimits,
    *,
    start_dq: Sequence[float] | None = None,
    start_ddq: Sequence[float] | None = None,
) -> RuckigSegment:
    """Time-optimal synchronised motion from a state to rest at ``target_q`` [rad].

    Raises:
        TrajectoryError: the target lies outside the position limits, or Ruckig failed.
    """
    n = limits.dof
    target = np.asarray(target_q, dtype=float)
    if target.shape != (n,):
        raise TrajectoryError(
            f"target has shape {target.shape}; expected ({n},) for {limits.names}",
            FailureKind.ERROR,
        )
    bad = [
        f"{name}={np.degrees(v):.1f} deg (range {np.degrees(lo):.0f}..{np.degrees(hi):.0f})"
        for name, v, lo, hi in zip(limits.names, target, limits.lower, limits.upper)
        if not lo - 1e-9 <= v <= hi + 1e-9
    ]
    if bad:
        raise TrajectoryError("joint target outside the limits: " + ", ".join(bad))
    ruckig, otg, inp, traj = _ruckig(n)
    inp.current_position = np.asarray(start_q, dtype=float).tolist()
    inp.current_velocity = (np.zeros(n) if start_dq is None else np.asarray(start_dq)).tolist()
    inp.current_acceleration = (
        np.zeros(n) if start_ddq is None else np.asarray(start_ddq)
    ).tolist()
    inp.target_position = target.tolist()
    inp.target_velocity = [0.0] * n
    inp.target_acceleration = [0.0] * n
    _set_limits(inp, limits)
    result = otg.calculate(inp, traj)
    if result not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise TrajectoryError(
            f"Ruckig could not plan to {target.round(4).tolist()}: {result}", FailureKind.ERROR
        )
    moving = (
        start_dq is not None
        and np.any(np.asarray(start_dq) != 0)
        or (start_ddq is not None and np.any(np.asarray(start_ddq) != 0))
    )
    _check_extrema(traj, limits, bool(moving))
    return RuckigSegment(traj, n, float(traj.duration))


def _check_extrema(traj, limits: JointLimits, moving: bool) -> None:
    """Ruckig's free version ignores position limits: from a moving start the path can
    overshoot. Refuse such a plan (OvershootError). From rest each joint moves monotonically
    between two in-range values, so only plans from a moving state are checked, by sampling
    every 2 ms (Ruckig 0.19.4's ``position_extrema`` under-reports some braking profiles).
    """
    if not moving:
        return
    times = np.append(np.arange(0.0, traj.duration, 0.002), traj.duration)
    q = np.array([traj.at_time(float(t))[0] for t in times])
    lo_seen, hi_seen = q.min(axis=0), q.max(axis=0)
    for name, qmin, qmax, lo, hi in zip(limits.names, lo_seen, hi_seen, limits.lower, limits.upper):
        if qmin < lo - 1e-9 or qmax > hi + 1e-9:
            raise OvershootError(
                f"the motion would overshoot {name}: {np.degrees(qmin):.1f}.."
                f"{np.degrees(qmax):.1f} deg "
                f"(range {np.degrees(lo):.0f}..{np.degrees(hi):.0f})"
            )


class OvershootError(TrajectoryError):
    """A motion from a moving state would pass a joint limit on its way to the target."""


def plan_brake(
    q: Sequence[float], dq: Sequence[float], ddq: Sequence[float], limits: JointLimits
) -> RuckigSegment:
    """Jerk-limited stop: from (q, dq, ddq) to zero velocity and acceleration, time-synchronised."""
    n = limits.dof
    ruckig, otg, inp, traj = _ruckig(n)
    inp.control_interface = ruckig.ControlInterface.Velocity
    inp.current_position = np.asarray(q, dtype=float).tolist()
    inp.current_velocity = np.asarray(dq, dtype=float).tolist()
    inp.current_acceleration = np.asarray(ddq, dtype=float).tolist()
    inp.target_velocity = [0.0] * n
    inp.target_acceleration = [0.0] * n
    # A brake may use the full datasheet speed envelope it starts in, never more.
    inp.max_velocity = np.maximum(limits.hard_velocity, np.abs(dq)).tolist()
    inp.max_acceleration = np.maximum(limits.acceleration, np.abs(ddq)).tolist()
    inp.max_jerk = limits.jerk.tolist()
    result = otg.calculate(inp, traj)
    if result not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise TrajectoryError(f"Ruckig could not plan a brake: {result}", FailureKind.ERROR)
    return RuckigSegment(traj, n, float(traj.duration))


def sample(segment: Segment, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Times (N,) and q, dq, ddq (N, dof) every ``dt`` [s], the end state included."""
    n = int(np.ceil(segment.duration / dt - 1e-9)) + 1
    times = np.minimum(np.arange(n) * dt, segment.duration)
    rows = [segment.at(float(t)) for t in times]
    return times, *(np.array([r[k] for r in rows]) for k in range(3))


def limit_ratios(q: np.ndarray, dt: float, limits: JointLimits) -> np.ndarray:
    """Largest |derivative| / limit of a stream (N, dof) at ``dt``: (velocity, acc, jerk)."""
    q = np.asarray(q, dtype=float)
    out = np.zeros(3)
    bounds = (limits.velocity, limits.acceleration, limits.jerk)
    for k, bound in enumerate(bounds):
        if len(q) > k + 1:
            out[k] = float((np.abs(np.diff(q, n=k + 1, axis=0)) / dt ** (k + 1) / bound).max())
    return out


def check_limits(
    q: np.ndarray, dt: float, limits: JointLimits, *, rel_tol: float = 1e-3, pos_tol: float = 1e-6
) -> list[str]:
    """Every limit broken by a stream of positions (N, dof) sampled at ``dt`` [s].

    Velocity, acceleration and jerk are first, second and third finite differences; for a
    piecewise-constant-jerk trajectory those are weighted averages of the true derivatives,
    so a correct trajectory passes without slack beyond ``rel_tol``. Returns [] when fine.
    """
    q = np.asarray(q, dtype=float)
    problems: list[str] = []
    low = np.where(q < limits.lower - pos_tol)
    high = np.where(q > limits.upper + pos_tol)
    for rows, cols, what in ((*low, "below"), (*high, "above")):
        if len(rows):
            j = cols[0]
            problems.append(f"position of {limits.names[j]} {what} its limit at sample {rows[0]}")
    checks = (
        ("velocity", limits.velocity, 1),
        ("acceleration", limits.acceleration, 2),
        ("jerk", limits.jerk, 3),
    )
    for name, bound, order in checks:
        if len(q) <= order:
            break
        d = np.diff(q, n=order, axis=0) / dt**order
        ratio = np.abs(d) / bound
        if ratio.max() > 1.0 + rel_tol:
            i, j = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
            problems.append(
                f"{name} of {limits.names[j]} is {abs(d[i, j]):.4g} > limit {bound[j]:.4g} "
                f"at sample {i}"
            )
    return problems
