"""Hand-eye calibration of the fixed camera (eye-to-hand) from a marker the grippers carry.

The robot moves a small coloured ball, fixed 25 mm beyond each TCP, through a spread of poses
in front of the camera. In each image the ball is found by colour (HSV threshold, largest
blob, centroid); its world position comes from the arm's forward kinematics. With N >= 6 such
3D-2D pairs, ``cv2.solvePnP`` (SQPnP, then Levenberg-Marquardt refinement) gives the world's
pose in the camera, whose inverse is ``camera_in_world``. For a point marker this replaces the
rotation part of AX = XB (a point has no orientation) and needs no calibration board.

In the simulator the marker is added to a fresh cell spec (the shipped cell stays clean); on a
real cell the same routine runs with a ball on the gripper and the RealSense images.
Run: ``python -m tracer_bt.robots.calibration [--out robots/calibration/hand_eye.yaml]``.
"""

from __future__ import annotations

import argparse
import itertools
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tracer_bt.robots.camera import HAND_EYE_YAML, project, save_hand_eye
from tracer_bt.robots.kinematics import arm_kinematics, top_down_pose
from tracer_bt.robots.models import ARMS, cell_spec, gripper_body

from tracer_bt.errors import RobotError
from tracer_bt.geometry import Pose, matrix_to_quat
from tracer_bt.protocols import CameraIntrinsics

__all__ = ["CalibrationResult", "calibrate_in_sim", "detect_marker", "solve_camera_pose"]

MARKER_OFFSET_M = np.array([0.0, 0.0, 0.025])  # in the TCP frame: 25 mm beyond the fingertips
MARKER_RADIUS_M = 0.012
MARKER_RGBA = (1.0, 0.0, 1.0, 1.0)  # magenta: absent from the rest of the cell


@dataclass(frozen=True)
class CalibrationResult:
    """The estimate, its reprojection error [px] and the 3D-2D pairs it came from."""

    camera_in_world: Pose
    rms_px: float
    max_px: float
    points_world: np.ndarray  # (N, 3)
    pixels: np.ndarray  # (N, 2)


def detect_marker(rgb: np.ndarray, min_area_px: int = 12) -> np.ndarray | None:
    """Centroid (u, v) [px] of the largest magenta blob, or None when none is seen."""
    import cv2

    hsv = cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2HSV)
    mask = cv2.inRange(hsv, (140, 120, 60), (160, 255, 255))
    n, _, stats, centroids = cv2.connectedComponentsWithStats(mask)
    if n < 2:
        return None
    best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    if stats[best, cv2.CC_STAT_AREA] < min_area_px:
        return None
    return centroids[best].astype(float)


def solve_camera_pose(
    points_world: np.ndarray, pixels: np.ndarray, intrinsics: CameraIntrinsics
) -> CalibrationResult:
    """Camera optical frame in world from >= 6 world points and their pixels.

    Raises:
        RobotError: fewer than 6 pairs, or PnP failed.
    """
    import cv2

    pts = np.asarray(points_world, dtype=np.float64).reshape(-1, 3)
    uv = np.asarray(pixels, dtype=np.float64).reshape(-1, 2)
    if len(pts) < 6:
        raise RobotError(f"hand-eye calibration needs at least 6 marker views, got {len(pts)}")
    k = intrinsics.as_matrix()
    ok, rvec, tvec = cv2.solvePnP(pts, uv, k, None, flags=cv2.SOLVEPNP_SQPNP)
    if not ok:
        raise RobotError(
            "solvePnP failed on the marker views (are they all coplanar or collinear?)"
        )
    rvec, tvec = cv2.solvePnPRefineLM(pts, uv, k, None, rvec, tvec)
    rot_cw, _ = cv2.Rodrigues(rvec)  # world -> camera
    rot_wc = rot_cw.T
    pose = Pose(-rot_wc @ tvec.reshape(3), matrix_to_quat(rot_wc))
    err = np.linalg.norm(project(pts, intrinsics, pose) - uv, axis=1)
    return CalibrationResult(pose, float(np.sqrt(np.mean(err**2))), float(err.max()), pts, uv)


