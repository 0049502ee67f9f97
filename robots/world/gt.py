"""Ground-truth affordance heatmaps and the object mask, as Fine-AGDDO15 builds its GT.

The cloth's triangles are projected into the frame's camera (its intrinsics and
``camera_in_world``) and painted far to near, so each pixel knows the front-most cloth triangle
(self-occlusion: a folded layer hides the one below). A pixel is object only where the frame's
depth agrees with that triangle (within ``DEPTH_TOL``): a gripper or arm in front hides it.
An affordance's GT is then the object mask intersected with the triangles of its regions, turned
into a soft mask by a signed distance (inside positive) through a sigmoid, zero off the object.
"""

from __future__ import annotations

import numpy as np

from tracer_bt.protocols import CameraFrame

__all__ = [
    "DEPTH_TOL",
    "interpolate",
    "project",
    "rasterise",
    "soft_mask",
    "visible_triangles",
]

DEPTH_TOL = 0.015  # [m] frame depth closer than the cloth by more than this = occluded


def project(points_world: np.ndarray, frame: CameraFrame) -> tuple[np.ndarray, np.ndarray]:
    """Pixel coordinates (n, 2) (u right, v down) and depths (n,) [m] of world points (n, 3)."""
    pose = frame.camera_in_world
    p_cam = (np.asarray(points_world) - pose.position) @ pose.rotation  # R^T (p - t), row form
    k = frame.intrinsics
    z = p_cam[:, 2]
    safe = np.where(z > 1e-6, z, 1e-6)
    uv = np.stack([k.fx * p_cam[:, 0] / safe + k.cx, k.fy * p_cam[:, 1] / safe + k.cy], axis=1)
    return uv, z


def rasterise(
    uv: np.ndarray, depth: np.ndarray, triangles: np.ndarray, shape: tuple[int, int]
) -> tuple[np.ndarray, np.ndarray]:
    """Painter's rasterisation: front-most triangle id (H, W) int32 (-1 none) and its depth."""
    import cv2

    tri_depth = depth[triangles].mean(axis=1)
    ids = np.full(shape, -1, dtype=np.int32)
    shift = 4  # sub-pixel precision for cv2's fixed-point drawing
    pts = np.round(uv[triangles] * (1 << shift)).astype(np.int32)
    in_front = depth[triangles].min(axis=1) > 1e-3
    for t in np.argsort(-tri_depth):
        if in_front[t]:
            cv2.fillConvexPoly(ids, pts[t], int(t), lineType=cv2.LINE_8, shift=shift)
    zbuf = np.where(ids >= 0, tri_depth[np.maximum(ids, 0)], 0.0).astype(np.float32)
    return ids, zbuf


def visible_triangles(
    points_world: np.ndarray, triangles: np.ndarray, frame: CameraFrame
) -> np.ndarray:
    """Front-most visible cloth triangle id per pixel (H, W), -1 where no cloth is seen."""
    uv, z = project(points_world, frame)
    h, w = frame.depth.shape[:2]
    ids, zbuf = rasterise(uv, z, triangles, (h, w))
    depth = frame.depth
    occluded = (depth > 0) & (depth < zbuf - DEPTH_TOL)
    ids[occluded] = -1
    return ids


def interpolate(
    ids: np.ndarray, uv: np.ndarray, triangles: np.ndarray, values: np.ndarray
) -> np.ndarray:
    """Per-vertex ``values`` (n,) interpolated over the pixels of their triangles (H, W) float32.

    Barycentric weights of each pixel centre in its front-most triangle ``ids`` (projected
    vertices ``uv`` (n, 2)); pixels without cloth get 0. A region's border then follows the
    0.5 iso-line of its membership instead of the triangles' jagged edges.
    """
    out = np.zeros(ids.shape, np.float32)
    rows, cols = np.nonzero(ids >= 0)
    if rows.size == 0:
        return out
    tri = triangles[ids[rows, cols]]
    a, b, c = uv[tri[:, 0]], uv[tri[:, 1]], uv[tri[:, 2]]
    p = np.stack([cols, rows], axis=1).astype(float)
    v0, v1, v2 = b - a, c - a, p - a
    den = v0[:, 0] * v1[:, 1] - v1[:, 0] * v0[:, 1]
    den = np.where(np.abs(den) < 1e-9, 1e-9, den)
    wb = (v2[:, 0] * v1[:, 1] - v1[:, 0] * v2[:, 1]) / den
    wc = (v0[:, 0] * v2[:, 1] - v2[:, 0] * v0[:, 1]) / den
    wb, wc = np.clip(wb, 0, 1), np.clip(wc, 0, 1)
    wa = np.clip(1 - wb - wc, 0, 1)
    out[rows, cols] = wa * values[tri[:, 0]] + wb * values[tri[:, 1]] + wc * values[tri[:, 2]]
    return out


def soft_mask(region: np.ndarray, mask: np.ndarray, tau_px: float) -> np.ndarray:
    """Sigmoid of the signed distance [px] to ``region``'s border, times ``mask``; float32."""
    import cv2

    if not region.any():
        return np.zeros(region.shape, np.float32)
    r8 = region.astype(np.uint8)
    inside = cv2.distanceTransform(r8, cv2.DIST_L2, 3)
    outside = cv2.distanceTransform(1 - r8, cv2.DIST_L2, 3)
    signed = np.where(region, inside, -outside)
    soft = 1.0 / (1.0 + np.exp(np.clip(-signed / tau_px, -50.0, 50.0)))
    return (soft * mask).astype(np.float32)
