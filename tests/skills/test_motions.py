"""The tick-driven motion state machine against a fake robot whose handles take N spins."""

from types import SimpleNamespace

from tracer_bt.skills.motions import AllHandles, MotionSequence, SequenceState, Step, holding_check

from tracer_bt.failures import Failure, FailureKind
from tracer_bt.geometry import Pose


def run(seq, robot, max_ticks=100):
    ticks = 0
    while seq.poll() is SequenceState.RUNNING and ticks < max_ticks:
        robot.spin(0.02)
        ticks += 1
    return ticks


def test_steps_run_in_order_one_after_the_other(fake_robot):
    robot = fake_robot(spins_per_motion=3)
    started = []
    steps = [
        Step("approach", lambda: robot.move_poses({"left": Pose()})),
        Step("close", lambda: robot.set_gripper("left", True)),
        Step("lift", lambda: robot.move_poses({"left": Pose()}, linear=True)),
    ]
    seq = MotionSequence(steps, on_step=started.append)
    assert started == ["approach"]  # the first step starts at once; nothing else yet
    assert [entry[0] for entry in robot.log] == ["move_poses"]
    ticks = run(seq, robot)
    assert seq.state is SequenceState.DONE
    assert started == ["approach", "close", "lift"]
    assert [entry[0] for entry in robot.log] == ["move_poses", "set_gripper", "move_poses"]
    assert ticks == 9  # three commands of three spins each, none overlapping


def test_a_check_that_fails_stops_the_sequence_with_its_reason(fake_robot):
    robot = fake_robot(spins_per_motion=2)
    steps = [
        Step(
            "lift",
            lambda: robot.move_poses({"left": Pose()}),
            check=lambda: Failure(FailureKind.GRASP_LOST, "grasp lost (left)", ("left",)),
        ),
        Step("carry", lambda: robot.move_poses({"left": Pose()})),
    ]
    seq = MotionSequence(steps)
    run(seq, robot)
    assert seq.state is SequenceState.FAILED
    assert seq.reason == "lift: grasp lost (left)"
    assert seq.failure.kind is FailureKind.GRASP_LOST and seq.failure.parts == ("left",)
    assert len(robot.log) == 1  # carry never started


def test_backend_errors_name_the_step(fake_robot):
    robot = fake_robot(spins_per_motion=2, fail_next={"set_gripper": "gripper jammed"})
    seq = MotionSequence([Step("close", lambda: robot.set_gripper("left", True))])
    run(seq, robot)
    assert (seq.state, seq.reason) == (SequenceState.FAILED, "close: gripper jammed")
    assert seq.failure.kind is FailureKind.FAULT  # a handle's bare message reads as a fault
    robot = fake_robot(unreachable_below_x=0.1)
    seq = MotionSequence([Step("approach", lambda: robot.move_poses({"left": Pose()}))])
    assert seq.state is SequenceState.FAILED and "approach: IK found no solution" in seq.reason
    assert seq.failure.kind is FailureKind.UNREACHABLE  # the raised RobotError's kind


def test_instant_steps_and_cancel(fake_robot):
    robot = fake_robot(spins_per_motion=5)
    marks = []
    steps = [
        Step("mark", lambda: marks.append("x")),
        Step("move", lambda: robot.move_poses({"right": Pose()})),
    ]
    seq = MotionSequence(steps)
    assert marks == ["x"] and seq.step == "move"
    robot.spin(0.02)
    seq.cancel()
    assert seq.state is SequenceState.CANCELLED and seq.failure.kind is FailureKind.CANCELLED
    assert robot.handles[-1].cancelled


def test_all_handles_waits_for_the_slowest(fake_robot):
    robot = fake_robot(spins_per_motion=2)
    a = robot.set_gripper("left", True)
    robot.spins_per_motion = 4
    b = robot.set_gripper("right", True)
    both = AllHandles([a, b])
    for expected in (False, False, False, True):
        robot.spin(0.02)
        assert both.done is expected
    assert both.error is None and both.progress == 1.0


def test_wait_counts_robot_time_not_wall_time(fake_robot):
    from tracer_bt.skills.motions import Wait

    robot = fake_robot()
    wait = Wait(robot, 0.1)
    for _ in range(4):
        robot.spin(0.02)
    assert not wait.done and 0.7 < wait.progress < 0.9
    robot.spin(0.02)
    assert wait.done


class _RestingRobot:
    """A fake robot that says whether its cloth rests (``resting``, set by the test)."""

    def __init__(self, fake_robot):
        self.inner = fake_robot()
        self.resting = False

    def state(self):
        return self.inner.state()

    def spin(self, dt):
        self.inner.spin(dt)

    def cloth_at_rest(self):
        return self.resting


def test_wait_ends_once_the_robot_says_the_cloth_rests(fake_robot):
    from tracer_bt.skills.motions import Wait

    robot = _RestingRobot(fake_robot)
    wait = Wait(robot, 1.0)
    for _ in range(10):
        robot.spin(0.02)
        assert not wait.done and wait.progress < 0.25
    robot.resting = True
    assert wait.done and wait.progress == 1.0
    robot.resting = False  # done stays done: the next step has begun
    assert wait.done


def test_wait_without_cloth_at_rest_or_until_rest_waits_the_full_time(fake_robot):
    from tracer_bt.skills.motions import Wait

    robot = _RestingRobot(fake_robot)
    robot.resting = True
    told = _RestingRobot(fake_robot)  # a sim told to wait full settles (settle_at_rest=false)
    told.resting, told.settle_at_rest = True, False
    plain = Wait(fake_robot(), 0.1)  # a robot that cannot see its cloth (the real one)
    held = Wait(robot, 0.1, until_rest=False)
    for wait, r in ((plain, plain.robot), (held, robot), (Wait(told, 0.1), told)):
        for _ in range(4):
            r.spin(0.02)
            assert not wait.done
        r.spin(0.02)
        assert wait.done


def test_holding_check_names_every_arm_that_let_go():
    holding = {"left": True, "right": True}

    class Robot:
        def state(self):
            arms = {a: SimpleNamespace(holding=h) for a, h in holding.items()}
            return SimpleNamespace(arms=arms)

    both, left = (
        holding_check(Robot(), ("left", "right"), "after the lift"),
        holding_check(Robot(), "left", "while moving"),
    )
    assert both() is None and left() is None
    holding["right"] = False
    lost = both()
    assert (lost.kind, lost.message, lost.parts) == (
        FailureKind.GRASP_LOST, "grasp lost (right) after the lift", ("right",)
    )  # fmt: skip
    assert left() is None  # the left arm still holds
    holding["left"] = False
    assert both().message == "grasp lost (left, right) after the lift"
    assert left().parts == ("left",)
