"""Triangulate a garment outline into a cloth mesh (numpy + OpenCV's Delaunay, no SciPy).

Why this shape of mesh: MuJoCo's ``flexcomp type="direct"`` simulates any triangle soup, and a
Delaunay mesh of boundary samples plus an interior grid gives near-equilateral triangles (stable
edge constraints) and a boundary that follows the outline exactly (clean cuffs, hems, corners).
Coordinates are the outline's flat frame: ``u`` across the garment (+u = the garment's left),
``v`` along it (+v towards the neck / waist), metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "LayeredMesh",
    "Mesh2D",
    "points_in_polygon",
    "polygon_area",
    "seam_vertices",
    "triangulate",
    "weld_layers",
]


@dataclass(frozen=True)
class Mesh2D:
    """A flat triangle mesh: ``points`` (n, 2) [m] and ``triangles`` (t, 3) vertex indices (CCW)."""

    points: np.ndarray
    triangles: np.ndarray

    @property
    def area(self) -> float:
        """Total area [m^2]."""
        a, b, c = (self.points[self.triangles[:, i]] for i in range(3))
        return float(0.5 * np.abs(_cross2(b - a, c - a)).sum())

    @property
    def layers(self) -> int:
        """Cloth layers: 1 (a single sheet)."""
        return 1

    @property
    def front_triangles(self) -> np.ndarray:
        """The triangles of the front (top) layer: all of them in a single sheet."""
        return self.triangles


@dataclass(frozen=True)
class LayeredMesh(Mesh2D):
    """A garment's front and back layers as one mesh, sewn at the seams (:func:`weld_layers`).

    ``points[:front]`` are the single-layer mesh's vertices (the front layer, seams included),
    ``points[front:]`` the back layer's own vertices (same flat coordinates); ``triangles`` are
    the front's (the first ``front_count``) then the back's (reversed, so both face outwards).
    ``twin[i]`` is the back vertex under front vertex ``i`` (``i`` itself on a seam).
    """

    front: int
    twin: np.ndarray
    front_count: int

    @property
    def layers(self) -> int:
        """Cloth layers: 2."""
        return 2

    @property
    def front_triangles(self) -> np.ndarray:
        """The front layer's triangles (the garment's outline once: its flat area)."""
        return self.triangles[: self.front_count]

    @property
    def seam(self) -> np.ndarray:
        """(n,) bool: the vertex is shared by both layers (a seam)."""
        out = np.zeros(len(self.points), bool)
        out[: self.front] = self.twin == np.arange(self.front)
        return out

    @property
    def back(self) -> np.ndarray:
        """(n,) bool: the vertex belongs to the back layer only."""
        return np.arange(len(self.points)) >= self.front


def seam_vertices(points: np.ndarray, ring: np.ndarray, sewn: tuple[bool, ...]) -> np.ndarray:
    """(n,) bool: the mesh ``points`` that lie on a sewn segment of the outline ``ring``.

    Segment i runs from ``ring[i]`` to ``ring[i + 1]`` (the last closes the ring); a corner
    between an open and a sewn segment is sewn (the seam ends there).
    """
    if len(sewn) != len(ring):
        raise ValueError(f"{len(sewn)} seam flags for an outline of {len(ring)} segments")
    on = np.zeros(len(points), bool)
    for a, b, flag in zip(ring, np.roll(ring, -1, axis=0), sewn):
        if not flag:
            continue
        ab = b - a
        t = np.clip((points - a) @ ab / (ab @ ab), 0.0, 1.0)
        on |= np.linalg.norm(points - (a + t[:, None] * ab), axis=1) < 1e-7
    return on


def weld_layers(mesh: Mesh2D, seam: np.ndarray) -> LayeredMesh:
    """Front and back copies of ``mesh`` sharing the ``seam`` vertices (n,) bool.

    A triangle whose three vertices are all on a seam (a narrow corner between two seams) is
    kept once: its back copy would be the same triangle twice.
    """
    n = len(mesh.points)
    own = np.flatnonzero(~seam)
    twin = np.arange(n)
    twin[own] = n + np.arange(len(own))
    back = twin[mesh.triangles][:, [0, 2, 1]]
    back = back[~seam[mesh.triangles].all(axis=1)]
    return LayeredMesh(
        points=np.concatenate([mesh.points, mesh.points[own]]),
        triangles=np.concatenate([mesh.triangles, back]),
        front=n,
        twin=twin,
        front_count=len(mesh.triangles),
    )


def _cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Z of the cross product of 2D vectors (..., 2)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def polygon_area(polygon: np.ndarray) -> float:
    """Signed area [m^2] of a closed polygon (n, 2); positive when counter-clockwise."""
    x, y = polygon[:, 0], polygon[:, 1]
    return float(0.5 * (x * np.roll(y, -1) - np.roll(x, -1) * y).sum())


def points_in_polygon(points: np.ndarray, rings: list[np.ndarray]) -> np.ndarray:
    """Even-odd inside test of ``points`` (k, 2) against one or more rings (outline and holes)."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    inside = np.zeros(len(points), dtype=bool)
    px, py = points[:, 0:1], points[:, 1:2]
    for ring in rings:
        x0, y0 = ring[:, 0], ring[:, 1]
        x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
        crosses = (y0 > py) != (y1 > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_at = x0 + (py - y0) * (x1 - x0) / (y1 - y0)
        inside ^= (crosses & (px < x_at)).sum(axis=1) % 2 == 1
    return inside


def _resample(ring: np.ndarray, spacing: float) -> np.ndarray:
    """Points along a closed ring every ~``spacing`` [m], keeping every corner."""
    out = []
    for a, b in zip(ring, np.roll(ring, -1, axis=0)):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / spacing)))
        out.extend(a + (b - a) * t for t in np.arange(n) / n)
    return np.array(out)


