"""Heatmap -> candidate regions -> one pixel per arm.

An affordance heatmap says *where* a sub-task may act, not *which point* each arm should take.
This module turns it into execution pixels: threshold, split into connected regions (or, when a
single region has to serve two arms, into two halves by k-means on pixel coordinates), then give
each arm the region on its side of the image. Everything is in image pixels ``(u, v)`` = (column,
row); which image side is the robot's left is decided by the caller from the camera pose
(:func:`left_arm_image_side`), so a camera looking from behind the robot and one looking across
the table both work.

Failures are values, not exceptions: :func:`pixels_per_arm` returns a :class:`PixelChoice` whose
``reason`` names what was missing and whose ``problem`` says which case it is (no region, one
region too small to split, regions too close), because a failed grasp choice is an ordinary
outcome the tree reacts to, and the planner branches on the case, never on the text.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from tracer_bt.geometry import Pose

__all__ = [
    "ChoiceProblem",
    "PixelChoice",
    "Region",
    "find_regions",
    "left_arm_image_side",
    "nearest_pixels",
    "pixels_per_arm",
    "principal_axis",
    "split_region",
]


@dataclass(frozen=True)
class Region:
    """One candidate region of a thresholded heatmap.

    Attributes:
        pixels: (N, 2) int array of ``(u, v)`` pixels in the region.
        heat: (N,) heat of those pixels, in [0, 1].
        pixel: ``(u, v)`` execution pixel: the in-region pixel nearest the heat-weighted centroid
            among the hottest ones (a centroid of a bent region can fall outside it).
    """

    pixels: np.ndarray
    heat: np.ndarray
    pixel: tuple[int, int]

    @property
    def area(self) -> int:
        """Number of pixels."""
        return int(len(self.pixels))

    @property
    def mass(self) -> float:
        """Sum of heat, the region's weight when ranking candidates."""
        return float(self.heat.sum())

    @property
    def centroid(self) -> tuple[float, float]:
        """Heat-weighted centroid ``(u, v)`` [px] (may lie outside a non-convex region)."""
        w = self.heat / max(self.heat.sum(), 1e-12)
        return (float(w @ self.pixels[:, 0]), float(w @ self.pixels[:, 1]))

    def to_dict(self) -> dict[str, object]:
        """JSON-friendly summary for the journal."""
        return {
            "pixel": list(self.pixel),
            "centroid": [round(c, 2) for c in self.centroid],
            "area_px": self.area,
            "mass": round(self.mass, 3),
        }


def _make_region(pixels: np.ndarray, heat: np.ndarray, hot_fraction: float = 0.9) -> Region:
    """Build a region and its execution pixel."""
    w = heat / max(heat.sum(), 1e-12)
    centroid = np.array([w @ pixels[:, 0], w @ pixels[:, 1]])
    hot = heat >= hot_fraction * heat.max()
    candidates = pixels[hot]
    best = candidates[np.argmin(np.sum((candidates - centroid) ** 2, axis=1))]
    return Region(pixels=pixels, heat=heat, pixel=(int(best[0]), int(best[1])))


def find_regions(
    heatmap: np.ndarray,
    threshold: float = 0.5,
    min_area_px: int = 20,
    mask: np.ndarray | None = None,
) -> list[Region]:
    """Connected regions of ``heatmap >= threshold`` (8-connectivity), largest mass first.

    Args:
        heatmap: (H, W) heat in [0, 1].
        threshold: absolute heat threshold; regions are the pixels at or above it.
        min_area_px: regions smaller than this many pixels are noise and dropped.
        mask: optional (H, W) bool; pixels outside it never belong to a region (e.g. the object).

    Returns:
        Regions sorted by decreasing mass (sum of heat); empty when nothing passes.
    """
    import cv2  # lazy: cv2 is heavy and only needed when a skill runs

    heat = np.asarray(heatmap, dtype=np.float32)
    if heat.ndim != 2:
        raise ValueError(f"heatmap must be (H, W), got shape {heat.shape}")
    binary = heat >= threshold
    if mask is not None:
        binary &= np.asarray(mask, dtype=bool)
    count, labels = cv2.connectedComponents(binary.astype(np.uint8), connectivity=8)
    regions = []
    for label in range(1, count):
        vs, us = np.nonzero(labels == label)
        if len(us) < min_area_px:
            continue
        pixels = np.stack([us, vs], axis=1)
        regions.append(_make_region(pixels, heat[vs, us]))
    regions.sort(key=lambda r: r.mass, reverse=True)
    return regions


def principal_axis(region: Region) -> np.ndarray:
    """Unit (2,) direction ``(du, dv)`` of the region's longest extent (its pixels' first PC)."""
    pts = region.pixels.astype(float)
    _, _, vt = np.linalg.svd(pts - pts.mean(axis=0), full_matrices=False)
    return np.asarray(vt[0])


def nearest_pixels(
    region: Region, targets: dict[str, tuple[int, int]], hot_fraction: float = 0.9
) -> dict[str, tuple[int, int]]:
    """Per key, the region's hot pixel (heat >= ``hot_fraction`` of its peak) nearest a target.

    Two cuffs laid on one centre-line band each go to the band where it is nearest the cuff:
    at the cuff's own height, on its own side (a split of the band along its length sends one
    to its top and the other to its bottom, a diagonal drag).
    """
    hot = region.pixels[region.heat >= hot_fraction * region.heat.max()]
    out = {}
    for key, (u, v) in targets.items():
        best = hot[np.argmin((hot[:, 0] - u) ** 2 + (hot[:, 1] - v) ** 2)]
        out[key] = (int(best[0]), int(best[1]))
    return out


