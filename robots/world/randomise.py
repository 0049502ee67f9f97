"""Seeded randomisation of a scene: placement (position, yaw, scale) and the initial deformation.

Everything is drawn from one ``numpy.random.Generator`` made from the scene's seed, so a seed
reproduces the scene exactly. Deformations are isometric (edge lengths preserved) so the cloth
starts in a state its edge constraints accept: a partial fold reflects the part beyond a line
onto the rest (lifted by a layer), a wrinkle bends the sheet along a band with a smooth angle
profile (a cylindrical, developable bend).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from tracer_bt.robots.world.objects import ObjectDef

__all__ = [
    "Placement",
    "Deformation",
    "sample_placement",
    "sample_deformation",
    "deform",
    "WORKSPACE_X",
    "WORKSPACE_Y",
]

WORKSPACE_X = (0.22, 0.78)
WORKSPACE_Y = (-0.5, 0.5)


@dataclass(frozen=True)
class Placement:
    """Where the flat object lies: centre (x, y) [m] of its flat-frame origin, yaw [rad], scale."""

    centre: tuple[float, float]
    yaw: float
    scale: float


@dataclass(frozen=True)
class Deformation:
    """Initial isometric deformation in the flat frame.

    ``fold``: (point (2,), normal (2,)) of a fold line; the side the normal points to is folded
    over, or None. ``wrinkle``: (axis angle [rad], centre offset [m], amplitude [rad]) or None.
    """

    fold: tuple[tuple[float, float], tuple[float, float]] | None = None
    wrinkle: tuple[float, float, float] | None = None


def _corners(odef: ObjectDef, yaw: float, scale: float) -> np.ndarray:
    ring = odef.rings[0] * scale
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([c * ring[:, 1] - s * ring[:, 0], s * ring[:, 1] + c * ring[:, 0]], axis=1)


def sample_placement(
    odef: ObjectDef, rng: np.random.Generator, *, max_yaw_deg: float = 12.0, jitter: float = 0.04
) -> Placement:
    """Draw a placement whose flat outline lies inside the workspace (shrinking if it must)."""
    scale = float(rng.uniform(*odef.scale_range))
    if odef.mount != "table":
        return Placement(centre=(0.52, float(rng.uniform(-0.06, 0.06))), yaw=0.0, scale=scale)
    for attempt in range(40):
        yaw = float(np.radians(rng.uniform(-max_yaw_deg, max_yaw_deg)))
        pts = _corners(odef, yaw, scale)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        room_x = (WORKSPACE_X[1] - WORKSPACE_X[0]) - (hi[0] - lo[0])
        room_y = (WORKSPACE_Y[1] - WORKSPACE_Y[0]) - (hi[1] - lo[1])
        if room_x >= 0 and room_y >= 0:
            mid = np.array([np.mean(WORKSPACE_X), np.mean(WORKSPACE_Y)]) - (lo + hi) / 2
            dx = float(rng.uniform(-1, 1)) * min(jitter, room_x / 2)
            dy = float(rng.uniform(-1, 1)) * min(jitter, room_y / 2)
            return Placement(centre=(float(mid[0] + dx), float(mid[1] + dy)), yaw=yaw, scale=scale)
        if attempt % 4 == 3:
            scale *= 0.97
    raise ValueError(f"{odef.name} does not fit the workspace even at scale {scale:.2f}")


def sample_deformation(
    odef: ObjectDef,
    rng: np.random.Generator,
    *,
    fold_probability: float,
    wrinkle_probability: float,
) -> Deformation:
    """Draw mild wrinkles and a corner fold that the tasks can still handle."""
    if odef.mount != "table":
        return Deformation()
    ring = odef.rings[0]
    lo, hi = ring.min(axis=0), ring.max(axis=0)
    fold = wrinkle = None
    if rng.random() < fold_probability:  # fold a corner over: 25-40 % of the way to the centre
        corner = np.array([rng.choice([lo[0], hi[0]]), rng.choice([lo[1], hi[1]])])
        inward = (lo + hi) / 2 - corner
        diag = np.linalg.norm(inward)
        normal = -inward / diag
        point = corner - normal * diag * float(rng.uniform(0.25, 0.4))
        fold = (tuple(map(float, point)), tuple(map(float, normal)))
    if rng.random() < wrinkle_probability:
        wrinkle = (
            float(rng.uniform(0, np.pi)),
            float(rng.uniform(-0.05, 0.05)),
            float(rng.uniform(0.25, 0.5)),
        )
    return Deformation(fold=fold, wrinkle=wrinkle)


def deform(
    uv: np.ndarray, deformation: Deformation, scale: float, heights: np.ndarray | None = None
) -> np.ndarray:
    """Flat-frame 3D positions (n, 3) [m] (u, v, height) after the isometric deformation.

    ``heights`` (n,) [m]: a two-layer garment's flat heights over its back layer; a folded
    corner flips (its back lands on top), so the returned height adds twice the gap to a back
    vertex, none to a front one.
    """
    out = np.column_stack([uv, np.zeros(len(uv))])
    if deformation.wrinkle is not None:
        angle, offset, amplitude = deformation.wrinkle
        axis = np.array([np.cos(angle), np.sin(angle)])
        s = uv @ axis - offset * scale - (uv @ axis).mean()
        width = 0.04 * scale
        # Bend angle phi(s) = -a * s/w * exp(-(s/w)^2): up then down, back flat on both sides.
        grid = np.linspace(s.min() - 1e-3, s.max() + 1e-3, 400)
        phi = -amplitude * grid / width * np.exp(-((grid / width) ** 2))
        ds = np.gradient(grid)
        along = np.cumsum(np.cos(phi) * ds)
        height = np.cumsum(np.sin(phi) * ds)
        zero = np.interp(0.0, grid, along)
        new_s = np.interp(s, grid, along) - zero + 0.0
        shift = new_s - s
        out[:, :2] += shift[:, None] * axis[None]
        out[:, 2] += np.interp(s, grid, height) - np.interp(s.min(), grid, height)
    if deformation.fold is not None:
        point = np.asarray(deformation.fold[0]) * scale
        normal = np.asarray(deformation.fold[1])
        d = (out[:, :2] - point) @ normal
        over = d > 0
        out[over, :2] -= 2 * d[over, None] * normal[None]
        out[over, 2] = np.maximum(out[over, 2], 0.0) + 0.008
        if heights is not None:
            out[over, 2] += 2 * (heights.max() - heights[over])
    return out