def _distance_to_rings(points: np.ndarray, rings: list[np.ndarray]) -> np.ndarray:
    """Distance [m] of each point (k, 2) to the nearest ring segment."""
    best = np.full(len(points), np.inf)
    for ring in rings:
        a, b = ring, np.roll(ring, -1, axis=0)
        ab = b - a
        t = ((points[:, None, :] - a[None]) * ab[None]).sum(-1) / np.maximum(
            (ab * ab).sum(-1)[None], 1e-12
        )
        closest = a[None] + np.clip(t, 0, 1)[..., None] * ab[None]
        best = np.minimum(best, np.linalg.norm(points[:, None, :] - closest, axis=-1).min(axis=1))
    return best


def triangulate(rings: list[np.ndarray], spacing: float, interior: float | None = None) -> Mesh2D:
    """Mesh the region inside ``rings[0]`` and outside ``rings[1:]`` (holes).

    Args:
        rings: closed polygons (n, 2) [m]; the first is the outline, the others are holes.
        spacing: target edge length [m]; about ``area / spacing^2 * 1.15`` vertices result.
        interior: the interior lattice's step [m] (default ``spacing``): a larger one keeps
            the outline's samples (narrow sleeves, cuffs) and coarsens the open panels.

    Returns:
        The mesh; triangles are kept when their centroid lies inside the region.
    """
    import cv2

    rings = [np.asarray(r, dtype=float) for r in rings]
    boundary = np.concatenate([_resample(r, spacing) for r in rings])
    lo, hi = rings[0].min(axis=0), rings[0].max(axis=0)
    # A triangular lattice (rows offset by half a step) gives equilateral interior triangles.
    step = spacing if interior is None else interior
    dy = step * np.sqrt(3) / 2
    grid = [
        (x + (0.5 * step if j % 2 else 0.0), y)
        for j, y in enumerate(np.arange(lo[1] + dy / 2, hi[1], dy))
        for x in np.arange(lo[0] + step / 2, hi[0], step)
    ]
    grid = np.array(grid).reshape(-1, 2)
    grid = grid[points_in_polygon(grid, rings)]
    grid = grid[_distance_to_rings(grid, rings) > 0.45 * max(spacing, 0.8 * step)]
    points = np.concatenate([boundary, grid])

    scale = 1e4  # Subdiv2D works in float32: scale to keep sub-millimetre precision
    centre, half = (lo + hi) / 2 * scale, float(np.max(hi - lo)) * scale + 10.0
    subdiv = cv2.Subdiv2D(
        (int(centre[0] - 2 * half), int(centre[1] - 2 * half), int(4 * half), int(4 * half))
    )
    key = {}
    for i, p in enumerate(points):
        subdiv.insert((float(p[0] * scale), float(p[1] * scale)))
        key[(round(p[0] * scale), round(p[1] * scale))] = i
    triangles = []
    for tri in subdiv.getTriangleList():
        idx = [key.get((round(tri[2 * k]), round(tri[2 * k + 1]))) for k in range(3)]
        if None in idx:
            continue
        triangles.append(idx)
    triangles = np.array(triangles, dtype=int).reshape(-1, 3)
    centroids = points[triangles].mean(axis=1)
    triangles = triangles[points_in_polygon(centroids, rings)]
    a, b, c = (points[triangles[:, i]] for i in range(3))
    cross = _cross2(b - a, c - a)
    triangles = triangles[np.abs(cross) > 1e-3 * spacing**2]
    flip = (
        _cross2(
            points[triangles[:, 1]] - points[triangles[:, 0]],
            points[triangles[:, 2]] - points[triangles[:, 0]],
        )
        < 0
    )
    triangles[flip] = triangles[flip][:, [0, 2, 1]]
    used = np.unique(triangles)
    remap = -np.ones(len(points), dtype=int)
    remap[used] = np.arange(len(used))
    return Mesh2D(points=points[used], triangles=remap[triangles])
