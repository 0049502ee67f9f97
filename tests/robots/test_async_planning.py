"""Moves plan on the planning thread: handles return at once, the arms hold, order and time kept.

A gated collision checker stands in for a slow planner: its check blocks until the test
releases it, so "the call returned before the plan was done" is a fact, not a timing.
"""

import threading
import time

import numpy as np
import pytest
from tracer_bt.robots.collision import CollisionChecker
from tracer_bt.robots.kinematics import arm_kinematics, top_down_pose
from tracer_bt.robots.limits import cell_limits
from tracer_bt.robots.models import cell_spec, home_joints
from tracer_bt.robots.motion import MotionStreamer
from tracer_bt.robots.trajectory import check_limits

from tracer_bt.failures import FailureKind

HOME = home_joints()
DT = 0.004
STEP = np.array([0.8, 0.25, -0.4, 0.6, -0.5, 0.8])  # [rad], within limits from home


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


class GatedChecker:
    """The real clearance check, entered only once the test opens the gate."""

    def __init__(self, gated_calls=1):
        self.entered = threading.Event()
        self.gate = threading.Event()
        self.calls = 0
        self.gated_calls = gated_calls
        self.real = CollisionChecker()

    def motion_problem(self, at, duration):
        self.calls += 1
        if self.calls <= self.gated_calls:
            self.entered.set()
            assert self.gate.wait(10.0), "the test never opened the gate"
        return self.real.motion_problem(at, duration)


@pytest.fixture
def gated():
    clock, checker = Clock(), GatedChecker()
    streamer = MotionStreamer(HOME, DT, clock, collisions=checker)
    yield streamer, clock, checker
    checker.gate.set()
    streamer.close()


def tick(streamer, clock, n):
    """n cycles of the backend: advance the clock, return the left arm's (q, dq) each cycle."""
    out = []
    for _ in range(n):
        clock.t += DT
        streamer.advance(DT)
        q, dq, _ = streamer.sample("left")
        out.append((q.copy(), dq.copy()))
    return out


def above(arm, z):
    p = arm_kinematics(arm).fk(HOME[arm]).position
    return top_down_pose([p[0], p[1], z], 0.0)


def test_linear_move_returns_before_its_plan_and_the_arms_hold(gated):
    streamer, clock, checker = gated
    q0 = HOME["left"].copy()
    target = above("left", 0.05)
    h = streamer.move_poses({"left": target}, linear=True)
    assert not h.done and h.error is None and h.progress == 0.0  # returned; plan not done
    assert checker.entered.wait(10.0)  # the plan is on the planning thread, held at the gate
    assert streamer.planning()
    for q, dq in tick(streamer, clock, 50):  # 0.2 s of backend time: the arm stands
        np.testing.assert_array_equal(q, q0)
        assert not dq.any()
    assert not h.done and h.progress == 0.0
    checker.gate.set()
    assert streamer.wait_planned(10.0) and h.error is None
    started = clock.t
    while not h.done:
        tick(streamer, clock, 1)
        assert clock.t - started < 10.0
    assert h.error is None
    tcp = arm_kinematics("left").fk(streamer.sample("left")[0]).position
    np.testing.assert_allclose(tcp, target.position, atol=1e-4)


def test_unreachable_target_surfaces_on_the_handle(gated):
    streamer, clock, _ = gated
    h = streamer.move_poses({"left": top_down_pose([1.6, 0.0, 0.1], 0.0)})
    assert streamer.wait_planned(10.0)
    assert h.done and "unreachable" in h.error
    assert h.failure.kind is FailureKind.UNREACHABLE
    h = streamer.move_poses({"left": top_down_pose([1.6, 0.0, 0.1], 0.0)}, linear=True)
    assert streamer.wait_planned(10.0)
    assert h.done and "linear move of left" in h.error and h.error.endswith("]")
    np.testing.assert_array_equal(streamer.sample("left")[0], HOME["left"])


def test_unknown_arm_is_refused_at_once(gated):
    streamer, _, _ = gated
    h = streamer.move_poses({"rigth": above("right", 0.2)})
    assert h.done and "did you mean 'right'" in h.error
    assert h.failure.kind is FailureKind.REFUSED


@pytest.mark.parametrize("how", ["cancel", "stop"])
def test_cancel_while_planning_drops_the_plan_and_keeps_the_arms_at_rest(gated, how):
    streamer, clock, checker = gated
    h = streamer.move_poses({"left": above("left", 0.05)}, linear=True)
    assert checker.entered.wait(10.0)
    if how == "cancel":
        h.cancel()
    else:
        stop = streamer.stop()
        assert stop.done and stop.error is None
    assert h.done and h.error == "cancelled"
    checker.gate.set()  # the plan finishes computing, and is thrown away
    assert streamer.wait_planned(10.0)
    for q, dq in tick(streamer, clock, 100):
        np.testing.assert_array_equal(q, HOME["left"])
        assert not dq.any()
    assert not streamer.moving("left") and h.error == "cancelled"


