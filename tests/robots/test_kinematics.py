"""IK: round trips over the workspace the skills use, and clear failures."""

import numpy as np
import pytest
from tracer_bt.robots.kinematics import REACH_M, IKError, arm_kinematics, top_down_pose

from tracer_bt.failures import FailureKind
from tracer_bt.geometry import Pose


def _rot_err_deg(a: Pose, b: Pose) -> float:
    c = (np.trace(a.rotation.T @ b.rotation) - 1) / 2
    return float(np.degrees(np.arccos(np.clip(c, -1, 1))))


def _workspace_sample(arm: str, rng) -> Pose:
    side = 1.0 if arm == "left" else -1.0
    y = side * rng.uniform(-0.15, 0.5)
    p = np.array([rng.uniform(0.22, 0.78), y, rng.uniform(0.0, 0.35)])
    return top_down_pose(p, rng.uniform(-np.pi / 2, np.pi / 2))


@pytest.mark.parametrize("arm", ["left", "right"])
def test_top_down_round_trips(arm):
    k = arm_kinematics(arm)
    rng = np.random.default_rng(11 if arm == "left" else 12)
    seed = k.solve(top_down_pose([0.5, 0.0, 0.2], 0.0)).q
    good = 0
    n = 150
    for _ in range(n):
        target = _workspace_sample(arm, rng)
        try:
            q = k.solve(target, seed).q
        except IKError:
            continue
        got = k.fk(q)
        assert k.limits.within_position(q)
        if (
            np.linalg.norm(got.position - target.position) < 1e-3
            and _rot_err_deg(got, target) < 0.5
        ):
            good += 1
    assert good / n >= 0.99


@pytest.mark.parametrize("arm", ["left", "right"])
def test_random_configuration_round_trips(arm):
    k = arm_kinematics(arm)
    rng = np.random.default_rng(5)
    good = 0
    n = 100
    for _ in range(n):
        q_true = rng.uniform(k.limits.lower * 0.9, k.limits.upper * 0.9)
        target = k.fk(q_true)
        seed = q_true + rng.normal(0, 0.3, 6)
        try:
            q = k.solve(target, seed).q
        except IKError:
            continue
        got = k.fk(q)
        if (
            np.linalg.norm(got.position - target.position) < 1e-3
            and _rot_err_deg(got, target) < 0.5
        ):
            good += 1
    assert good / n >= 0.99


def test_top_down_pose_axes():
    pose = top_down_pose([0.4, 0.1, 0.05], np.pi / 2)
    np.testing.assert_allclose(pose.rotation[:, 2], [0, 0, -1], atol=1e-12)
    np.testing.assert_allclose(pose.rotation[:, 0], [0, 1, 0], atol=1e-12)
    assert np.linalg.det(pose.rotation) == pytest.approx(1.0)


def test_far_target_is_unreachable():
    k = arm_kinematics("left")
    with pytest.raises(IKError) as e:
        k.solve(top_down_pose([1.5, 0.3, 0.1], 0.0))
    assert e.value.reason == "unreachable"
    assert e.value.kind is FailureKind.UNREACHABLE and e.value.failure.kind == "unreachable"
    assert f"{REACH_M:.3f}" in str(e.value)


def test_orientation_out_of_reach_is_unreachable_not_wrong():
    # Within the reach sphere, but the TCP pointing down at the very edge is impossible.
    k = arm_kinematics("left")
    with pytest.raises(IKError) as e:
        k.solve(top_down_pose([0.05, 0.33, 1.05], 0.0))
    assert e.value.reason in ("unreachable", "singular")


def test_target_needing_joint_beyond_limits_says_limits():
    k = arm_kinematics("left")
    q = np.array([0.3, 0.4, 0.6, 0.2, 1.0, 0.0])
    lim = k.limits
    try:
        # A reachable pose, solved with a tightened joint 3 range that excludes its solutions.
        k.limits = type(lim)(
            lim.names,
            lim.lower,
            np.where(np.arange(6) == 2, -0.5, lim.upper),
            lim.velocity,
            lim.acceleration,
            lim.jerk,
            lim.hard_velocity,
        )
        with pytest.raises(IKError) as e:
            k.solve(k.fk(q), q)
        assert e.value.reason == "limits" and e.value.kind is FailureKind.LIMIT
    finally:
        k.limits = lim


def test_solution_is_nearest_to_seed():
    k = arm_kinematics("left")
    target = top_down_pose([0.5, 0.2, 0.1], 0.2)
    seed = k.solve(target).q
    q = k.solve(target, seed + 0.01).q
    assert np.abs(q - seed).max() < 1e-3
