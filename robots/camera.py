"""Pinhole camera maths and the hand-eye file: intrinsics, (de)projection, camera pose YAML.

Pixel convention (OpenCV): pixel (u, v) has its centre at integer coordinates, u to the right,
v down; the optical frame has x right, y down, z forward; depth is the z coordinate [m] in that
frame (what MuJoCo's depth buffer and a RealSense aligned depth image hold).
The camera's pose in the world is read from ``robots/calibration/hand_eye.yaml``
(``camera_in_world``: position [m] and quaternion wxyz of the optical frame), which the
calibration routine (robots.calibration.calibrate) writes.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import yaml

from tracer_bt.errors import RobotError
from tracer_bt.geometry import Pose
from tracer_bt.protocols import CameraIntrinsics

__all__ = [
    "HAND_EYE_YAML",
    "deproject",
    "deproject_image",
    "intrinsics_from_fovy",
    "load_hand_eye",
    "project",
    "save_hand_eye",
]

HAND_EYE_YAML: Path = Path(__file__).with_name("calibration") / "hand_eye.yaml"


def intrinsics_from_fovy(fovy_deg: float, width: int, height: int) -> CameraIntrinsics:
    """Square-pixel intrinsics of an image whose vertical field of view is ``fovy_deg``.

    MuJoCo's principal point is the image centre in continuous coordinates, i.e.
    ((W - 1) / 2, (H - 1) / 2) with OpenCV's integer pixel centres.
    """
    f = 0.5 * height / math.tan(math.radians(fovy_deg) / 2)
    return CameraIntrinsics(f, f, (width - 1) / 2, (height - 1) / 2, width, height)


def deproject(
    u: float, v: float, depth: float, intrinsics: CameraIntrinsics, camera_in_world: Pose
) -> np.ndarray:
    """World point (3,) [m] seen at pixel (u, v) with ``depth`` [m] along the optical axis.

    Raises:
        RobotError: when the depth is not a positive finite number (0 means no reading).
    """
    if not (np.isfinite(depth) and depth > 0):
        raise RobotError(f"no valid depth at pixel ({u:.1f}, {v:.1f}): {depth}")
    k = intrinsics
    p_cam = np.array([(u - k.cx) / k.fx * depth, (v - k.cy) / k.fy * depth, depth])
    return camera_in_world.rotation @ p_cam + camera_in_world.position


def deproject_image(
    depth: np.ndarray, intrinsics: CameraIntrinsics, camera_in_world: Pose
) -> np.ndarray:
    """World points (H, W, 3) [m] of a whole depth image (NaN where depth is 0)."""
    h, w = depth.shape
    k = intrinsics
    u, v = np.meshgrid(np.arange(w), np.arange(h))
    z = np.where(depth > 0, depth, np.nan)
    p_cam = np.stack([(u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z], axis=-1)
    return p_cam @ camera_in_world.rotation.T + camera_in_world.position


def project(
    points_in_world: np.ndarray, intrinsics: CameraIntrinsics, camera_in_world: Pose
) -> np.ndarray:
    """Pixels (N, 2) (u, v) of world points (N, 3); the inverse of ``deproject``."""
    p = np.atleast_2d(points_in_world)
    p_cam = (p - camera_in_world.position) @ camera_in_world.rotation
    k = intrinsics
    return np.stack(
        [k.fx * p_cam[:, 0] / p_cam[:, 2] + k.cx, k.fy * p_cam[:, 1] / p_cam[:, 2] + k.cy], 1
    )


def load_hand_eye(path: Path | str = HAND_EYE_YAML) -> Pose:
    """The camera optical frame in the world, from a hand-eye YAML file."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
        c = data["camera_in_world"]
        return Pose(np.array(c["position"], dtype=float), np.array(c["quaternion"], dtype=float))
    except FileNotFoundError as e:
        raise RobotError(
            f"hand-eye file {path} not found; run `python -m tracer_bt.robots.calibration`"
        ) from e
    except (KeyError, TypeError, ValueError) as e:
        raise RobotError(
            f"{path}: expected camera_in_world: "
            f"{{position: [x, y, z], quaternion: [w, x, y, z]}} ({e})"
        ) from e


def save_hand_eye(camera_in_world: Pose, path: Path | str = HAND_EYE_YAML, **info: object) -> Path:
    """Write the camera pose (and free-form ``info``, e.g. residuals) to a hand-eye YAML."""
    path = Path(path)
    data = {
        "camera_in_world": {
            "frame": "OpenCV optical frame (x right, y down, z forward) in world",
            "position": [round(float(x), 6) for x in camera_in_world.position],
            "quaternion": [round(float(x), 8) for x in camera_in_world.quaternion],
        },
        **({"calibration": info} if info else {}),
    }
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path
