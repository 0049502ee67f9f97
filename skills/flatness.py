"""How flat the cloth lies, read from one RGB-D frame, and the move that unfolds its worst flap.

Cloth lying flat on the table is one layer thick: every visible point of it is within a layer of
the table top. A corner folded over, or a hem turned back, lies on the cloth below it: two layers
up. So the depth image alone says where the cloth is not flat, without a model of the garment:

- **cloth**: deprojected points over the table area, higher than ``cloth_z`` above the table
  top and lower than ``max_z`` (the arms at home and the grippers are higher);
- **raised**: cloth points more than half a ``layer`` above the cloth's 20th-percentile height
  (the top of the garment lying flat: 6 mm in the simulator for one sheet, 12 mm for a front
  and back layer; a flap lies a layer higher; in a heap, where the median is up in the heap,
  the lowest fifth is still the cloth lying on the table);
- **flatness**: the table-plane area of the visible cloth and the fraction of it that is raised
  (both from the points binned on a ``cell`` grid, so near and far pixels weigh alike).

The unfold move (:func:`unfold_move`) takes the biggest raised patch as a flap folded over along
a straight crease. The crease is where the flap meets the table: the patch's pixels within 8 mm
of bare table (the fold's rounded edge, a layer lower than the flap, lies between them). A flap as
wide as the cloth under it (a cuff folded back along its sleeve) meets the table along its sides
too, so each straight run of those pixels is a candidate and the crease is the long one whose
normal points outward, from the cloth's centre past the flap (a corner or cuff is turned in;
laid back, it goes out): its normal points away from the flap. The flap's tip is its
point farthest inside the crease; grasped a little inside the tip and carried to its mirror
image across the crease, the flap is laid back where it came from (the reflection that folded
it, undone). The line is moved onto the flap's outermost point (a flap lies against its crease).
A patch with no crease in view (a bump in the middle) is pulled outward, away from the cloth's
centre, by twice its own width.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tracer_bt.protocols import CameraFrame

__all__ = ["ClothView", "Flatness", "UnfoldMove", "cloth_view", "unfold_move"]


@dataclass(frozen=True)
class Flatness:
    """The visible cloth's table-plane area [m^2] and the fraction of it that is raised."""

    area_m2: float
    raised_fraction: float

    def to_dict(self) -> dict[str, float]:
        return {
            "area_m2": round(self.area_m2, 5),
            "raised_fraction": round(self.raised_fraction, 4),
        }


@dataclass(frozen=True)
class ClothView:
    """World points (H, W, 3) [m] of a frame, its cloth and raised masks (H, W), the flatness."""

    points: np.ndarray
    cloth: np.ndarray
    raised: np.ndarray
    flatness: Flatness


@dataclass(frozen=True)
class UnfoldMove:
    """Grasp a flap at ``grasp`` (3,) [m], lay it at ``place`` (3,) [m] (world frame).

    ``crease`` is a point on the crease line and ``normal`` its unit normal in the table plane,
    pointing away from the flap (``None`` for a patch pulled outward without a crease).
    """

    grasp: np.ndarray
    place: np.ndarray
    grasp_px: tuple[int, int]
    flap_px: int
    crease: np.ndarray | None
    normal: np.ndarray

    def to_dict(self) -> dict[str, object]:
        def r(a: np.ndarray | None) -> list[float] | None:
            return None if a is None else [round(float(x), 4) for x in a]

        return {
            "grasp": r(self.grasp),
            "place": r(self.place),
            "grasp_px": list(self.grasp_px),
            "flap_px": self.flap_px,
            "crease": r(self.crease),
            "normal": r(self.normal),
            "carry_m": round(float(np.linalg.norm((self.place - self.grasp)[:2])), 4),
        }


def _area_cells(xy: np.ndarray, cell: float) -> set[tuple[int, int]]:
    return set(map(tuple, np.floor(xy / cell).astype(np.int64).tolist()))


def cloth_view(
    frame: CameraFrame,
    *,
    table_z: float = 0.0,
    cloth_z: float = 0.003,
    layer: float = 0.006,
    max_z: float = 0.05,
    table_x: tuple[float, float] = (0.15, 0.85),
    table_y: tuple[float, float] = (-0.55, 0.55),
    cell: float = 0.004,
) -> ClothView:
    """The cloth in ``frame`` and how flat it lies (module doc); heights above ``table_z`` [m].

    ``layer`` [m]: the cloth's thickness; ``cell`` [m]: the grid the areas are counted on.
    """
    from tracer_bt.robots.camera import deproject_image  # lazy: the robot stack

    if frame.depth is None:
        raise ValueError("cloth_view needs a frame with depth")
    points = deproject_image(frame.depth, frame.intrinsics, frame.camera_in_world)
    x, y, z = (np.nan_to_num(points[..., k], nan=-1e3) for k in range(3))
    z = z - table_z
    inside = (x > table_x[0]) & (x < table_x[1]) & (y > table_y[0]) & (y < table_y[1])
    cloth = inside & (z > cloth_z) & (z < max_z)
    base = float(np.percentile(z[cloth], 20)) if cloth.any() else 0.0
    raised = cloth & (z > base + 0.5 * layer)
    cloth_cells = _area_cells(points[cloth][:, :2], cell)
    raised_cells = _area_cells(points[raised][:, :2], cell)
    area = len(cloth_cells) * cell * cell
    fraction = len(raised_cells) / len(cloth_cells) if cloth_cells else 0.0
    return ClothView(points, cloth, raised, Flatness(area, fraction))


