"""Arm-arm and arm-table clearance: capsule maths and refused motions."""

import numpy as np
import pytest
from tracer_bt.robots.collision import CollisionChecker, arm_capsules, segment_distances
from tracer_bt.robots.kinematics import arm_kinematics, top_down_pose
from tracer_bt.robots.models import cell_spec, home_joints
from tracer_bt.robots.mujoco import MujocoRobot

from tracer_bt.failures import TABLE_PART, FailureKind


@pytest.fixture(scope="module")
def checker():
    return CollisionChecker()


def q(arm, p, yaw=0.0):
    return arm_kinematics(arm).solve(top_down_pose(p, yaw)).q


def test_segment_distances_match_brute_force():
    rng = np.random.default_rng(0)
    a0, a1, b0, b1 = (rng.normal(size=(6, 3)) for _ in range(4))
    d = segment_distances(a0, a1, b0, b1)
    s = np.linspace(0, 1, 801)[:, None]
    for i in range(6):
        for j in range(6):
            pa, pb = a0[i] + s * (a1[i] - a0[i]), b0[j] + s * (b1[j] - b0[j])
            brute = np.linalg.norm(pa[:, None] - pb[None], axis=-1).min()
            assert d[i, j] <= brute + 1e-12 and brute - d[i, j] < 2e-3
    # parallel and degenerate (point) segments
    par = segment_distances(
        [[0, 0, 0]], [[1, 0, 0]], [[0, 1, 0], [2, 0, 0]], [[1, 1, 0], [2, 0, 0]]
    )
    np.testing.assert_allclose(par, [[1.0, 1.0]])


def test_capsules_cover_links_palm_and_open_fingers():
    names = {c.name for c in arm_capsules("left")}
    assert {"left_link_4_geom", "left_palm", "left_finger_a_geom", "left_finger_b_geom"} <= names
    finger = next(c for c in arm_capsules("left") if c.name == "left_finger_a_geom")
    assert finger.p0[1] == pytest.approx(0.046)  # body at q = 0 plus the 0.04 m opening


def test_home_and_separate_grasps_are_clear(checker):
    assert checker.problem(home_joints()) is None
    assert (
        checker.problem(
            {"left": q("left", [0.5, 0.15, 0.05]), "right": q("right", [0.5, -0.15, 0.05])}
        )
        is None
    )


def test_grippers_side_by_side_collide(checker):
    why = checker.problem(
        {"left": q("left", [0.5, 0.04, 0.1]), "right": q("right", [0.5, -0.04, 0.1])}
    )
    assert why.kind is FailureKind.COLLISION and "within" in why.message
    left, right = why.parts  # the two capsules that meet, one of each arm, named in the text
    assert left.startswith("left_") and right.startswith("right_")
    assert left in why.message and right in why.message


def test_table_top_is_respected(checker):
    assert checker.problem({"left": q("left", [0.5, 0.2, 0.005])}) is None  # tips 5 mm above
    why = checker.problem({"left": q("left", [0.5, 0.2, -0.005])})
    assert why.kind is FailureKind.COLLISION and "below the table top" in why.message
    assert why.parts[1] == TABLE_PART and "finger" in why.parts[0]


def test_motion_that_starts_in_collision_may_leave_it(checker):
    bad = {"left": q("left", [0.5, 0.04, 0.1]), "right": q("right", [0.5, -0.04, 0.1])}
    good = {"left": q("left", [0.5, 0.2, 0.1]), "right": bad["right"]}

    def leave(t):
        return {"left": (1 - t) * bad["left"] + t * good["left"], "right": bad["right"]}

    assert checker.motion_problem(leave, 1.0) is None
    entering = checker.motion_problem(lambda t: leave(1.0 - t), 1.0)
    assert entering.kind is FailureKind.COLLISION and "at t =" in entering.message


def test_robot_refuses_a_motion_into_the_other_arm():
    robot = MujocoRobot(cell_spec().compile())
    h = robot.move_poses({"right": top_down_pose([0.5, -0.05, 0.1], 0.0)})
    while not h.done:
        robot.spin(0.05)
    assert h.error is None
    h = robot.move_poses({"left": top_down_pose([0.5, 0.03, 0.1], 0.0)})
    robot.motion.wait_planned()  # planned off the caller's thread
    assert h.done and "refused" in h.error and "right_" in h.error
    assert h.failure.kind is FailureKind.COLLISION
    assert h.failure.parts[0].startswith("left_") and h.failure.parts[1].startswith("right_")
    unchecked = MujocoRobot(cell_spec().compile(), check_collisions=False)
    h = unchecked.move_poses({"left": top_down_pose([0.5, 0.2, -0.01], 0.0)})
    unchecked.motion.wait_planned()
    assert h.error is None
    h = robot.move_poses({"left": top_down_pose([0.5, 0.2, -0.01], 0.0)})
    robot.motion.wait_planned()
    assert "below the table" in h.error
    assert h.failure.kind is FailureKind.COLLISION and h.failure.parts[1] == TABLE_PART


def test_batch_and_single_checks_agree(checker):
    rng = np.random.default_rng(4)
    lo, hi = arm_kinematics("left").limits.lower, arm_kinematics("left").limits.upper
    ql = rng.uniform(lo * 0.5, hi * 0.5, (40, 6))
    qr = rng.uniform(lo * 0.5, hi * 0.5, (40, 6))
    batch = checker.problems({"left": ql, "right": qr})
    single = [checker.problem({"left": a, "right": b}) for a, b in zip(ql, qr)]
    assert batch == single and any(batch) and not all(batch)
