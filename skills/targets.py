"""Execution pixels -> world points -> top-down TCP poses.

The step between perception and motion: read the depth under a pixel (a small median window,
because a single depth pixel on a cloth edge is often background or a hole), deproject it with
the camera intrinsics and the hand-eye calibration into the ``world`` frame
(``tracer_bt.robots.camera.deproject``), and build the top-down TCP pose at a height above that
point
(``tracer_bt.robots.kinematics.top_down_pose``). Heights are metres in the world frame; the table
top is
z = 0 (docs/contracts.md).
"""

from __future__ import annotations

import numpy as np

from tracer_bt.errors import PerceptionError
from tracer_bt.geometry import Pose
from tracer_bt.protocols import CameraFrame

__all__ = ["depth_at", "highest_point", "pixel_to_world", "tcp_pose_above"]


def depth_at(depth: np.ndarray, pixel: tuple[int, int], window_px: int = 2) -> float:
    """Median of the valid (> 0, finite) depths [m] in a (2w+1)^2 window around ``(u, v)``.

    Raises:
        PerceptionError: the pixel is outside the image or the window holds no valid depth.
    """
    h, w = depth.shape
    u, v = int(pixel[0]), int(pixel[1])
    if not (0 <= u < w and 0 <= v < h):
        raise PerceptionError(f"pixel {(u, v)} is outside the {w}x{h} depth image")
    patch = depth[
        max(0, v - window_px) : v + window_px + 1, max(0, u - window_px) : u + window_px + 1
    ]
    valid = patch[np.isfinite(patch) & (patch > 0)]
    if valid.size == 0:
        raise PerceptionError(f"no valid depth within {window_px} px of pixel {(u, v)}")
    return float(np.median(valid))


def pixel_to_world(frame: CameraFrame, pixel: tuple[int, int], window_px: int = 2) -> np.ndarray:
    """World point (3,) [m] seen at image ``pixel`` ``(u, v)`` of an RGB-D frame."""
    from tracer_bt.robots.camera import deproject  # lazy: robots is the simulation/robot stack

    z = depth_at(frame.depth, pixel, window_px)
    return np.asarray(
        deproject(float(pixel[0]), float(pixel[1]), z, frame.intrinsics, frame.camera_in_world),
        dtype=float,
    )


def highest_point(frame: CameraFrame, pixels: np.ndarray) -> np.ndarray:
    """The highest world point (3,) [m] seen at any of ``pixels`` (N, 2) ``(u, v)``.

    A standing sheet (a tissue in its box) is grasped from above at its top edge, not at the
    middle of its visible face.

    Raises:
        PerceptionError: none of the pixels has a valid depth.
    """
    from tracer_bt.robots.camera import deproject_image

    points = deproject_image(frame.depth, frame.intrinsics, frame.camera_in_world)
    us, vs = np.asarray(pixels)[:, 0], np.asarray(pixels)[:, 1]
    candidates = points[vs, us]
    candidates = candidates[np.all(np.isfinite(candidates), axis=1)]
    if len(candidates) == 0:
        raise PerceptionError(f"no valid depth at any of {len(us)} region pixels")
    return candidates[np.argmax(candidates[:, 2])]


def tcp_pose_above(
    point_world: np.ndarray, height_m: float, min_z_m: float = 0.0, yaw_rad: float = 0.0
) -> Pose:
    """Top-down TCP pose (z axis down) ``height_m`` above a world point, never below ``min_z_m``.

    ``yaw_rad`` turns the TCP x axis about world z (the fingers close across it).
    """
    from tracer_bt.robots.kinematics import top_down_pose  # lazy: pinocchio lives behind it

    p = np.asarray(point_world, dtype=float).copy()
    p[2] = max(p[2] + height_m, min_z_m)
    return top_down_pose(p, yaw_rad)
