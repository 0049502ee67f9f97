"""The object mask from RGB-D, as a real robot finds it: no simulator segmentation.

The mask-guided stream of the affordance model multiplies the image by this mask, so it must
come from what a robot has: the depth image, the camera's intrinsics and hand-eye pose, and its
own joint state. The steps:

1. deproject the depth into world points (``robots.camera.deproject_image``);
2. fit the table plane by RANSAC on a subsample, refined by least squares on its inliers (the
   table is most of the view; a plane tilted more than ~35 deg from world z is refused);
3. keep the points standing ``min_height`` .. ``max_height`` above it, inside the image region
   the table covers (the filled hull of its inliers) and over its world x-y extent (the arms'
   bases stand beside the table but project onto its image);
4. remove the arms and grippers: their capsules (``robots.collision``: link capsules placed by
   forward kinematics from the joints) are projected into the image and painted out, with a
   margin;
5. clean: a morphological opening, then the components at least ``keep_fraction`` of the
   largest one, holes closed.

In simulation the result is scored against MuJoCo's segmentation of the cloth (IoU, see
docs/perception.md); that segmentation is never an input.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from tracer_bt.protocols import CameraFrame

__all__ = ["MaskOptions", "arm_capsules_world", "fit_plane", "mask_iou", "object_mask"]

Capsule = tuple[np.ndarray, np.ndarray, float]  # world p0, p1 [m], radius [m]
Capsules = Sequence[Capsule]


@dataclass(frozen=True)
class MaskOptions:
    """Thresholds of :func:`object_mask` (defaults measured on the cell's renders).

    Attributes:
        min_height: [m] above the plane to count as object (table depth noise is ~0.5 mm;
            flat cloth lies ~6 mm above the table top).
        max_height: [m] above the plane beyond which a point is not the object on the table.
        plane_tol: [m] RANSAC inlier distance.
        iterations: RANSAC hypotheses.
        arm_margin_px: extra radius [px at 640 wide] painted around each projected capsule.
        keep_fraction: components smaller than this fraction of the largest are dropped.
    """

    min_height: float = 0.0025
    max_height: float = 0.45
    plane_tol: float = 0.002
    iterations: int = 64
    arm_margin_px: float = 4.0
    keep_fraction: float = 0.15


def fit_plane(
    points: np.ndarray, tol: float, iterations: int, rng: np.random.Generator
) -> tuple[np.ndarray, float, np.ndarray]:
    """Plane (unit normal n with n_z > 0, offset d: n.p + d = 0) and the inlier mask of points.

    RANSAC over ``iterations`` 3-point hypotheses (near-vertical planes skipped), then a least
    squares refit (smallest singular vector) on the inliers of the best.

    Raises:
        ValueError: fewer than 3 points, or no plane within ~35 deg of horizontal.
    """
    pts = np.asarray(points, float)
    if len(pts) < 3:
        raise ValueError(f"a plane needs at least 3 points with depth, got {len(pts)}")
    tri = pts[rng.integers(len(pts), size=(iterations, 3))]  # all hypotheses at once
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norms = np.linalg.norm(normals, axis=1)
    ok = norms > 1e-9
    normals[ok] /= norms[ok, None]
    ok &= np.abs(normals[:, 2]) >= 0.82  # a table: within ~35 deg of horizontal
    if not ok.any():
        raise ValueError("no near-horizontal plane found in the depth image (is a table in view?)")
    normals, origins = normals[ok], tri[ok, 0]
    offsets = -np.einsum("ij,ij->i", normals, origins)
    counts = (np.abs(pts @ normals.T + offsets) < tol).sum(axis=0)
    k = int(np.argmax(counts))
    best = (normals[k], float(offsets[k]))
    n, d = best
    inliers = np.abs(pts @ n + d) < tol
    centre = pts[inliers].mean(axis=0)
    _, _, vt = np.linalg.svd(pts[inliers] - centre, full_matrices=False)
    n = vt[-1] * np.sign(vt[-1][2] or 1.0)
    d = -float(n @ centre)
    return n, d, np.abs(pts @ n + d) < tol


def arm_capsules_world(joints: Mapping[str, np.ndarray]) -> list[Capsule]:
    """World capsules (p0, p1, radius) of each arm's links and gripper at ``joints`` (arm -> q)."""
    from tracer_bt.robots.collision import arm_capsules

    checker = _checker()
    out = []
    for arm, q in joints.items():
        p0, p1 = checker.capsules_in_world(arm, np.asarray(q, float))
        for a, b, cap in zip(p0, p1, arm_capsules(arm)):
            out.append((a, b, float(cap.radius)))
    return out


_CHECKER = None


def _checker():
    global _CHECKER
    if _CHECKER is None:
        from tracer_bt.robots.collision import CollisionChecker

        _CHECKER = CollisionChecker()
    return _CHECKER


def _paint_capsules(
    shape: tuple[int, int], frame: CameraFrame, capsules: Capsules, margin_px: float
) -> np.ndarray:
    """Mask (H, W) uint8 of the capsules projected into ``frame`` (each sampled along its axis)."""
    import cv2
    from tracer_bt.robots.world.gt import project

    out = np.zeros(shape, np.uint8)
    k = frame.intrinsics
    if not len(capsules):
        return out
    # every capsule's 8 axis points projected in one call
    axes = np.concatenate([np.linspace(p0, p1, 8) for p0, p1, _ in capsules])
    uv_all, z_all = project(axes, frame)
    for c, (_, _, radius) in enumerate(capsules):
        uv, z = uv_all[8 * c : 8 * c + 8], z_all[8 * c : 8 * c + 8]
        for (u, v), depth in zip(uv, z):
            if depth <= 0.05:
                continue
            r = int(np.ceil(k.fx * radius / depth + margin_px))
            if -r <= u < shape[1] + r and -r <= v < shape[0] + r:
                cv2.circle(out, (int(round(u)), int(round(v))), r, 1, -1)
        for a, b, za, zb in zip(uv[:-1], uv[1:], z[:-1], z[1:]):
            if min(za, zb) > 0.05:
                r = int(np.ceil(k.fx * radius / max(za, zb) + margin_px))
                pa, pb = tuple(int(x) for x in np.round(a)), tuple(int(x) for x in np.round(b))
                if max(abs(x) for x in (*pa, *pb)) < 10_000:
                    cv2.line(out, pa, pb, 1, 2 * r)
    return out


def object_mask(
    frame: CameraFrame,
    capsules: Capsules = (),
    options: MaskOptions | None = None,
    *,
    seed: int = 0,
) -> np.ndarray:
    """Object mask (H, W) bool of ``frame`` from its depth, minus the projected arm ``capsules``.

    Args:
        frame: an RGB-D frame with intrinsics and the hand-eye ``camera_in_world``.
        capsules: world capsules (p0, p1, radius) of whatever the robot knows is its own
            (:func:`arm_capsules_world` from the joint state).
        options: thresholds.
        seed: RANSAC's generator seed (the result is deterministic per frame).

    Raises:
        ValueError: the frame has no depth, or no table plane is in view.
    """
    import cv2
    from tracer_bt.robots.camera import deproject_image

    options = options or MaskOptions()
    if frame.depth is None:
        raise ValueError("object_mask needs a depth image (the frame has none)")
    h, w = frame.depth.shape
    pts = deproject_image(frame.depth, frame.intrinsics, frame.camera_in_world)
    valid = np.isfinite(pts[..., 2])
    rng = np.random.default_rng(seed)
    flat = pts[valid]
    sample = flat[rng.choice(len(flat), min(len(flat), 4000), replace=False)] if len(flat) else flat
    n, d, _ = fit_plane(sample, options.plane_tol, options.iterations, rng)
    height = np.where(valid, pts @ n + d, np.nan)
    table = (np.abs(np.nan_to_num(height, nan=1.0)) < options.plane_tol).astype(np.uint8)
    region = np.zeros((h, w), np.uint8)
    if table.any():
        # the hull of the table's outer contours is the hull of all its pixels, at a tenth of
        # the points
        contours, _ = cv2.findContours(table, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        hull = cv2.convexHull(np.concatenate(contours))
        cv2.fillConvexPoly(region, hull, 1)
        # over the table in the world too: the arms' bases beside it project onto its image
        lo, hi = np.percentile(pts[table > 0][:, :2], [0.5, 99.5], axis=0)
        xy = np.nan_to_num(pts[..., :2], nan=1e9)
        region &= np.all((xy >= lo) & (xy <= hi), axis=-1).astype(np.uint8)
    with np.errstate(invalid="ignore"):
        above = (height > options.min_height) & (height < options.max_height)
    mask = (above & (region > 0)).astype(np.uint8)
    if len(capsules):
        scale = w / 640.0
        mask[_paint_capsules((h, w), frame, capsules, options.arm_margin_px * scale) > 0] = 0
    kernel = np.ones((3, 3), np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, kernel)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if count <= 1:
        return np.zeros((h, w), bool)
    areas = stats[1:, cv2.CC_STAT_AREA]
    keep = np.flatnonzero(areas >= options.keep_fraction * areas.max()) + 1
    mask = np.isin(labels, keep).astype(np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, kernel)
    return mask > 0


def mask_iou(a: np.ndarray, b: np.ndarray) -> float:
    """Intersection over union of two boolean masks (1.0 when both are empty)."""
    a, b = np.asarray(a, bool), np.asarray(b, bool)
    union = (a | b).sum()
    return float((a & b).sum() / union) if union else 1.0
