"""The world in the real dual-arm cell: MujocoRobot binds it, grasps through it, GT aligns."""

import mujoco
import numpy as np
import pytest
from tracer_bt.robots.world import WorldOptions, make_world

from .conftest import FLAT


@pytest.fixture
def cell_robot():
    from tracer_bt.robots.models import cell_spec
    from tracer_bt.robots.mujoco import MujocoRobot

    made = []

    def make(name, seed=0, options=FLAT):
        spec = cell_spec()
        world = make_world(spec, name, seed=seed, texture="stripes", options=options)
        robot = MujocoRobot(spec.compile(), hooks=[world])
        made.append(robot)
        return world, robot

    yield make
    for robot in made:
        robot.close()


def test_gt_mask_matches_the_robot_camera_segmentation(cell_robot):
    world, robot = cell_robot("short_T-shirt")
    world.settle(robot, 0.2)
    frame = robot.camera()  # pose from the hand-eye file, as the skills see it
    flex = robot.model.ngeom + mujoco.mj_name2id(
        robot.model, mujoco.mjtObj.mjOBJ_FLEX, world.built.flex_name
    )
    seg = frame.segmentation == flex
    mask = world.object_mask(frame)
    assert (mask & seg).sum() / (mask | seg).sum() > 0.85


def test_robot_gripper_grasps_and_lifts_a_towel_corner(cell_robot):
    world, robot = cell_robot("towel")
    world.settle(robot, 0.2)
    corner = world.region_points("far_left").mean(axis=0)
    down = robot.state().arms["left"].tcp.quaternion

    def wait(handle):
        for _ in range(1000):
            if handle.done:
                break
            robot.spin(0.02)
        assert handle.done and handle.error is None

    from tracer_bt.geometry import Pose

    wait(robot.move_poses({"left": Pose(corner + [0, 0, 0.08], down)}))
    wait(robot.move_poses({"left": Pose(corner + [0, 0, 0.004], down)}, linear=True))
    wait(robot.set_gripper("left", True))
    assert world.holding("left") and robot.state().arms["left"].holding
    wait(robot.move_poses({"left": Pose(corner + [0, 0, 0.1], down)}, linear=True))
    assert world.region_points("far_left")[:, 2].max() > 0.07
    wait(robot.set_gripper("left", False))
    assert not world.holding("left")


@pytest.mark.parametrize("seed", range(4))
def test_randomised_starts_settle_cleanly(seed):
    from .conftest import build

    options = WorldOptions(fold_probability=1.0, wrinkle_probability=1.0)
    world, _, data = build("cloth_hat", seed=seed, options=options)
    world.settle(None, 0.4)
    pos = world.positions()
    assert np.isfinite(data.qpos).all()
    assert pos[:, 2].min() > -0.004 and pos[:, 2].max() < 0.08
    # isometric start: edges kept their rest length within 5 %
    tris = world.built.mesh.triangles
    edges = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    rest = np.linalg.norm(np.subtract(*world.built.rest[edges].transpose(1, 0, 2)), axis=1)
    now = np.linalg.norm(np.subtract(*pos[edges].transpose(1, 0, 2)), axis=1)
    assert np.abs(now / rest - 1).max() < 0.05