def _largest_patch(mask: np.ndarray, min_px: int) -> np.ndarray | None:
    import cv2

    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), 8)
    if count <= 1:
        return None
    best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    if stats[best, cv2.CC_STAT_AREA] < min_px:
        return None
    return labels == best


def _crease_line(
    edge: np.ndarray, centre: np.ndarray, outward: np.ndarray, band: float = 0.008
) -> tuple[np.ndarray, np.ndarray]:
    """Unit normal (2,) pointing away from the flap and a point (2,) of the crease line.

    The flap's points next to bare table lie on several straight sides: the crease, and, for a
    flap as wide as the cloth it lies on (a cuff folded back along its sleeve, a hem strip), the
    cloth's own sides too. Each direction's best line (the most points within ``band``) is a
    candidate; the crease is the candidate of most points times how far its normal points
    outward (``outward``: from the cloth's centre to the flap's): a flap is a corner, cuff or hem
    turned in towards the middle, so laid back it goes outward, never along its sleeve. The
    chosen line is refitted on the points within 1 cm of it.
    """
    best, point, normal = -1.0, edge.mean(axis=0), np.array([1.0, 0.0])
    for angle in np.deg2rad(np.arange(0.0, 180.0, 2.0)):
        n = np.array([np.cos(angle), np.sin(angle)])
        s = np.sort(edge @ n)
        count = np.searchsorted(s, s + band, side="right") - np.arange(len(s))
        start = int(np.argmax(count))
        offset = float(np.median(s[start : start + count[start]]))
        if (centre @ n) > offset:  # the normal points away from the flap
            n, offset = -n, -offset
        score = count[start] * max(float(n @ outward), 0.05)
        if score > best:
            best, normal = score, n
            point = edge[np.abs(edge @ n - offset) < band].mean(axis=0)
    keep = np.abs((edge - point) @ normal) < 0.01
    for _ in range(3):
        if keep.sum() < 3:
            break
        point = edge[keep].mean(axis=0)
        _, _, vt = np.linalg.svd(edge[keep] - point, full_matrices=False)
        fitted = np.array([-vt[0, 1], vt[0, 0]])
        normal = fitted if fitted @ normal > 0 else -fitted
        near = np.abs((edge - point) @ normal) < 0.01
        if np.array_equal(near, keep):
            break
        keep = near
    return normal, point


def unfold_move(
    view: ClothView,
    *,
    min_px: int = 40,
    crease_px: int = 15,
    inset: float = 0.004,
    overshoot: float = 0.01,
    outline: float = 0.008,
) -> UnfoldMove | None:
    """The move that lays the biggest raised patch back flat, or ``None`` when none is seen.

    Args:
        view: the frame's cloth (:func:`cloth_view`).
        min_px: smaller raised patches are noise (a crease's ridge), not a flap.
        crease_px: the fewest flap pixels next to bare table that make a crease line.
        inset: the grasp lies this far [m] inside the flap's tip, towards the crease (the
            tip's outline is a vertex radius beyond its last cloth point).
        overshoot: the place lies this far [m] beyond the tip's mirror image (the laid flap
            slides back a little as it is let go).
        outline: flap points this near [m] bare table are on the cloth's outline (the fold's
            rounded edge, seen lower than the flap, lies between a crease and the table).
    """
    import cv2

    patch = _largest_patch(view.raised, min_px)
    if patch is None:
        return None
    pts = view.points
    flap = pts[patch][:, :2]
    centre = flap.mean(axis=0)
    table = ~view.cloth
    rows, cols = np.nonzero(patch)
    inner = cols + 1 < pts.shape[1]
    step = pts[rows[inner], cols[inner] + 1, :2] - pts[rows[inner], cols[inner], :2]
    pixel = float(np.median(np.linalg.norm(step, axis=1))) if inner.any() else 0.002
    reach_px = max(2, round(outline / max(pixel, 1e-4)))
    size = (2 * reach_px + 1, 2 * reach_px + 1)
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, size)
    near_table = cv2.dilate(table.astype(np.uint8), kernel).astype(bool)
    edge = pts[patch & near_table][:, :2]
    crease: np.ndarray | None = None
    outward = centre - pts[view.cloth][:, :2].mean(axis=0)
    norm = float(np.linalg.norm(outward))
    outward = outward / norm if norm > 1e-6 else np.array([1.0, 0.0])
    if len(edge) >= crease_px:
        normal, crease = _crease_line(edge, centre, outward)
    else:  # no crease in view: pull the patch outward, away from the cloth's centre
        normal = outward
    # how far inside the crease each flap point is; the crease touches the flap's outer side
    depth_in = -(flap - centre) @ normal
    depth_in -= depth_in.min()
    if crease is not None:  # the fitted line, moved onto the flap's outermost point
        crease = crease - normal * float((crease - flap[int(np.argmin(depth_in))]) @ normal)
    tip = int(np.argmax(depth_in))
    reach = float(depth_in[tip])
    grasp_xy = flap[tip] + min(inset, 0.5 * reach) * normal
    # the grasp pixel: the flap pixel nearest the inset grasp point (its depth is the flap's)
    k = int(np.argmin(np.linalg.norm(flap - grasp_xy, axis=1)))
    grasp = pts[rows[k], cols[k]].astype(float)
    distance = reach - min(inset, 0.5 * reach)  # from the grasp to the crease
    place = grasp.copy()
    place[:2] = grasp[:2] + (2 * distance + overshoot) * normal
    place[2] = 0.0
    return UnfoldMove(grasp, place, (int(cols[k]), int(rows[k])), int(patch.sum()), crease, normal)