def test_back_to_back_commands_start_in_order(gated):
    streamer, clock, checker = gated
    first = streamer.move_joints({"left": HOME["left"] + 0.3})  # held at the gate
    assert checker.entered.wait(10.0)
    second_q = HOME["left"] - 0.2
    second = streamer.move_joints({"left": second_q})  # queued behind it, not overtaking
    checker.gate.set()
    assert streamer.wait_planned(10.0)
    assert first.done and "superseded" in first.error and not second.done
    tick(streamer, clock, 1)
    while not second.done:
        tick(streamer, clock, 10)
    assert second.error is None
    np.testing.assert_allclose(streamer.sample("left")[0], second_q, atol=1e-9)


def test_command_for_moving_arms_blends_in_at_its_lead_time():
    # A wall-clock-like backend: time runs on while the plan is computed (another thread
    # advances the clock), so the plan starts from where the arms will be `lead` ahead.
    clock = Clock()
    streamer = MotionStreamer(HOME, DT, clock, plan_lead_s=0.06)
    first = streamer.move_joints({"left": HOME["left"] + STEP, "right": HOME["right"] - STEP / 2})
    assert streamer.wait_planned(10.0) and first.error is None
    stream = [np.concatenate([streamer.sample(a)[0] for a in ("left", "right")])]
    for _ in range(30):
        clock.t += DT
        streamer.advance(DT)
        stream.append(np.concatenate([streamer.sample(a)[0] for a in ("left", "right")]))
    goal = {"left": HOME["left"] - 0.3, "right": HOME["right"] + 0.2}
    second = streamer.move_joints(goal)
    while not second.done:  # the EGM-like loop keeps sampling while the plan is made
        time.sleep(0.001)  # the backend's clock, at 4x real time
        clock.t += DT
        streamer.advance(DT)
        stream.append(np.concatenate([streamer.sample(a)[0] for a in ("left", "right")]))
        assert clock.t < 20.0
    streamer.close()
    assert "superseded" in first.error and second.error is None
    # No jump where the new plan took over: the stream keeps within the limits throughout.
    assert check_limits(np.array(stream), DT, cell_limits()) == []
    np.testing.assert_allclose(stream[-1], np.concatenate([goal["left"], goal["right"]]), atol=1e-9)


def test_fast_mode_runs_repeat_exactly():
    from tracer_bt.robots.mujoco import MujocoRobot

    model = cell_spec().compile()

    def run():
        robot = MujocoRobot(model)
        targets = [
            ({"left": above("left", 0.15), "right": above("right", 0.2)}, False),
            ({"left": above("left", 0.05)}, True),
            ({"left": above("left", 0.15), "right": above("right", 0.1)}, True),
        ]
        qs = []
        for goal, linear in targets:
            h = robot.move_poses(goal, linear=linear)
            while not h.done:
                robot.spin(0.02)
                s = robot.state()
                qs.append(np.concatenate([s.arms["left"].q, s.arms["right"].q, [s.time]]))
            assert h.error is None, h.error
        robot.close()
        return np.array(qs)

    a, b = run(), run()
    assert a.shape == b.shape and len(a) > 20
    np.testing.assert_array_equal(a, b)


def _gated_robot(realtime):
    from tracer_bt.robots.mujoco import MujocoRobot

    robot = MujocoRobot(cell_spec().compile(), realtime=realtime)
    checker = GatedChecker()
    robot.motion.collisions = checker
    return robot, checker


def test_realtime_spin_runs_on_while_the_arms_hold_for_the_plan():
    robot, checker = _gated_robot(realtime=True)
    q0 = robot.state().arms["left"].q
    h = robot.move_joints({"left": q0 + STEP})
    assert checker.entered.wait(10.0)
    t0 = robot.time
    for _ in range(5):
        robot.spin(0.02)  # does not wait: simulated (and wall) time goes on
    assert robot.time == pytest.approx(t0 + 0.1, abs=1e-9)
    np.testing.assert_array_equal(robot.state().arms["left"].q, q0)
    assert not h.done and h.progress == 0.0
    checker.gate.set()
    while not h.done:
        robot.spin(0.02)
    assert h.error is None
    np.testing.assert_allclose(robot.state().arms["left"].q, q0 + STEP, atol=1e-9)
    robot.close()


def test_fast_spin_waits_for_the_plan_so_the_motion_starts_when_commanded():
    robot, checker = _gated_robot(realtime=False)
    q0 = robot.state().arms["left"].q
    h = robot.move_joints({"left": q0 + STEP})
    t_cmd = robot.time
    opener = threading.Thread(target=lambda: checker.entered.wait(10.0) and checker.gate.set())
    opener.start()
    robot.spin(0.1)  # blocks until the plan is ready, then steps with the motion running
    opener.join()
    assert not robot.motion.planning() and h.error is None
    assert h.elapsed == pytest.approx(robot.time - t_cmd, abs=1e-9)  # started at t_cmd
    assert np.abs(robot.state().arms["left"].q - q0).max() > 1e-3
    robot.close()
