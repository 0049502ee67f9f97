"""From two heatmaps to a pick-and-place plan: pixels and world points per arm.

Pure computation (no robot, no clock), so that it is tested against hand-computed pinhole
values: pick pixels from the pick heatmap, place pixels from the place heatmap, pairing of each
arm's pick with a place (the pairing with the shorter total path, so arms never cross), and the
deprojection of every pixel into the ``world`` frame.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from tracer_bt.skills.grasp_points import (
    ChoiceProblem,
    PixelChoice,
    left_arm_image_side,
    nearest_pixels,
    pixels_per_arm,
    principal_axis,
)
from tracer_bt.skills.targets import pixel_to_world

from tracer_bt.errors import PerceptionError
from tracer_bt.failures import Failure, FailureKind
from tracer_bt.protocols import CameraFrame

__all__ = [
    "PickPlacePlan",
    "across_places",
    "arm_gap",
    "choose_arm",
    "outer_pixels",
    "plan_pick_place",
]


@dataclass(frozen=True)
class PickPlacePlan:
    """Where each arm grasps and releases, or why there is no plan.

    Attributes:
        arms: the arms that act.
        pick_px / place_px: arm -> ``(u, v)`` image pixel.
        pick_world / place_world: arm -> (3,) world point [m] (on the cloth or table surface).
        pick_choice / place_choice: the region search results (for the journal and overlays).
        reason: empty when the plan is usable.
        note: a change of plan worth journalling (two picks merged into one arm's).
    """

    arms: tuple[str, ...] = ()
    pick_px: dict[str, tuple[int, int]] = field(default_factory=dict)
    place_px: dict[str, tuple[int, int]] = field(default_factory=dict)
    pick_world: dict[str, np.ndarray] = field(default_factory=dict)
    place_world: dict[str, np.ndarray] = field(default_factory=dict)
    pick_choice: PixelChoice | None = None
    place_choice: PixelChoice | None = None
    reason: str = ""
    note: str = ""

    @property
    def ok(self) -> bool:
        return not self.reason

    @property
    def failure(self) -> Failure | None:
        """Why there is no plan (kind ``no_target``: nothing to act on was seen), or None."""
        return Failure(FailureKind.NO_TARGET, self.reason) if self.reason else None

    @property
    def carry_distance_m(self) -> float:
        """Longest horizontal pick -> place distance over the arms [m]."""
        return max(
            (
                float(np.linalg.norm(self.place_world[a][:2] - self.pick_world[a][:2]))
                for a in self.arms
            ),
            default=0.0,
        )

    @property
    def arm_gap_m(self) -> float:
        """Least horizontal distance [m] between two arms' TCPs carried in step (inf for one).

        Both arms move synchronised from pick to place (:func:`arm_gap`).
        """
        return arm_gap(self.pick_world, self.place_world) if len(self.arms) == 2 else float("inf")

    def to_dict(self) -> dict[str, object]:
        """JSON-friendly summary for the journal."""

        def pts(d: dict[str, np.ndarray]) -> dict[str, list[float]]:
            return {a: [round(float(x), 4) for x in p] for a, p in d.items()}

        return {
            "arms": list(self.arms),
            "pick_px": {a: list(p) for a, p in self.pick_px.items()},
            "place_px": {a: list(p) for a, p in self.place_px.items()},
            "pick_world": pts(self.pick_world),
            "place_world": pts(self.place_world),
            "pick_regions": [r.to_dict() for r in self.pick_choice.regions]
            if self.pick_choice
            else [],
            "place_regions": [r.to_dict() for r in self.place_choice.regions]
            if self.place_choice
            else [],
            "arm_gap_m": round(self.arm_gap_m, 4) if self.ok and len(self.arms) == 2 else None,
            "reason": self.reason,
            "note": self.note,
        }


def arm_gap(picks: dict[str, np.ndarray], places: dict[str, np.ndarray]) -> float:
    """Least horizontal distance [m] between two arms carried in step from picks to places.

    At each fraction t of the carry the arms are at ``pick + t * (place - pick)``; the gap is the
    smallest distance over t (inf for one arm).
    """
    if len(picks) != 2:
        return float("inf")
    a, b = picks
    t = np.linspace(0.0, 1.0, 41)[:, None]
    pa = picks[a][:2] + t * (places[a][:2] - picks[a][:2])
    pb = picks[b][:2] + t * (places[b][:2] - picks[b][:2])
    return float(np.linalg.norm(pa - pb, axis=1).min())


def across_places(
    picks: dict[str, np.ndarray], places: dict[str, np.ndarray]
) -> dict[str, np.ndarray]:
    """Two arms' release points straight across the line through their place points, onto it.

    Each pick moves along the line's normal (table plane) until it reaches the line; the height
    stays the place point's. A tank top's final fold takes each strap straight down to the hem
    (the goal's ``u = pick``): the two straps lie at different heights on the centre line, and
    moving both by one shift across the line between them (``edge_places``) tilts that shift
    by the same angle (15 degrees for 2.7 cm over 10 cm) and lays the top half skewed.
    """
    if len(picks) != 2:
        return dict(places)
    a, b = picks
    line = np.asarray(places[b], float)[:2] - np.asarray(places[a], float)[:2]
    if float(np.linalg.norm(line)) == 0:
        return dict(places)
    normal = np.array([-line[1], line[0]]) / np.linalg.norm(line)
    out = {}
    for arm in (a, b):
        pick, place = np.asarray(picks[arm], float), np.asarray(places[arm], float)
        out[arm] = np.append(pick[:2] + float((place - pick)[:2] @ normal) * normal, place[2])
    return out


def choose_arm(point_world: np.ndarray) -> str:
    """The arm on the point's side of the cell: ``left`` for y >= 0 (the left base is at +y)."""
    return "left" if float(point_world[1]) >= 0.0 else "right"


def _deproject_all(frame: CameraFrame, pixels: dict[str, tuple[int, int]]) -> dict[str, np.ndarray]:
    return {arm: pixel_to_world(frame, px) for arm, px in pixels.items()}


def _places_across(
    picks: PixelChoice, places: PixelChoice, max_cos: float = 0.5
) -> dict[str, tuple[int, int]]:
    """Two arms' place pixels: each its own row of one place band that lies across the picks.

    One place region for two arms is split along its length (the two ends of a hem). A band
    lying across the line between the picks (a centre line, both cuffs either side of it;
    ``|cos| < max_cos`` between its axis and that line) is not split: each arm lays its part
    where the band is nearest it, at its own height, as the fold's goal does (a split sends one
    cuff to the band's top, the other to its bottom: a diagonal drag, and arms that meet).
    """
    if len(picks.pixels) != 2 or len(places.regions) != 1:
        return dict(places.pixels)
    (pa, pb) = (np.asarray(p, float) for p in picks.pixels.values())
    line = pb - pa
    if float(np.linalg.norm(line)) == 0:
        return dict(places.pixels)
    along = abs(float(principal_axis(places.regions[0]) @ line)) / float(np.linalg.norm(line))
    if along >= max_cos:
        return dict(places.pixels)
    return nearest_pixels(places.regions[0], picks.pixels)


def outer_pixels(picks: PixelChoice, quantile: float = 0.9) -> dict[str, tuple[int, int]]:
    """Two arms' pick pixels moved to the outer ends of their regions (``pick_at: outer``).

    Each arm's region (the one holding its pixel; its own half when both lie in one) gives its
    pixel nearest the point of the line between the arms at the ``quantile`` of the region's
    extent along it, outwards from the other arm. Two straps folded onto a tank top's centre
    lie 7-10 cm apart: grasped at their middles, the arms' wrists would touch (the robot refuses
    the two-arm motion under about 9.5 cm, even with the palms turned along the carry), and one
    arm after the other folds the top edge corner first, skewed.
    """
    if len(picks.pixels) != 2:
        return dict(picks.pixels)
    arms = list(picks.pixels)
    px = {a: np.asarray(picks.pixels[a], float) for a in arms}
    out = {}
    for a, b in (arms, arms[::-1]):
        line = px[a] - px[b]
        norm = float(np.linalg.norm(line))
        region = next(
            (r for r in picks.regions if (r.pixels == px[a].astype(int)).all(axis=1).any()), None
        )
        if region is None or norm == 0:
            return dict(picks.pixels)
        out_dir = line / norm
        pts = region.pixels.astype(float)
        along = (pts - 0.5 * (px[a] + px[b])) @ out_dir
        pts, along = pts[along > 0], along[along > 0]  # its own half of a shared region
        mid = 0.5 * (px[a] + px[b])
        point = mid + float(np.quantile(along, quantile)) * out_dir  # on the line, outwards
        best = pts[np.argmin(np.sum((pts - point) ** 2, axis=1))]
        out[a] = (int(best[0]), int(best[1]))
    return out


def plan_pick_place(
    frame: CameraFrame,
    pick_heat: np.ndarray,
    place_heat: np.ndarray,
    arm: str,
    threshold: float = 0.5,
    min_area_px: int = 20,
    min_separation_px: float = 30.0,
    pick_at: str = "centre",
) -> PickPlacePlan:
    """Plan one pick-and-place from the two heatmaps of a frame.

    Args:
        frame: the RGB-D frame both heatmaps were computed on.
        pick_heat: (H, W) heatmap in [0, 1] of the pick affordance.
        place_heat: (H, W) heatmap in [0, 1] of the place affordance.
        arm: ``"left"``, ``"right"``, ``"both"``, or ``"auto"`` (one arm, the one on the
            side of the pick region).
        threshold: heat threshold of a region.
        min_area_px: smallest region kept [px].
        min_separation_px: least distance between two arms' pick pixels [px].
        pick_at: ``centre`` (each region's execution pixel) or ``outer`` (two arms: the
            outer ends of their regions, :func:`outer_pixels`).
    """
    options = ("left", "right", "both", "auto")
    if arm not in options:
        raise ValueError(f"arm must be one of {options}, got {arm!r}")
    if pick_at not in ("centre", "outer"):
        raise ValueError(f"pick_at must be 'centre' or 'outer', got {pick_at!r}")
    left_side = left_arm_image_side(frame.camera_in_world)
    search = {"threshold": threshold, "min_area_px": min_area_px, "left_side": left_side}
    arms: Sequence[str] = ("left", "right") if arm == "both" else (arm,)
    if arm == "auto":
        probe = pixels_per_arm(pick_heat, ("left",), **search)
        if not probe.ok:
            return PickPlacePlan(pick_choice=probe, reason=f"pick: {probe.reason}")
        try:
            arms = (choose_arm(pixel_to_world(frame, probe.pixels["left"])),)
        except PerceptionError as exc:
            return PickPlacePlan(pick_choice=probe, reason=f"pick: {exc}")
    arms = tuple(arms)
    picks = pixels_per_arm(pick_heat, arms, min_separation_px=min_separation_px, **search)
    if len(arms) == 2 and picks.problem is ChoiceProblem.TOO_CLOSE:
        # the two grasp points have come together (both straps folded onto the centre line):
        # they are one grasp now, for the arm on its side
        single = plan_pick_place(frame, pick_heat, place_heat, "auto", threshold, min_area_px)
        return dataclasses.replace(single, note=f"one arm: {picks.reason}")
    if not picks.ok:
        return PickPlacePlan(arms=arms, pick_choice=picks, reason=f"pick: {picks.reason}")
    if pick_at == "outer":
        picks = dataclasses.replace(picks, pixels=outer_pixels(picks))
    # release points may lie close together (both legs onto the crotch): two arms that would
    # meet act one after the other (PickPlace's min_arm_gap), so only the picks must be apart
    places = pixels_per_arm(place_heat, arms, min_separation_px=0.0, **search)
    if not places.ok:
        return PickPlacePlan(
            arms=arms, pick_choice=picks, place_choice=places, reason=f"place: {places.reason}"
        )
    place_pixels = _places_across(picks, places)
    try:
        pick_world = _deproject_all(frame, picks.pixels)
        place_world = _deproject_all(frame, place_pixels)
    except PerceptionError as exc:
        return PickPlacePlan(arms=arms, pick_choice=picks, place_choice=places, reason=str(exc))
    place_px = dict(place_pixels)
    if len(arms) == 2:  # pair picks with places along the shorter total path (arms never cross)
        a, b = arms

        def dist(p: str, q: str) -> float:
            return float(np.linalg.norm(pick_world[p][:2] - place_world[q][:2]))

        if dist(a, b) + dist(b, a) < dist(a, a) + dist(b, b):
            place_world = {a: place_world[b], b: place_world[a]}
            place_px = {a: place_px[b], b: place_px[a]}
    return PickPlacePlan(
        arms=arms,
        pick_px=dict(picks.pixels),
        place_px=place_px,
        pick_world=pick_world,
        place_world=place_world,
        pick_choice=picks,
        place_choice=places,
    )
