"""What the vision backend sees of a frame: the object's top-down height map, from depth alone.

Texture is what breaks perception on cloth (the paper's point), so the offline backend reads
no colour at all. From the RGB-D frame, its intrinsics and the hand-eye pose:

1. the frame is subsampled to about 160 px wide (the shapes asked about are centimetres);
2. the object mask comes from depth (:func:`tracer_bt.perception.mask.object_mask`: table
   plane by RANSAC with 32 hypotheses, what stands above it, the arms' capsules painted out);
3. the mask's pixels are deprojected to world points; heights are taken above the table
   (the median height of the table pixels around the object);
4. the points are binned on a top-down grid of ``GRID`` x ``GRID`` cells of ``CELL`` metres,
   centred on the object's footprint, world-aligned (x away from the robot, y to its left):
   channel 0 occupancy, 1 the highest point, 2 the lowest point of each cell, heights scaled
   by 1 / ``HEIGHT_SCALE``; channel 3 is the side elevation (rows: height in ``ELEVATION``
   steps, columns: y as in the map), the shape of an object hanging in the air;
5. a few global numbers: footprint area and extents, height percentiles, the fractions of
   points above 2, 5 and 15 cm, the fraction of the footprint with a second layer.

A fold shows as a smaller footprint with a doubled layer; a hood as a protrusion beyond the
collar; a lifted or pulled object as points high above the table.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from tracer_bt.protocols import CameraFrame, CameraIntrinsics

__all__ = ["CELL", "CHANNELS", "GRID", "N_SCALARS", "Features", "features", "subsample"]

# 48 cells of 1.5625 cm: 0.75 m holds the largest object's footprint (a long T-shirt's 0.65 m
# span); the 2.5 cm cells of version 2 blurred a pair of shorts into a towel
GRID = 48
CELL = 0.75 / GRID  # [m]
HEIGHT_SCALE = 0.1  # [m]
LAYER = 0.006  # [m] a second layer stands at least this much above the first
ELEVATION = 0.0125  # [m] per row of the side elevation (48 rows: 0.6 m)
CHANNELS = 4
VERSION = 3  # bump when the features change: cached feature tables are then rebuilt
N_SCALARS = 12
WIDTH = 160  # [px] working width
# The table is most of the view (inlier share > 0.6): 32 hypotheses miss it with p < 1e-3, and
# the plane search is most of a question's time.
RANSAC_ITERATIONS = 32


@dataclasses.dataclass(frozen=True)
class Features:
    """The maps (CHANNELS, GRID, GRID) float32 and the scalars (N_SCALARS,) float32."""

    grid: np.ndarray
    scalars: np.ndarray
    mask_pixels: int


def subsample(frame: CameraFrame, width: int = WIDTH) -> CameraFrame:
    """Every s-th pixel of the depth (and RGB) so the frame is about ``width`` wide."""
    s = max(1, int(round(frame.depth.shape[1] / width)))
    if s == 1:
        return frame
    k = frame.intrinsics
    small = CameraIntrinsics(
        k.fx / s, k.fy / s, k.cx / s, k.cy / s, frame.depth.shape[1] // s, frame.depth.shape[0] // s
    )
    return dataclasses.replace(
        frame,
        rgb=frame.rgb[::s, ::s] if frame.rgb is not None else None,
        depth=np.ascontiguousarray(frame.depth[::s, ::s]),
        intrinsics=small,
        segmentation=None,
    )


def features(frame: CameraFrame, capsules: Sequence = ()) -> Features:
    """The :class:`Features` of one RGB-D frame (depth, intrinsics and camera pose only).

    Raises:
        ValueError: the frame has no depth, or no table is in view.
    """
    from tracer_bt.perception.mask import MaskOptions, object_mask
    from tracer_bt.robots.camera import deproject_image

    if frame.depth is None:
        raise ValueError("the vision backend needs a depth image (the frame has none)")
    small = subsample(frame)
    mask = object_mask(small, capsules, MaskOptions(iterations=RANSAC_ITERATIONS))
    pts = deproject_image(small.depth, small.intrinsics, small.camera_in_world)
    valid = np.isfinite(pts[..., 2])
    obj = pts[mask & valid]
    grid = np.zeros((CHANNELS, GRID, GRID), np.float32)
    scalars = np.zeros(N_SCALARS, np.float32)
    if len(obj) < 5:
        return Features(grid, scalars, int(mask.sum()))
    table = pts[~mask & valid]
    centre = np.median(obj[:, :2], axis=0)
    near = table[np.linalg.norm(table[:, :2] - centre, axis=1) < 0.6]
    ground = float(np.median(near[:, 2])) if len(near) > 20 else 0.0
    h = obj[:, 2] - ground
    lo = (np.percentile(obj[:, :2], 2, axis=0) + np.percentile(obj[:, :2], 98, axis=0)) / 2
    ij = np.floor((obj[:, :2] - lo) / CELL + GRID / 2).astype(int)
    inside = np.all((ij >= 0) & (ij < GRID), axis=1)
    ij, hs = ij[inside], h[inside]
    flat = ij[:, 0] * GRID + ij[:, 1]
    occupancy = np.bincount(flat, minlength=GRID * GRID) > 0
    top = np.full(GRID * GRID, -np.inf)
    np.maximum.at(top, flat, hs)
    bottom = np.full(GRID * GRID, np.inf)
    np.minimum.at(bottom, flat, hs)
    top[~occupancy], bottom[~occupancy] = 0.0, 0.0
    grid[0] = occupancy.reshape(GRID, GRID)
    grid[1] = np.clip(top / HEIGHT_SCALE, 0, 4).reshape(GRID, GRID)
    grid[2] = np.clip(bottom / HEIGHT_SCALE, 0, 4).reshape(GRID, GRID)
    rows = np.clip((hs / ELEVATION).astype(int), 0, GRID - 1)
    grid[3].reshape(-1)[np.unique(rows * GRID + ij[:, 1])] = 1.0
    cells = max(int(occupancy.sum()), 1)
    span = np.percentile(obj[:, :2], 98, axis=0) - np.percentile(obj[:, :2], 2, axis=0)
    base = np.percentile(hs, 10) if len(hs) else 0.0
    scalars[:] = [
        cells * CELL * CELL * 10,  # footprint area [dm^2 / 10]
        span[0] * 2,
        span[1] * 2,
        np.percentile(h, 50) / HEIGHT_SCALE,
        np.percentile(h, 90) / HEIGHT_SCALE,
        np.percentile(h, 99) / HEIGHT_SCALE,
        (h > 0.02).mean(),
        (h > 0.05).mean(),
        (h > 0.15).mean(),
        ((top > base + LAYER) & occupancy).sum() / cells,
        len(obj) / 1000.0,
        np.std(obj[:, 1]) / max(np.std(obj[:, 0]), 1e-3) / 4,
    ]
    return Features(grid, scalars, int(mask.sum()))