def split_region(region: Region, parts: int = 2, iterations: int = 20) -> list[Region]:
    """Split one region into ``parts`` by k-means on pixel coordinates (deterministic init).

    The initial centres are spread along the region's principal axis, so a long region (a
    hem, a waistband) splits into its two ends' halves, which is what two arms need.
    """
    pts = region.pixels.astype(float)
    mean = pts.mean(axis=0)
    axis = principal_axis(region)
    proj = (pts - mean) @ axis
    qs = np.quantile(proj, [(i + 0.5) / parts for i in range(parts)])
    centres = mean + qs[:, None] * axis[None, :]
    labels = np.zeros(len(pts), dtype=int)
    for _ in range(iterations):
        d = np.sum((pts[:, None, :] - centres[None, :, :]) ** 2, axis=2)
        labels = np.argmin(d, axis=1)
        new = np.array(
            [
                pts[labels == k].mean(axis=0) if np.any(labels == k) else centres[k]
                for k in range(parts)
            ]
        )
        if np.allclose(new, centres):
            break
        centres = new
    out = []
    for k in range(parts):
        sel = labels == k
        if np.any(sel):
            out.append(_make_region(region.pixels[sel], region.heat[sel]))
    return out


def left_arm_image_side(
    camera_in_world: Pose, left_direction_world: Sequence[float] = (0, 1, 0)
) -> str:
    """Which image side (``"left"`` = small u, or ``"right"``) shows the robot's left arm side.

    The optical frame's x axis points to increasing u; if it points along the world's
    ``left_direction_world`` (+y in the cell), the robot's left appears on the image's right.
    """
    x_axis_world = camera_in_world.rotation[:, 0]
    return "right" if float(x_axis_world @ np.asarray(left_direction_world, float)) > 0 else "left"


class ChoiceProblem(StrEnum):
    """Why :func:`pixels_per_arm` chose no pixels."""

    NONE = ""
    #: No region of enough pixels at the threshold.
    NO_REGION = "no_region"
    #: Two arms, one region, too small to split in two.
    TOO_SMALL = "too_small"
    #: Two arms whose pixels would be closer than the least separation.
    TOO_CLOSE = "too_close"


@dataclass(frozen=True)
class PixelChoice:
    """Pixels chosen per arm, or why none could be chosen.

    Attributes:
        pixels: arm name -> ``(u, v)``; empty when ``reason`` is set.
        regions: every candidate region found (for the journal and overlays).
        reason: empty on success, otherwise what went wrong, with the numbers.
        problem: which case ``reason`` is (``NONE`` on success).
    """

    pixels: dict[str, tuple[int, int]] = field(default_factory=dict)
    regions: tuple[Region, ...] = ()
    reason: str = ""
    problem: ChoiceProblem = ChoiceProblem.NONE

    @property
    def ok(self) -> bool:
        return not self.reason


def pixels_per_arm(
    heatmap: np.ndarray,
    arms: Sequence[str],
    left_side: str = "left",
    threshold: float = 0.5,
    min_area_px: int = 20,
    min_separation_px: float = 30.0,
    mask: np.ndarray | None = None,
) -> PixelChoice:
    """Choose one execution pixel per arm from a heatmap.

    One arm: the region with the largest mass. Two arms (``("left", "right")``): the two
    largest regions, or the largest split in two when only one is found; the region on the
    ``left_side`` of the image goes to the left arm.

    Args:
        heatmap: (H, W) heat in [0, 1].
        arms: the arms to serve, each ``"left"`` or ``"right"``; one or two of them.
        left_side: the image side (``"left"``/``"right"``) where the robot's left arm works.
        threshold: heat threshold of a region.
        min_area_px: smallest region kept [px].
        min_separation_px: two arms' pixels must be at least this far apart [px].
        mask: optional (H, W) bool restricting regions (e.g. to the object).
    """
    arms = tuple(arms)
    if not arms or len(arms) > 2 or any(a not in ("left", "right") for a in arms):
        raise ValueError(f"arms must be one or two of ('left', 'right'), got {arms!r}")
    if left_side not in ("left", "right"):
        raise ValueError(f"left_side must be 'left' or 'right', got {left_side!r}")
    heat = np.asarray(heatmap, dtype=np.float32)
    regions = find_regions(heat, threshold, min_area_px, mask)
    if not regions:
        peak = float(heat.max()) if heat.size else 0.0
        return PixelChoice(
            reason=f"no region found: no {min_area_px}+ px area at heat >= {threshold:g} "
            f"(peak heat {peak:.2f})",
            problem=ChoiceProblem.NO_REGION,
        )
    if len(arms) == 1:
        region = regions[0]
        return PixelChoice(pixels={arms[0]: region.pixel}, regions=tuple(regions))
    pair = regions[:2]
    if len(pair) < 2:
        if regions[0].area < 2 * min_area_px:
            return PixelChoice(
                regions=tuple(regions),
                reason=f"one region of {regions[0].area} px for two arms: too small to split "
                f"(needs {2 * min_area_px} px)",
                problem=ChoiceProblem.TOO_SMALL,
            )
        pair = split_region(regions[0], 2)
    a, b = sorted(pair, key=lambda r: r.pixel[0])  # a: smaller u (image left)
    sep = float(np.hypot(a.pixel[0] - b.pixel[0], a.pixel[1] - b.pixel[1]))
    if sep < min_separation_px:
        return PixelChoice(
            regions=tuple(regions),
            reason=f"the two arms' pixels are {sep:.0f} px apart (< {min_separation_px:g} px)",
            problem=ChoiceProblem.TOO_CLOSE,
        )
    left_region, right_region = (a, b) if left_side == "left" else (b, a)
    return PixelChoice(
        pixels={"left": left_region.pixel, "right": right_region.pixel}, regions=tuple(regions)
    )
