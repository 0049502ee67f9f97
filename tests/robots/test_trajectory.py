"""Ruckig trajectories: within every limit from random states, synchronised, chained, braked."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tracer_bt.robots.cartesian import plan_linear
from tracer_bt.robots.kinematics import arm_kinematics, top_down_pose
from tracer_bt.robots.limits import arm_limits, cell_limits
from tracer_bt.robots.trajectory import (
    Chain,
    HoldSegment,
    OvershootError,
    TrajectoryError,
    check_limits,
    plan_brake,
    plan_joint_motion,
    sample,
)

LIMITS = cell_limits()
DT = 0.004


def _vec(lo, hi):
    return st.lists(st.floats(lo, hi, allow_nan=False), min_size=12, max_size=12).map(np.array)


@settings(max_examples=60, deadline=None)
@given(start=_vec(0.02, 0.98), target=_vec(0.02, 0.98), v=_vec(-1, 1), a=_vec(-1, 1))
def test_random_states_respect_limits_and_arrive(start, target, v, a):
    # Start from a moving state anywhere in the ranges (fractions of max speed and acceleration).
    start = LIMITS.lower + start * (LIMITS.upper - LIMITS.lower)
    target = LIMITS.lower + target * (LIMITS.upper - LIMITS.lower)
    dq0 = v * LIMITS.velocity * 0.9
    ddq0 = a * LIMITS.acceleration * 0.5
    try:
        seg = plan_joint_motion(start, target, LIMITS, start_dq=dq0, start_ddq=ddq0)
    except OvershootError as e:  # refused rather than passing a joint limit
        assert "overshoot" in str(e)
        return
    _, q, dq, ddq = sample(seg, DT)
    assert np.all(q >= LIMITS.lower - 1e-9) and np.all(q <= LIMITS.upper + 1e-9)
    np.testing.assert_allclose(q[-1], target, atol=1e-7)  # Ruckig's own precision: ~1e-8
    np.testing.assert_allclose(dq[-1], 0, atol=1e-7)
    # Velocity and acceleration exactly from Ruckig; jerk and the rest via the stream checker.
    assert np.all(np.abs(dq) <= np.maximum(LIMITS.velocity, np.abs(dq0)) * (1 + 1e-6) + 1e-9)
    assert np.all(np.abs(ddq) <= np.maximum(LIMITS.acceleration, np.abs(ddq0)) * (1 + 1e-6) + 1e-9)
    if np.all(np.abs(ddq0) < 1e-12) and np.all(np.abs(dq0) < 1e-12):
        assert check_limits(q, DT, LIMITS) == []


@settings(max_examples=30, deadline=None)
@given(start=_vec(0.02, 0.98), target=_vec(0.02, 0.98))
def test_from_rest_every_sample_within_limits(start, target):
    # anywhere in the joint ranges (as fractions of each range)
    start = LIMITS.lower + start * (LIMITS.upper - LIMITS.lower)
    target = LIMITS.lower + target * (LIMITS.upper - LIMITS.lower)
    seg = plan_joint_motion(start, target, LIMITS)
    _, q, _, _ = sample(seg, DT)
    assert check_limits(q, DT, LIMITS) == []


def test_both_arms_arrive_together():
    start = np.zeros(12)
    target = np.zeros(12)
    target[0] = 1.5  # left joint 1 far
    target[6 + 4] = 0.1  # right joint 5 a little
    seg = plan_joint_motion(start, target, LIMITS)
    times, q, dq, _ = sample(seg, 0.002)
    moving = np.abs(dq) > 1e-6
    last_left = times[np.where(moving[:, 0])[0][-1]]
    last_right = times[np.where(moving[:, 10])[0][-1]]
    first_right = times[np.where(moving[:, 10])[0][0]]
    assert abs(last_left - last_right) < 0.005
    assert first_right < 0.01  # it starts at once, it is not waiting for the left arm
    single = plan_joint_motion(start[6:], target[6:], arm_limits("right"))
    assert single.duration < seg.duration / 2


def test_checker_catches_violations():
    seg = plan_joint_motion(np.zeros(12), np.ones(12), LIMITS)
    _, q, _, _ = sample(seg, DT)
    assert check_limits(q, DT, LIMITS) == []
    fast = q[::2]  # the same path in half the time: twice the speed
    problems = check_limits(fast, DT, LIMITS)
    assert any("velocity" in p for p in problems)
    off = q.copy()
    off[5, 2] = LIMITS.upper[2] + 0.1
    assert any("position of left_joint_3" in p for p in check_limits(off, DT, LIMITS))


def test_target_outside_limits_is_refused_with_names():
    target = np.zeros(12)
    target[2] = 2.0  # joint 3 upper limit is 85 deg
    with pytest.raises(TrajectoryError, match=r"left_joint_3=114\.6 deg \(range -225\.\.85\)"):
        plan_joint_motion(np.zeros(12), target, LIMITS)


def test_brake_reaches_rest_within_limits():
    seg = plan_joint_motion(np.zeros(12), np.full(12, 1.0), LIMITS)
    q, dq, ddq = seg.at(seg.duration * 0.3)
    brake = plan_brake(q, dq, ddq, LIMITS)
    _, qb, dqb, _ = sample(brake, DT)
    np.testing.assert_allclose(dqb[-1], 0, atol=1e-9)
    assert brake.duration < 1.0
    np.testing.assert_allclose(qb[0], q, atol=1e-12)


def test_chain_is_continuous():
    a = plan_joint_motion(np.zeros(12), np.full(12, 0.5), LIMITS)
    b = plan_joint_motion(np.full(12, 0.5), np.full(12, -0.2), LIMITS)
    chain = Chain([a, HoldSegment(np.full(12, 0.5), 0.3), b])
    assert chain.duration == pytest.approx(a.duration + 0.3 + b.duration)
    np.testing.assert_allclose(chain.at(a.duration + 0.15)[0], 0.5)  # dwelling
    _, q, _, _ = sample(chain, DT)
    assert check_limits(q, DT, LIMITS) == []
    np.testing.assert_allclose(q[-1], -0.2, atol=1e-9)


def test_linear_move_follows_the_line_within_limits():
    kl, kr = arm_kinematics("left"), arm_kinematics("right")
    start = {
        "left": kl.solve(top_down_pose([0.45, 0.25, 0.25], 0.2)).q,
        "right": kr.solve(top_down_pose([0.55, -0.25, 0.25], -0.2)).q,
    }
    goals = {
        "left": top_down_pose([0.45, 0.25, 0.01], 0.2),
        "right": top_down_pose([0.6, -0.2, 0.15], -0.2),
    }
    seg = plan_linear(start, goals, 0.002)
    assert check_limits(seg.q, 0.002, cell_limits()) == []
    for i in range(0, len(seg.q), 25):
        p = kl.fk(seg.q[i, :6]).position  # on the vertical line x=0.45, y=0.25
        assert abs(p[0] - 0.45) < 1e-6 and abs(p[1] - 0.25) < 1e-6
    np.testing.assert_allclose(kr.fk(seg.q[-1, 6:]).position, [0.6, -0.2, 0.15], atol=1e-6)


def test_overshooting_blend_is_refused():
    start = np.zeros(12)
    start[2] = LIMITS.upper[2] - 0.05  # joint 3 just below +85 deg, moving up fast
    dq0 = np.zeros(12)
    dq0[2] = LIMITS.velocity[2]
    with pytest.raises(OvershootError, match="left_joint_3"):
        plan_joint_motion(start, start, LIMITS, start_dq=dq0)
