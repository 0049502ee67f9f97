"""MotionStreamer rules that both backends share (driven here by a hand-moved clock)."""

import numpy as np
from tracer_bt.robots.handles import Handle
from tracer_bt.robots.limits import arm_limits
from tracer_bt.robots.models import home_joints
from tracer_bt.robots.motion import MotionStreamer
from tracer_bt.robots.trajectory import check_limits, plan_joint_motion

from tracer_bt.failures import FailureKind


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def run(streamer, clock, handle, dt=0.004, limit_s=10.0):
    qs = []
    while not handle.done:
        clock.t += dt
        streamer.advance(dt)
        qs.append(streamer.sample("left")[0])
        assert clock.t < limit_s
    return np.array(qs)


def test_blend_that_would_pass_a_limit_is_refused_and_the_motion_carries_on():
    clock = Clock()
    streamer = MotionStreamer(home_joints(), 0.004, clock)
    lim = arm_limits("left")
    # A motion planned with 3x the dynamics heads to joint 3's limit; retargeting just short of
    # it near the end cannot blend without passing the limit.
    fast = type(lim)(lim.names, lim.lower, lim.upper, lim.velocity * 3, lim.acceleration * 3,
                     lim.jerk * 3, lim.hard_velocity * 3)  # fmt: skip
    q0 = home_joints()["left"]
    up = q0.copy()
    up[2] = lim.upper[2]
    first = streamer._start(("left",), plan_joint_motion(q0, up, fast), Handle("fast", 0), clock.t)
    while streamer.sample("left")[0][2] < lim.upper[2] - 0.15:
        clock.t += 0.004
        streamer.advance(0.004)
    near = streamer.sample("left")[0].copy()
    near[2] += 0.01
    h = streamer.move_joints({"left": near})
    streamer.wait_planned()
    assert h.done and "overshoot left_joint_3" in h.error
    assert h.failure.kind is FailureKind.LIMIT
    qs = run(streamer, clock, first)
    assert first.error is None and qs[:, 2].max() <= lim.upper[2] + 1e-9
    np.testing.assert_allclose(qs[-1], up, atol=1e-7)


def test_cancel_and_stop_end_handles_at_rest():
    clock = Clock()
    streamer = MotionStreamer(home_joints(), 0.004, clock)
    q0 = home_joints()["left"]
    h = streamer.move_joints({"left": q0 + np.array([1.0, 0.3, -0.5, 0.8, -0.6, 1.0])})
    streamer.wait_planned()
    for _ in range(100):
        clock.t += 0.004
        streamer.advance(0.004)
    stop = streamer.stop()
    qs = run(streamer, clock, stop)
    assert h.done and h.error == "cancelled" and stop.error is None
    assert h.failure.kind is FailureKind.CANCELLED
    assert np.abs(streamer.sample("left")[1]).max() < 1e-9
    assert check_limits(qs, 0.004, arm_limits("left")) == []


def test_fault_refuses_new_commands():
    clock = Clock()
    streamer = MotionStreamer(home_joints(), 0.004, clock)
    streamer.refusal = "EGM feedback missing"
    h = streamer.move_joints({"left": home_joints()["left"]})
    assert h.done and h.error == "robot is in fault: EGM feedback missing"
    assert h.failure.kind is FailureKind.FAULT
