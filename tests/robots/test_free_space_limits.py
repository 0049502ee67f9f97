"""Free-space limits: an arm with its gripper open moves faster, never past the datasheet speed."""

import numpy as np
import pytest
from tracer_bt.robots.kinematics import top_down_pose
from tracer_bt.robots.limits import arm_limits, cartesian_limits, cell_limits
from tracer_bt.robots.models import cell_spec
from tracer_bt.robots.mujoco import MujocoRobot
from tracer_bt.robots.trajectory import check_limits

from tracer_bt.errors import RobotError

STEP = np.array([1.0, 0.3, -0.5, 0.8, -0.6, 1.0])  # [rad], within limits from home


def test_free_space_set_is_faster_and_inside_the_datasheet():
    handling, free = arm_limits("left"), arm_limits("left", free=True)
    # limits.yaml: handling at 0.5 of the datasheet speed, free space at 0.9; the base axis's
    # acceleration 4 -> 8 rad/s^2
    np.testing.assert_allclose(handling.velocity, 0.5 * handling.hard_velocity)
    np.testing.assert_allclose(free.velocity, 0.9 * free.hard_velocity)
    assert free.acceleration[0] == 8.0 and handling.acceleration[0] == 4.0
    assert np.all(free.velocity < free.hard_velocity)
    assert cartesian_limits(free=True).velocity == 2 * cartesian_limits().velocity


def test_a_config_without_free_space_keeps_the_handling_limits(tmp_path):
    config = tmp_path / "limits.yaml"
    config.write_text(
        "acceleration: [1, 1, 1, 1, 1, 1]\njerk: [9, 9, 9, 9, 9, 9]\nvelocity_scale: 0.3\n"
        "cartesian: {velocity: 0.1, acceleration: 0.5, jerk: 5}\n"
    )
    free = arm_limits("right", free=True, config=config)
    np.testing.assert_allclose(free.velocity, arm_limits("right", config=config).velocity)
    assert cartesian_limits(config, free=True).velocity == 0.1


def test_a_free_speed_above_the_datasheet_is_refused_with_file_and_key(tmp_path):
    config = tmp_path / "limits.yaml"
    config.write_text(
        "acceleration: [1, 1, 1, 1, 1, 1]\njerk: [9, 9, 9, 9, 9, 9]\nvelocity_scale: 0.5\n"
        "free_space: {velocity_scale: 1.5}\n"
    )
    arm_limits("left", config=config)  # the handling set is fine
    with pytest.raises(RobotError, match=r"limits\.yaml: free_space\.velocity_scale must be in"):
        arm_limits("left", free=True, config=config)


@pytest.fixture
def robot():
    r = MujocoRobot(cell_spec().compile())
    yield r
    r.close()


def _stream(robot, handle) -> tuple[np.ndarray, float]:
    t0, rows = robot.time, []
    while not handle.done:
        robot.spin(robot.dt)
        rows.append(np.concatenate([robot.state().arms[a].q for a in ("left", "right")]))
        assert robot.time - t0 < 10.0
    assert handle.error is None
    return np.array(rows), robot.time - t0


def test_open_gripper_moves_at_free_limits_closed_at_handling(robot):
    start = {a: s.q.copy() for a, s in robot.state().arms.items()}
    free_q, free_s = _stream(robot, robot.move_joints({"left": start["left"] + STEP}))
    _stream(robot, robot.move_joints({"left": start["left"]}))
    _stream(robot, robot.set_gripper("left", True))
    held_q, held_s = _stream(robot, robot.move_joints({"left": start["left"] + STEP}))
    assert check_limits(free_q, robot.dt, cell_limits(free=True)) == []
    assert check_limits(held_q, robot.dt, cell_limits()) == []
    # the open arm really uses the room: it passes the handling speed, and arrives sooner
    assert any("velocity" in p for p in check_limits(free_q, robot.dt, cell_limits()))
    assert free_s < 0.8 * held_s
    # the other arm's gripper does not matter: a command of the left arm alone
    _stream(robot, robot.set_gripper("left", False))
    _stream(robot, robot.set_gripper("right", True))
    _, again_s = _stream(robot, robot.move_joints({"left": start["left"]}))
    assert again_s == pytest.approx(free_s, abs=2 * robot.dt)


def test_a_line_of_an_open_gripper_is_faster(robot):
    above = top_down_pose([0.5, 0.25, 0.2], 0.0)
    down = top_down_pose([0.5, 0.25, 0.02], 0.0)
    _stream(robot, robot.move_poses({"left": above}))
    _, free_s = _stream(robot, robot.move_poses({"left": down}, linear=True))
    _stream(robot, robot.set_gripper("left", True))
    _, held_s = _stream(robot, robot.move_poses({"left": above}, linear=True))
    assert free_s < 0.75 * held_s
    assert robot.state().arms["left"].tcp.position[2] == pytest.approx(0.2, abs=1e-6)
