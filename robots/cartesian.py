"""Straight-line TCP moves (approach, descend, retreat) as joint streams via IK along the line.

The path parameter of each arm (distance along its line [m]) gets a jerk-limited Ruckig profile,
one DoF per arm, time-synchronised so that both arms arrive together; orientation is slerped by
the same fraction. Every cycle the IK is solved seeded from the previous cycle's joints, giving
a ``SampledSegment`` at the backend's cycle. If the joint stream would break a joint limit
(near a singularity the joints move fast for a slow TCP) the profile is slowed and redone.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from tracer_bt.robots.kinematics import ArmKinematics, IKError, arm_kinematics
from tracer_bt.robots.limits import CartesianLimits, JointLimits, arm_limits, cartesian_limits
from tracer_bt.robots.trajectory import SampledSegment, TrajectoryError, check_limits, limit_ratios

from tracer_bt.failures import FailureKind
from tracer_bt.geometry import Pose

__all__ = ["plan_linear", "slerp"]


def slerp(q0: np.ndarray, q1: np.ndarray, fraction: float) -> np.ndarray:
    """Spherical interpolation of unit quaternions (w, x, y, z), shortest way."""
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    dot = float(np.dot(q0, q1))
    if dot < 0.0:
        q1, dot = -q1, -dot
    if dot > 0.9995:
        q = q0 + fraction * (q1 - q0)
        return q / np.linalg.norm(q)
    theta = np.arccos(dot)
    return (np.sin((1 - fraction) * theta) * q0 + np.sin(fraction * theta) * q1) / np.sin(theta)


def _profiles(lengths: np.ndarray, limits: CartesianLimits, dt: float) -> np.ndarray:
    """Path distance (N, arms) [m] every dt, jerk-limited and synchronised."""
    import ruckig

    n = len(lengths)
    otg, inp, traj = ruckig.Ruckig(n), ruckig.InputParameter(n), ruckig.Trajectory(n)
    inp.current_position = [0.0] * n
    inp.target_position = lengths.tolist()
    inp.max_velocity = [limits.velocity] * n
    inp.max_acceleration = [limits.acceleration] * n
    inp.max_jerk = [limits.jerk] * n
    result = otg.calculate(inp, traj)
    if result not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise TrajectoryError(
            f"Ruckig could not plan a linear profile: {result}", FailureKind.ERROR
        )
    steps = int(np.ceil(traj.duration / dt - 1e-9)) + 1
    times = np.minimum(np.arange(steps) * dt, traj.duration)
    return np.array([traj.at_time(float(t))[0] for t in times])


def plan_linear(
    start_q: Mapping[str, np.ndarray],
    targets: Mapping[str, Pose],
    dt: float,
    *,
    limits: CartesianLimits | None = None,
    joint_limits: JointLimits | None = None,
    kinematics: Mapping[str, ArmKinematics] | None = None,
    max_retimes: int = 4,
) -> SampledSegment:
    """A stream of the named arms' joints (stacked in the order of ``targets``) moving each
    TCP along a straight line from where ``start_q`` puts it to its target pose.

    Raises:
        IKError: a point on a line has no IK solution near the previous one.
        TrajectoryError: the joints cannot follow the line within their limits.
    """
    arms = tuple(targets)
    kin = {a: (kinematics or {}).get(a) or arm_kinematics(a) for a in arms}
    jl = joint_limits
    if jl is None:
        jl = arm_limits(arms[0])
        for a in arms[1:]:
            jl = jl.stack(arm_limits(a))
    cart = limits or cartesian_limits()
    starts = {a: kin[a].fk(start_q[a]) for a in arms}
    lengths = np.array([np.linalg.norm(targets[a].position - starts[a].position) for a in arms])
    # Pure rotations still need time: count 0.1 m per radian of turn.
    for i, a in enumerate(arms):
        dot = abs(float(np.dot(starts[a].quaternion, targets[a].quaternion)))
        lengths[i] = max(lengths[i], 0.1 * 2 * np.arccos(min(1.0, dot)), 1e-4)
    scale = 1.0
    for _ in range(max_retimes + 1):
        lim = CartesianLimits(
            cart.velocity * scale, cart.acceleration * scale**2, cart.jerk * scale**3
        )
        s = _profiles(lengths, lim, dt)
        q = _follow(arms, kin, start_q, starts, targets, s / lengths, dt)
        problems = check_limits(q, dt, jl)
        if not problems:
            return SampledSegment(q, dt)
        # Time scaling by k scales velocity by k, acceleration by k^2, jerk by k^3.
        v, a, j = limit_ratios(q, dt, jl)
        scale *= 0.97 * min(
            1 / max(v, 1e-9), a**-0.5 if a > 0 else 1.0, j ** (-1 / 3) if j > 0 else 1.0
        )
    raise TrajectoryError(
        f"linear move of {list(arms)} breaks joint limits even slowed: {problems[0]}"
    )


def _follow(arms, kin, start_q, starts, targets, fractions: np.ndarray, dt: float) -> np.ndarray:
    rows = []
    seeds = {a: np.asarray(start_q[a], dtype=float) for a in arms}
    for k in range(len(fractions)):
        row = []
        for i, a in enumerate(arms):
            f = float(min(max(fractions[k, i], 0.0), 1.0))
            p = (1 - f) * starts[a].position + f * targets[a].position
            quat = slerp(starts[a].quaternion, targets[a].quaternion, f)
            # Tight tolerances: the stream's jerk is a third difference over the cycle, so
            # IK noise of 1e-7 rad at 2 ms would read as 10 rad/s^3.
            try:
                r = kin[a].solve(Pose(p, quat), seeds[a], position_tol=1e-10, rotation_tol=1e-10)
            except IKError as e:
                raise IKError(f"linear move of {a} at {f:.0%} of the line: {e}", e.reason) from e
            if np.abs(r.q - seeds[a]).max() > 0.2:
                raise IKError(
                    f"linear move of {a}: the IK jumps branch at {f:.0%} of the line", "singular"
                )
            seeds[a] = r.q
            row.append(r.q)
        rows.append(np.concatenate(row))
    return np.array(rows)