def _views() -> list[tuple[str, np.ndarray, float]]:
    """(arm, TCP position, yaw) spread over the workspace at three heights, both arms."""
    views = []
    for arm in ARMS:
        side = 1.0 if arm == "left" else -1.0
        for x, y, z in itertools.product(
            (0.3, 0.45, 0.6, 0.75), (0.05, 0.2, 0.38), (0.06, 0.2, 0.34)
        ):
            views.append((arm, np.array([x, side * y, z]), 0.0))
    return views


def calibrate_in_sim(camera_size: tuple[int, int] = (640, 480)) -> tuple[CalibrationResult, Pose]:
    """Run the routine in MuJoCo; returns the estimate and the simulator's ground truth."""
    from tracer_bt.robots.mujoco.camera import camera_in_world
    from tracer_bt.robots.mujoco.robot import MujocoRobot

    spec = cell_spec()
    for arm in ARMS:
        spec.body(gripper_body(arm)).add_geom(
            name=f"{arm}_calibration_marker",
            type=_mj().mjtGeom.mjGEOM_SPHERE,
            size=[MARKER_RADIUS_M, 0, 0],
            pos=MARKER_OFFSET_M.tolist(),
            rgba=list(MARKER_RGBA),
            contype=0,
            conaffinity=0,
        )
    robot = MujocoRobot(spec.compile(), hand_eye=None, camera_size=camera_size)
    points, pixels = [], []
    try:
        for arm, p, yaw in _views():
            other = "right" if arm == "left" else "left"
            park = top_down_pose([0.25, (0.5 if other == "left" else -0.5), 0.45], 0.0)
            h = robot.move_poses({arm: top_down_pose(p, yaw), other: park})
            while not h.done:
                robot.spin(0.05)
            if h.error:
                raise RobotError(f"calibration pose {p.tolist()} for {arm}: {h.error}")
            frame = robot.camera()
            uv = detect_marker(frame.rgb)
            if uv is None:
                continue
            tcp = arm_kinematics(arm).fk(robot.state().arms[arm].q)
            points.append(tcp.rotation @ MARKER_OFFSET_M + tcp.position)
            pixels.append(uv)
        result = solve_camera_pose(np.array(points), np.array(pixels), frame.intrinsics)
        truth = camera_in_world(robot.model, robot.data)
    finally:
        robot.close()
    return result, truth


def _mj():
    import mujoco

    return mujoco


def main(argv: list[str] | None = None) -> int:
    """CLI: calibrate in the simulator and write the hand-eye YAML."""
    parser = argparse.ArgumentParser(
        prog="python -m tracer_bt.robots.calibration", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--out", type=Path, default=HAND_EYE_YAML, help="hand-eye YAML to write")
    args = parser.parse_args(argv)
    result, truth = calibrate_in_sim()
    pos_err = float(np.linalg.norm(result.camera_in_world.position - truth.position))
    dot = abs(float(result.camera_in_world.quaternion @ truth.quaternion))
    rot_err = float(np.degrees(2 * np.arccos(min(1.0, dot))))
    save_hand_eye(
        result.camera_in_world,
        args.out,
        method="PnP (SQPnP + LM) of a gripper-borne marker, simulator",
        views=len(result.pixels),
        reprojection_rms_px=round(result.rms_px, 4),
        reprojection_max_px=round(result.max_px, 4),
        error_vs_ground_truth_mm=round(pos_err * 1000, 3),
        error_vs_ground_truth_deg=round(rot_err, 4),
    )
    sys.stdout.write(
        f"hand-eye: {len(result.pixels)} views, reprojection RMS {result.rms_px:.3f} px; "
        f"vs ground truth {pos_err * 1000:.2f} mm, {rot_err:.3f} deg -> {args.out}\n"
    )
    return 0
