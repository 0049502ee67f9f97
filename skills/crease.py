"""Where a folded garment's crease lies, and where to grasp it to draw it out: from depth.

A fold laid by two grippers leaves its crease standing as a loop (the sheet's bending stiffness)
and drags the layer below along the carry, so the folded bundle covers less of the table than
the fold's goal (docs/skills.md, "The hoodie's final fold"). :func:`crease_grasps` finds the
crease as the cloth's edge behind the fold's carry: the depth points of the cloth, projected on
the direction opposite the carry (``outward``), are furthest along it at the crease. Each arm's
grasp is the crease's outermost cloth point in a strip across it, ``spacing`` either side of the
cloth's middle; the pull goes on along ``outward``. (The place regions are no guide: a hoodie's
shoulders, laid on its hem, lie at the bundle's two sides, their mean near its centre.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["CreaseGrasps", "crease_grasps"]


@dataclass(frozen=True)
class CreaseGrasps:
    """The crease's grasp points and the pull.

    Attributes:
        grasps: arm -> world point (3,) [m] on the crease (the outermost cloth point of its strip).
        pixels: arm -> image pixel ``(u, v)`` of that point.
        outward: unit table-plane direction (2,) from the folded half to the crease.
        crease_px: how many cloth pixels lie within ``band`` of the crease (its visible length).
    """

    grasps: dict[str, np.ndarray]
    pixels: dict[str, tuple[int, int]]
    outward: np.ndarray
    crease_px: int

    def to_dict(self) -> dict[str, object]:
        """JSON-ready summary for the journal."""
        return {
            "grasps": {a: [round(float(x), 4) for x in p] for a, p in self.grasps.items()},
            "pixels": {a: [int(u), int(v)] for a, (u, v) in self.pixels.items()},
            "outward": [round(float(x), 3) for x in self.outward],
            "crease_px": self.crease_px,
        }


def crease_grasps(
    points: np.ndarray,
    cloth: np.ndarray,
    outward: np.ndarray,
    arms: tuple[str, ...],
    *,
    spacing: float,
    band: float = 0.015,
) -> CreaseGrasps | str:
    """Grasp points on the crease for ``arms``, or the reason there are none.

    Args:
        points: (H, W, 3) world points of the depth image [m].
        cloth: (H, W) bool, the pixels that are cloth.
        outward: table-plane direction (2,) from the folded half to its crease: against the
            fold's carry.
        arms: ``("left",)``, ``("right",)`` or both; the left arm takes the grasp at larger
            world y (the left base is at +y), as :func:`~tracer_bt.skills.planning.choose_arm`.
        spacing: each grasp lies this far [m] from the crease's middle, along the crease (one
            arm: at the middle).
        band: half width [m] of each grasp's strip across the crease.

    Returns:
        The grasps, or a one-line reason (no cloth, no direction, no cloth in a strip).
    """
    if not cloth.any():
        return "no cloth seen on the table"
    outward = np.asarray(outward, float)[:2]
    norm = float(np.linalg.norm(outward))
    if norm < 1e-6:
        return "no fold direction: the carry has no length in the table plane"
    outward = outward / norm
    xy = points[..., :2]
    centre = xy[cloth].mean(axis=0)
    along = np.array([-outward[1], outward[0]])
    rows, cols = np.nonzero(cloth)
    rel = xy[rows, cols] - centre
    reach, side = rel @ outward, rel @ along
    crease_px = int((reach > reach.max() - band).sum())
    offsets = [0.0] if len(arms) == 1 else [spacing, -spacing]
    # the left arm's offset is the one at larger world y
    if len(arms) == 2 and along[1] < 0:
        offsets.reverse()
    order = sorted(arms, key=lambda a: a != "left")  # left first
    grasps, pixels = {}, {}
    for arm, offset in zip(order, offsets):
        strip = np.abs(side - offset) < band
        if not strip.any():
            return f"no cloth within {band} m of the crease strip {offset:+.3f} m along it"
        k = np.flatnonzero(strip)[np.argmax(reach[strip])]
        grasps[arm] = points[rows[k], cols[k]].astype(float)
        pixels[arm] = (int(cols[k]), int(rows[k]))
    return CreaseGrasps(grasps, pixels, outward, crease_px)
