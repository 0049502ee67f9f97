"""Hand-eye calibration: PnP against known poses, marker detection, the routine in MuJoCo."""

import numpy as np
import pytest
from tracer_bt.robots.calibration.calibrate import (
    calibrate_in_sim,
    detect_marker,
    solve_camera_pose,
)
from tracer_bt.robots.camera import intrinsics_from_fovy, project

from tracer_bt.errors import RobotError
from tracer_bt.geometry import Pose


def test_pnp_recovers_a_known_camera_pose():
    k = intrinsics_from_fovy(42.5, 640, 480)
    truth = Pose(np.array([-0.1, 0.02, 1.1]), np.array([0.1747, -0.6852, 0.6852, -0.1747]))
    rng = np.random.default_rng(0)
    pts = np.column_stack(
        [rng.uniform(0.3, 0.75, 30), rng.uniform(-0.4, 0.4, 30), rng.uniform(0.0, 0.35, 30)]
    )
    uv = project(pts, k, truth) + rng.normal(0, 0.2, (30, 2))  # 0.2 px detection noise
    r = solve_camera_pose(pts, uv, k)
    assert np.linalg.norm(r.camera_in_world.position - truth.position) < 0.003
    assert abs(r.camera_in_world.quaternion @ truth.quaternion) > np.cos(np.radians(0.2) / 2)
    assert r.rms_px < 0.4


def test_too_few_views_is_refused():
    k = intrinsics_from_fovy(42.5, 640, 480)
    with pytest.raises(RobotError, match="at least 6"):
        solve_camera_pose(np.zeros((3, 3)), np.zeros((3, 2)), k)


def test_detects_a_magenta_blob_centroid():
    img = np.full((120, 160, 3), 90, np.uint8)
    yy, xx = np.mgrid[:120, :160]
    img[(xx - 100.0) ** 2 + (yy - 40.0) ** 2 < 36] = (255, 0, 255)
    np.testing.assert_allclose(detect_marker(img), [100, 40], atol=0.3)
    assert detect_marker(np.full((50, 50, 3), 90, np.uint8)) is None


@pytest.mark.slow
def test_calibration_in_the_simulator_matches_ground_truth():
    result, truth = calibrate_in_sim()
    assert len(result.pixels) >= 60
    assert result.rms_px < 1.0
    assert np.linalg.norm(result.camera_in_world.position - truth.position) < 0.005
    angle = 2 * np.degrees(
        np.arccos(min(1.0, abs(result.camera_in_world.quaternion @ truth.quaternion)))
    )
    assert angle < 0.3
