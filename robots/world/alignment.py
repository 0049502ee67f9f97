"""Cloth against a goal configuration: rigid alignment in the table plane, error and silhouette IoU.

The fold measures compare every vertex with the analytic goal of a fold step
(``tracer_bt.robots.world.goals``), as Cloth Funnels does: a 2D Kabsch fit of the cloth onto the
goal in the table plane (a fold is judged wherever the cloth lies on the table and however it is
turned), refitted on the inliers within ``0.3 sqrt(A)``; the error is the mean 3D vertex
distance after the fit, divided by ``sqrt(A)`` (A: flat area), the smaller of the errors against
the goal and against its mirror image (the same fold with the garment's left and right
swapped, as a symmetric garment allows). The
silhouette IoU compares the table-projected areas of the aligned cloth and of the goal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Alignment", "align", "kabsch_2d", "mesh_area", "silhouette", "silhouette_iou"]

INLIER_FRACTION = 0.3  # inliers lie within this fraction of sqrt(flat area) of the goal
REFITS = 5


def kabsch_2d(src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation R (2, 2), det +1, and translation t (2,) minimising sum |R src_i + t - dst_i|^2."""
    cs, cd = src.mean(axis=0), dst.mean(axis=0)
    h = (src - cs).T @ (dst - cd)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    r = vt.T @ np.diag([1.0, d]) @ u.T
    return r, cd - r @ cs


@dataclass(frozen=True)
class Alignment:
    """The cloth fitted onto a goal: aligned positions (n, 3), the error, which goal fitted best."""

    aligned: np.ndarray
    goal: np.ndarray
    error: float  # mean vertex distance / sqrt(flat area)
    mirrored: bool
    inliers: float  # fraction of the vertices within the inlier radius
    scale: float  # sqrt(flat area) [m]

    def region_error(self, vertices: np.ndarray) -> float:
        """Mean distance of ``vertices`` (indices) to the goal / sqrt(flat area)."""
        dist = np.linalg.norm(self.aligned[vertices] - self.goal[vertices], axis=1)
        return float(dist.mean() / self.scale)


def _fit(current: np.ndarray, goal: np.ndarray, fit: np.ndarray, radius: float) -> np.ndarray:
    """Current positions (n, 3) rigidly moved in xy onto ``goal``, refitted on inliers."""
    keep = fit.copy()
    for _ in range(REFITS):
        r, t = kabsch_2d(current[keep, :2], goal[keep, :2])
        xy = current[:, :2] @ r.T + t
        near = fit & (np.linalg.norm(xy - goal[:, :2], axis=1) < radius)
        if near.sum() < 3 or np.array_equal(near, keep):
            break
        keep = near
    return np.column_stack([xy, current[:, 2]])


def align(
    current: np.ndarray, goal: np.ndarray, area: float, mirror: np.ndarray | None = None
) -> Alignment:
    """Fit ``current`` (n, 3) onto ``goal`` (n, 3) and onto its ``mirror``; keep the better fit.

    Args:
        current: vertex positions now [m].
        goal: goal positions of the same vertices [m].
        area: flat area of the cloth [m^2]; distances are divided by its square root.
        mirror: the goal mirrored across the garment's own symmetry axis (its left and right
            swapped), or ``None`` to fit the goal alone. The better fit is chosen by the error
            over every vertex: a mirror composed with a fold's reflection is a rigid motion, so
            judged on the folded region alone an unfolded cloth would fit a mirrored goal.

    Returns:
        The better of the fits; ``error`` is over every vertex.
    """
    n = len(current)
    scale = float(np.sqrt(area))
    best = None
    targets = [(False, goal)] + ([] if mirror is None else [(True, mirror)])
    for mirrored, target in targets:
        moved = _fit(current, target, np.ones(n, bool), INLIER_FRACTION * scale)
        dist = np.linalg.norm(moved - target, axis=1)
        error = float(dist.mean() / scale)
        if best is None or error < best.error:
            inliers = float((dist < INLIER_FRACTION * scale).mean())
            best = Alignment(moved, target, error, mirrored, inliers, scale)
    assert best is not None
    return best


def mesh_area(points_2d: np.ndarray, triangles: np.ndarray) -> float:
    """Total area [m^2] of a flat triangle mesh."""
    a, b, c = (points_2d[triangles[:, k]] for k in range(3))
    cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    return float(0.5 * np.abs(cross).sum())


def silhouette(
    xy: np.ndarray, triangles: np.ndarray, lo: np.ndarray, shape: tuple[int, int], cell: float
) -> np.ndarray:
    """Top-down silhouette (H, W) bool of a mesh's triangles, grid ``cell`` [m] from ``lo``."""
    import cv2

    grid = np.zeros(shape, np.uint8)
    pix = np.round((xy - lo) / cell * 16).astype(np.int32)
    for tri in triangles:
        cv2.fillConvexPoly(grid, pix[tri], 1, lineType=cv2.LINE_8, shift=4)
    return grid.astype(bool)


def silhouette_iou(
    a: np.ndarray, b: np.ndarray, triangles: np.ndarray, cell: float = 0.004
) -> float:
    """IoU of the top-down silhouettes of two configurations (n, 2+) of the same mesh."""
    both = np.vstack([a[:, :2], b[:, :2]])
    lo = both.min(axis=0) - 2 * cell
    size = np.ceil((both.max(axis=0) - lo) / cell).astype(int) + 4
    shape = (int(size[1]), int(size[0]))
    sa = silhouette(a[:, :2], triangles, lo, shape, cell)
    sb = silhouette(b[:, :2], triangles, lo, shape, cell)
    union = np.logical_or(sa, sb).sum()
    return float(np.logical_and(sa, sb).sum() / union) if union else 0.0
