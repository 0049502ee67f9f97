"""Single-step primitives (pull_out, pull, hang) against the fake robot."""

import numpy as np
import py_trees
import pytest
from tracer_bt.skills.grasp_move import Hang, Pull, PullOut

from tracer_bt.context import RunContext
from tracer_bt.errors import SkillError
from tracer_bt.failures import FailureKind

Status = py_trees.common.Status


class Heat:
    def __init__(self, heat):
        self.heat = heat

    def predict(self, frame, affordance, object_name=None):
        return self.heat


def run(cls, robot, heat, **params):
    skill = cls("x", cls.Params(**params))
    skill.setup(context=RunContext(robot=robot, perception=Heat(heat)))
    for _ in range(200):
        skill.tick_once()
        if skill.status != Status.RUNNING:
            return skill
        robot.spin(0.05)
    raise AssertionError("never finished")


def test_pull_moves_the_grasped_edge_along_minus_y_then_releases(fake_robot, down_frame, blobs):
    robot = fake_robot(frame=down_frame())
    skill = run(Pull, robot, blobs([(130, 60)]))  # world (0.5, -0.5, 0): the right arm's side
    assert skill.status == Status.SUCCESS, skill.reason
    moves = [e for e in robot.log if e[0] == "move_poses"]
    grasp, moved = moves[1][1]["right"], moves[2][1]["right"]
    np.testing.assert_allclose(moved.position - grasp.position, [0.0, -0.25, 0.0], atol=1e-12)
    assert ("set_gripper", "right", False) in robot.log and robot.log[-1][0] == "move_joints"


def test_hang_keeps_holding_and_pull_out_turns_the_fingers(fake_robot, down_frame, blobs):
    robot = fake_robot(frame=down_frame())
    skill = run(Hang, robot, blobs([(40, 60)]))
    assert skill.status == Status.SUCCESS
    assert robot.log[-1][0] == "move_poses" and robot.holding["left"]
    assert ("set_gripper", "left", False) not in robot.log
    robot = fake_robot(frame=down_frame())
    run(PullOut, robot, blobs([(40, 60)]))
    approach = robot.log[0][1]["left"]
    np.testing.assert_allclose(
        approach.rotation[:, 1], [1.0, 0.0, 0.0], atol=1e-12
    )  # fingers along x


def test_lost_grasp_and_no_region_are_reasons(fake_robot, down_frame, blobs):
    robot = fake_robot(frame=down_frame())
    original = robot.set_gripper
    robot.set_gripper = lambda arm, close: (
        original(arm, close),
        robot.holding.update({arm: False}),
    )[0]
    skill = run(PullOut, robot, blobs([(40, 60)]))
    assert (skill.status, skill.reason) == (Status.FAILURE, "move: grasp lost (left) while moving")
    assert skill.failure.kind is FailureKind.GRASP_LOST and skill.failure.parts == ("left",)
    skill = run(Hang, fake_robot(frame=down_frame()), np.zeros((120, 160), np.float32))
    assert skill.reason.startswith("no region found")
    assert skill.failure.kind is FailureKind.NO_TARGET
    with pytest.raises(SkillError, match="did you mean 'pull_out'"):
        PullOut.Params(affordance="pullout")
