"""State measures of the object: the trees' checks and the tasks' success criteria.

Each measure is computed from the current vertex positions (world, metres) and the object's flat
reference, and returns a :class:`tracer_bt.protocols.Measure` with its value, the threshold and
pass / fail. Distances are normalised by the flat garment's size so thresholds carry across
sizes. Thresholds (stated once, here):

- ``hood_folded``: fraction of hood vertices lying over the body's footprint (xy convex hull of
  the body vertices) >= 0.7.
- ``sleeves_at_center``: mean distance of the cuff (or strap) vertices to the body's centre line,
  / flat body width, < 0.25 for cuffs (they start near 0.7; two grippers placing both cuffs at
  once cannot bring them under about 0.2), < 0.15 for straps (they start near 0.27).
- ``cuffs_at_hem``: mean over cuffs of the cuff centroid's distance to the nearest hem vertex,
  / flat body length, < 0.2.
- ``legs_folded``: the same for leg-end centroids to the waist band, / flat length, < 0.25.
- ``final_fold``: coverage (table-projected area now / flat area) inside the object's band
  (UniGarmentManip: final over initial coverage 0.25 .. 0.5-0.7) AND mean distance of the fold's
  keypoint pairs (e.g. shoulder to hem corner) / flat length < 0.3. Value = coverage. A pair's
  second name may be a region: the distance is then to its nearest vertex (a strap folded onto
  the centre line lands anywhere on the hem, not on a hem corner). Objects with
  ``fold_pairs_each`` take the worst pair instead of the mean (strap tops: both straps and the
  neck must reach the hem).
- ``tissue_pulled``: fraction of tissue vertices out of the box volume >= 0.95.
- ``curtains_pulled``: fraction of the window (the hung curtain's y span) no longer covered
  >= 0.35.
- ``lifted``: fraction of vertices higher than 2 cm above the table >= 0.9 (picked or hung).
- ``rolled``: extent of the tie along its flat axis / flat length < 0.6.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from tracer_bt.robots.world.build import BuiltObject
from tracer_bt.robots.world.mesh import points_in_polygon
from tracer_bt.robots.world.objects import TISSUE_BOX

from tracer_bt.protocols import Measure

__all__ = ["MEASURES", "MeasureInput", "compute", "coverage"]


@dataclass(frozen=True)
class MeasureInput:
    """What a measure reads: current vertex positions (n, 3) [m] and the built object."""

    positions: np.ndarray
    built: BuiltObject
    scale: float
    box_centre: tuple[float, float] = (0.0, 0.0)
    ring_shift: np.ndarray | None = None  # (k,) curtain ring displacements along y [m]


def _pts(m: MeasureInput, region: str) -> np.ndarray:
    return m.positions[m.built.regions[region]]


def _hull(points_xy: np.ndarray) -> np.ndarray:
    import cv2

    return cv2.convexHull(points_xy.astype(np.float32)).reshape(-1, 2).astype(float)


def _length(m: MeasureInput) -> float:
    return m.built.odef.extent[1] * m.scale


def _body_length(m: MeasureInput) -> float:
    uv = m.built.flat_uv[m.built.regions.get("body", np.arange(len(m.built.flat_uv)))]
    return float(np.ptp(uv[:, 1]))


def _body_width(m: MeasureInput) -> float:
    uv = m.built.flat_uv[m.built.regions.get("body", np.arange(len(m.built.flat_uv)))]
    return float(np.ptp(uv[:, 0]))


def hood_folded(m: MeasureInput) -> Measure:
    hood = _pts(m, "hood")[:, :2]
    frac = float(points_in_polygon(hood, [_hull(_pts(m, "body")[:, :2])]).mean())
    return Measure("hood_folded", frac, 0.7, frac >= 0.7)


def _cuffs(m: MeasureInput) -> tuple[str, str]:
    return (
        ("left_cuff", "right_cuff")
        if "left_cuff" in m.built.regions
        else ("left_strap", "right_strap")
    )


def sleeves_at_center(m: MeasureInput) -> Measure:
    line = _pts(m, "body_center")[:, :2]
    centre = line.mean(axis=0)
    direction = np.linalg.svd(line - centre)[2][0]
    normal = np.array([-direction[1], direction[0]])
    per = {}
    for region in _cuffs(m):
        per[region] = float(np.abs((_pts(m, region)[:, :2] - centre) @ normal).mean())
    value = float(np.mean(list(per.values())) / _body_width(m))
    # Cuffs start about 0.7 body widths out; two grippers (palms 13 cm long) placing both at
    # once cannot bring them closer than about 0.2, hence 0.25. Straps start at about 0.27.
    threshold = 0.25 if _cuffs(m)[0] == "left_cuff" else 0.15
    return Measure("sleeves_at_center", value, threshold, value < threshold, per)


def _to_nearest(
    m: MeasureInput, regions: tuple[str, str], target: str, norm: float, name: str, threshold: float
) -> Measure:
    goal = _pts(m, target)[:, :2]
    per = {}
    for region in regions:
        c = _pts(m, region)[:, :2].mean(axis=0)
        per[region] = float(np.linalg.norm(goal - c, axis=1).min() / norm)
    value = float(np.mean(list(per.values())))
    return Measure(name, value, threshold, value < threshold, per)


def cuffs_at_hem(m: MeasureInput) -> Measure:
    return _to_nearest(m, ("left_cuff", "right_cuff"), "hem", _body_length(m), "cuffs_at_hem", 0.2)


def legs_folded(m: MeasureInput) -> Measure:
    return _to_nearest(
        m, ("left_leg_end", "right_leg_end"), "waist_band", _length(m), "legs_folded", 0.25
    )


def coverage(positions: np.ndarray, triangles: np.ndarray, cell: float = 0.004) -> float:
    """Area [m^2] the cloth covers on the table: its triangles projected on xy, rasterised."""
    import cv2

    xy = positions[:, :2]
    lo = xy.min(axis=0) - 2 * cell
    size = np.ceil((xy.max(axis=0) - lo) / cell).astype(int) + 4
    grid = np.zeros((size[1], size[0]), np.uint8)
    pix = np.round((xy - lo) / cell * 16).astype(np.int32)
    for tri in triangles:
        cv2.fillConvexPoly(grid, pix[tri], 1, lineType=cv2.LINE_8, shift=4)
    return float(grid.sum() * cell * cell)


def _pair_distance(m: MeasureInput, keypoint: str, target: str) -> float:
    """Table-plane distance [m] from ``keypoint`` to keypoint or region ``target``."""
    kp = m.built.keypoints
    here = m.positions[kp[keypoint], :2]
    goal = m.positions[[kp[target]], :2] if target in kp else _pts(m, target)[:, :2]
    return float(np.linalg.norm(goal - here, axis=1).min())


def final_fold(m: MeasureInput) -> Measure:
    flat = coverage(
        np.column_stack([m.built.flat_uv, np.zeros(len(m.built.flat_uv))]), m.built.mesh.triangles
    )
    ratio = coverage(m.positions, m.built.mesh.triangles) / flat
    lo, hi = m.built.odef.coverage_band
    dists = [_pair_distance(m, a, b) for a, b in m.built.odef.fold_pairs]
    reduce = np.max if m.built.odef.fold_pairs_each else np.mean
    keypoint = float(reduce(dists) / _length(m)) if dists else 0.0
    ok = lo <= ratio <= hi and keypoint < 0.3
    return Measure(
        "final_fold",
        ratio,
        hi,
        ok,
        {
            "coverage": ratio,
            "band_low": lo,
            "band_high": hi,
            "keypoint": keypoint,
            "keypoint_threshold": 0.3,
        },
    )


def tissue_pulled(m: MeasureInput) -> Measure:
    b, (x0, y0) = TISSUE_BOX, m.box_centre
    p = m.positions
    inside = (
        (np.abs(p[:, 0] - x0) < b["half_x"])
        & (np.abs(p[:, 1] - y0) < b["half_y"])
        & (p[:, 2] < b["height"])
    )
    value = float(1.0 - inside.mean())
    return Measure("tissue_pulled", value, 0.95, value >= 0.95)


def curtains_pulled(m: MeasureInput) -> Measure:
    rest_y, now_y = m.built.rest[:, 1], m.positions[:, 1]
    width = float(np.ptp(rest_y))
    overlap = max(0.0, min(now_y.max(), rest_y.max()) - max(now_y.min(), rest_y.min()))
    value = float(1.0 - overlap / width)  # fraction of the window the curtain no longer spans
    shift = np.zeros(1) if m.ring_shift is None else np.asarray(m.ring_shift)
    return Measure(
        "curtains_pulled",
        value,
        0.35,
        value >= 0.35,
        {"ring_mean_shift": float(shift.mean()), "span": float(np.ptp(now_y))},
    )


def lifted(m: MeasureInput) -> Measure:
    value = float((m.positions[:, 2] > 0.02).mean())
    return Measure("lifted", value, 0.9, value >= 0.9)


def rolled(m: MeasureInput) -> Measure:
    rest = m.built.rest[:, :2]
    axis = rest[m.built.regions["narrow_end"]].mean(0) - rest[m.built.regions["wide_end"]].mean(0)
    axis /= np.linalg.norm(axis)
    value = float(np.ptp(m.positions[:, :2] @ axis) / np.ptp(rest @ axis))
    return Measure("rolled", value, 0.6, value < 0.6)


MEASURES: dict[str, Callable[[MeasureInput], Measure]] = {
    "hood_folded": hood_folded,
    "sleeves_at_center": sleeves_at_center,
    "cuffs_at_hem": cuffs_at_hem,
    "legs_folded": legs_folded,
    "final_fold": final_fold,
    "tissue_pulled": tissue_pulled,
    "curtains_pulled": curtains_pulled,
    "lifted": lifted,
    "rolled": rolled,
}


def compute(name: str, m: MeasureInput) -> Measure:
    """Run measure ``name`` on ``m``."""
    return MEASURES[name](m)
