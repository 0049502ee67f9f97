"""What an object of the library is: a flat outline plus its semantics.

An :class:`ObjectDef` is pure data (numpy only): the outline rings in the garment's flat frame,
the semantic regions as predicates on flat coordinates, which regions each affordance means,
the keypoints that fold measures use, and the ground-truth facts the oracle VLM reads.
Flat frame: ``u`` across the object (+u = the object's left = world +y when laid in the default
orientation, so the left cuff appears on the image's left), ``v`` along it (+v = towards the
neck / waist / far edge = world +x, away from the robot). Metres, nominal (child) size.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

__all__ = ["ObjectDef", "RegionFn", "box", "disc", "band_u", "union"]

RegionFn = Callable[[np.ndarray], np.ndarray]  # flat uv (n, 2) [m] -> (n,) bool


@dataclass(frozen=True)
class ObjectDef:
    """One object of the library (see module doc for the frame).

    Attributes:
        name: AGDDO15 object name.
        rings: outline then holes, each (n, 2) [m] in the flat frame.
        spacing: target mesh edge length [m] (sets the vertex count).
        regions: semantic region name -> predicate on flat uv.
        affordances: affordance name -> the region names whose union is its GT.
        keypoints: name -> flat (u, v) [m]; the nearest vertex stands for it.
        facts: oracle answers by topic ("category", "hood", "sleeve", "leg").
        measures: the state measures that apply (names from ``tracer_bt.robots.world.measures``).
        fold_pairs: keypoint pairs that must meet in the final fold (mean distance).
        fold_pairs_each: every pair must meet (the worst pair counts, as UniGarmentManip's
            per-keypoint thresholds) instead of their mean: for pairs of different kinds.
        coverage_band: (low, high) final/flat coverage accepted for ``final_fold``.
        scale_range: uniform scale sampled per scene.
        mass: total mass [kg].
        mount: ``table`` (lies flat), ``box`` (tissue standing in its box), ``rod`` (curtain).
        seams: per segment of the outline ``rings[0]`` (segment i runs from point i to i + 1,
            the last one closes the ring), True where a two-layer garment's front and back are
            sewn together, False where it is open (hem, cuffs, neck, armholes, waist, leg ends).
            Empty: the object is a single sheet at any ``WorldOptions.layers``.
    """

    name: str
    rings: tuple[np.ndarray, ...]
    spacing: float
    regions: Mapping[str, RegionFn]
    affordances: Mapping[str, tuple[str, ...]]
    keypoints: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    facts: Mapping[str, str] = field(default_factory=dict)
    measures: tuple[str, ...] = ()
    fold_pairs: tuple[tuple[str, str], ...] = ()
    fold_pairs_each: bool = False
    coverage_band: tuple[float, float] = (0.25, 0.7)
    scale_range: tuple[float, float] = (0.9, 1.1)
    mass: float = 0.15
    mount: str = "table"
    seams: tuple[bool, ...] = ()

    @property
    def extent(self) -> tuple[float, float]:
        """Flat width (u) and length (v) of the nominal outline [m]."""
        span = self.rings[0].max(axis=0) - self.rings[0].min(axis=0)
        return float(span[0]), float(span[1])


def box(u0: float, u1: float, v0: float, v1: float) -> RegionFn:
    """Vertices with u in [u0, u1] and v in [v0, v1]."""
    return lambda uv: (uv[:, 0] >= u0) & (uv[:, 0] <= u1) & (uv[:, 1] >= v0) & (uv[:, 1] <= v1)


def disc(u: float, v: float, radius: float) -> RegionFn:
    """Vertices within ``radius`` of (u, v)."""
    return lambda uv: np.hypot(uv[:, 0] - u, uv[:, 1] - v) <= radius


def band_u(half_width: float, v0: float, v1: float) -> RegionFn:
    """The centre-line band |u| <= half_width between v0 and v1."""
    return box(-half_width, half_width, v0, v1)


def union(*fns: RegionFn) -> RegionFn:
    """Vertices in any of the regions."""
    return lambda uv: np.logical_or.reduce([f(uv) for f in fns])
