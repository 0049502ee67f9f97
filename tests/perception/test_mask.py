"""The camera-side object mask: table plane from depth, minus the arms; scored on segmentation."""

import numpy as np
import pytest
from tracer_bt.perception.mask import arm_capsules_world, fit_plane, mask_iou, object_mask


def test_plane_fit_recovers_a_tilted_table_among_outliers():
    rng = np.random.default_rng(0)
    xy = rng.uniform(-0.5, 0.5, (2000, 2))
    z = 0.1 * xy[:, 0] + 0.3 + rng.normal(0, 3e-4, 2000)  # 5.7 deg tilt
    pts = np.column_stack([xy, z])
    pts[:300, 2] += rng.uniform(0.01, 0.2, 300)  # things on the table
    n, d, inliers = fit_plane(pts, 0.002, 64, rng)
    expected = np.array([-0.1, 0.0, 1.0]) / np.linalg.norm([-0.1, 0.0, 1.0])
    assert np.allclose(n, expected, atol=2e-3)
    assert d == pytest.approx(-0.3 / np.linalg.norm([-0.1, 0.0, 1.0]), abs=1e-3)
    assert inliers[300:].mean() > 0.99 and inliers[:300].mean() < 0.05


def test_plane_fit_refuses_a_wall():
    rng = np.random.default_rng(0)
    pts = np.column_stack([np.zeros(500), rng.uniform(0, 1, (500, 2))])
    with pytest.raises(ValueError, match="near-horizontal"):
        fit_plane(pts, 0.002, 32, rng)


@pytest.fixture(scope="module")
def cell_scene():
    import mujoco
    from tracer_bt.robots.kinematics import top_down_pose
    from tracer_bt.robots.models import cell_spec
    from tracer_bt.robots.mujoco import MujocoRobot
    from tracer_bt.robots.world import make_world

    spec = cell_spec()
    world = make_world(spec, "towel", seed=2, texture="plaid")
    robot = MujocoRobot(spec.compile(), hooks=[world])
    world.settle(robot, 0.3)
    flex = mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_FLEX, world.built.flex_name)
    seg_id = world.model.ngeom + flex
    frames = [robot.camera()]
    centre = world.positions().mean(axis=0)
    handle = robot.move_poses({"left": top_down_pose(centre + [0.0, 0.05, 0.12], 0.0)})
    while not handle.done:
        robot.spin(0.05)
    frames.append(robot.camera())
    joints = {a: s.q for a, s in robot.state().arms.items()}
    yield frames, seg_id, joints
    robot.close()


def test_mask_matches_segmentation_and_removes_the_arm(cell_scene):
    (flat, arm_in_view), seg_id, joints = cell_scene
    assert mask_iou(object_mask(flat), flat.segmentation == seg_id) > 0.95
    truth = arm_in_view.segmentation == seg_id
    without = mask_iou(object_mask(arm_in_view), truth)
    with_arms = mask_iou(object_mask(arm_in_view, arm_capsules_world(joints)), truth)
    assert with_arms > 0.9 and with_arms > without + 0.05


def test_mask_needs_depth(cell_scene):
    import dataclasses

    frame = dataclasses.replace(cell_scene[0][0], depth=None)
    with pytest.raises(ValueError, match="depth"):
        object_mask(frame)
