"""State measures of the object: the trees' checks and the tasks' success criteria.

Each measure reads the current vertex positions (world, metres) and the object's flat reference,
computes its figures and judges them by its one criterion in ``tracer_bt.vocabulary.measures``
(the same criterion prints the run's line and documents the measure):

- The fold steps (``hood_folded``, ``sleeves_at_center``, ``cuffs_at_hem``, ``legs_folded``,
  ``final_fold``) compare the cloth with the step's analytic goal (``robots.world.goals``):
  ``error`` = mean vertex distance to the goal after a rigid fit in the table plane
  (``robots.world.alignment``), over the vertices the step folds (all of them for
  ``final_fold``), / sqrt(flat area); ``iou`` = the top-down silhouette IoU of the whole cloth
  with the step's goal. ``coverage`` (table-projected area / flat area) and, for ``final_fold``,
  the keypoint figure and the verdict of the former coverage-band check (``band_pass``) are
  reported beside them, not judged.
- ``tissue_pulled``: ``out_of_box``, the fraction of tissue vertices out of the box volume.
- ``curtains_pulled``: ``opened``, the fraction of the window no longer covered.
- ``lifted``: ``lifted``, the fraction of vertices higher than 2 cm above the table.
- ``rolled``: ``extent``, the tie's extent along its flat axis / flat length.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from tracer_bt.robots.world.alignment import align, mesh_area, silhouette, silhouette_iou
from tracer_bt.robots.world.build import BuiltObject
from tracer_bt.robots.world.goals import FOLD_STEPS, StepGoal, build_goals, goal_configuration
from tracer_bt.robots.world.objects import TISSUE_BOX

from tracer_bt.protocols import Measure
from tracer_bt.vocabulary.measures import CRITERIA, judge

__all__ = [
    "MEASURES",
    "MeasureInput",
    "FoldGoal",
    "compute",
    "coverage",
    "fold_goal",
    "fold_measure",
]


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


def _measure(name: str, figures: dict[str, float]) -> Measure:
    """The Measure of ``figures`` judged by ``name``'s criterion; value = its first figure."""
    criterion = CRITERIA[name]
    first = criterion.figures[0]
    part = criterion.parts[0] if hasattr(criterion, "parts") else criterion
    limit = getattr(part, "limit", getattr(part, "high", float("nan")))
    return Measure(name, float(figures[first]), float(limit), judge(name, figures), figures)


def coverage(positions: np.ndarray, triangles: np.ndarray, cell: float = 0.004) -> float:
    """Area [m^2] the cloth covers on the table: its triangles projected on xy, rasterised."""
    xy = positions[:, :2]
    lo = xy.min(axis=0) - 2 * cell
    size = np.ceil((xy.max(axis=0) - lo) / cell).astype(int) + 4
    return float(silhouette(xy, triangles, lo, (size[1], size[0]), cell).sum() * cell * cell)


@dataclass(frozen=True)
class FoldGoal:
    """A fold measure's goal on the table (n, 3) [m], its left-right mirror, measured vertices."""

    goal: np.ndarray
    mirror: np.ndarray
    measured: np.ndarray


_GOALS: dict[int, tuple[BuiltObject, dict[str, FoldGoal]]] = {}


def fold_goal(built: BuiltObject, name: str) -> FoldGoal:
    """The goal of fold measure ``name`` for ``built`` (cached per built object).

    Raises:
        KeyError: ``name`` is not a fold step of this object.
    """
    cached = _GOALS.get(id(built))
    if cached is None or cached[0] is not built:
        steps = FOLD_STEPS.get(built.odef.name, ())
        goals: list[StepGoal] = build_goals(
            built.flat_uv, built.regions, built.keypoints, steps, built.flat_heights
        )
        table = {}
        for g in goals:
            mirror = g.uvh * [-1.0, 1.0, 1.0]  # left and right swapped (u -> -u)
            measured = np.arange(len(g.uvh)) if g.measure == "final_fold" else g.moved
            table[g.measure] = FoldGoal(
                goal_configuration(g.uvh, built.flat_uv, built.rest),
                goal_configuration(mirror, built.flat_uv, built.rest),
                measured,
            )
        cached = _GOALS[id(built)] = (built, table)
    return cached[1][name]


def _flat_area(built: BuiltObject) -> float:
    return mesh_area(built.flat_uv, built.mesh.front_triangles)  # a two-layer outline once


def fold_measure(name: str, m: MeasureInput) -> Measure:
    """Fold step ``name`` judged against its goal: error and silhouette IoU (module doc)."""
    goal = fold_goal(m.built, name)
    fit = align(m.positions, goal.goal, _flat_area(m.built), goal.mirror)
    tris = m.built.mesh.triangles
    figures = {
        "error": fit.error,
        "region_error": fit.region_error(goal.measured),
        "iou": silhouette_iou(fit.aligned, fit.goal, tris),
        "coverage": coverage(m.positions, tris) / coverage(_flat3(m.built), tris),
        "inliers": fit.inliers,
        "mirrored": float(fit.mirrored),
    }
    if name == "final_fold":
        figures.update(_band_check(m, figures["coverage"]))
    return _measure(name, figures)


def _flat3(built: BuiltObject) -> np.ndarray:
    return np.column_stack([built.flat_uv, np.zeros(len(built.flat_uv))])


def _band_check(m: MeasureInput, ratio: float) -> dict[str, float]:
    """The former final-fold check, reported only: coverage band and fold-pair distances.

    UniGarmentManip's test (final/flat coverage inside the object's band, mean keypoint pair
    distance / flat length < 0.3): a crumple can pass it, hence no longer the criterion.
    """
    odef, kp = m.built.odef, m.built.keypoints
    dists = []
    for a, b in odef.fold_pairs:
        goal = m.positions[[kp[b]], :2] if b in kp else _pts(m, b)[:, :2]
        dists.append(float(np.linalg.norm(goal - m.positions[kp[a], :2], axis=1).min()))
    reduce = np.max if odef.fold_pairs_each else np.mean
    keypoint = float(reduce(dists) / (odef.extent[1] * m.scale)) if dists else 0.0
    lo, hi = odef.coverage_band
    return {"keypoint": keypoint, "band_pass": float(lo <= ratio <= hi and keypoint < 0.3)}


def tissue_pulled(m: MeasureInput) -> Measure:
    """Fraction of tissue vertices out of the box volume."""
    b, (x0, y0) = TISSUE_BOX, m.box_centre
    p = m.positions
    inside = (
        (np.abs(p[:, 0] - x0) < b["half_x"])
        & (np.abs(p[:, 1] - y0) < b["half_y"])
        & (p[:, 2] < b["height"])
    )
    return _measure("tissue_pulled", {"out_of_box": float(1.0 - inside.mean())})


def curtains_pulled(m: MeasureInput) -> Measure:
    """Fraction of the window (the hung curtain's y span) no longer covered."""
    rest_y, now_y = m.built.rest[:, 1], m.positions[:, 1]
    width = float(np.ptp(rest_y))
    overlap = max(0.0, min(now_y.max(), rest_y.max()) - max(now_y.min(), rest_y.min()))
    shift = np.zeros(1) if m.ring_shift is None else np.asarray(m.ring_shift)
    return _measure(
        "curtains_pulled",
        {
            "opened": float(1.0 - overlap / width),
            "ring_mean_shift": float(shift.mean()),
            "span": float(np.ptp(now_y)),
        },
    )


def lifted(m: MeasureInput) -> Measure:
    """Fraction of vertices higher than 2 cm above the table (picked or hung)."""
    return _measure("lifted", {"lifted": float((m.positions[:, 2] > 0.02).mean())})


def rolled(m: MeasureInput) -> Measure:
    """Extent of the tie along its flat axis / flat length."""
    rest = m.built.rest[:, :2]
    axis = rest[m.built.regions["narrow_end"]].mean(0) - rest[m.built.regions["wide_end"]].mean(0)
    axis /= np.linalg.norm(axis)
    extent = float(np.ptp(m.positions[:, :2] @ axis) / np.ptp(rest @ axis))
    return _measure("rolled", {"extent": extent})


def _fold(name: str) -> Callable[[MeasureInput], Measure]:
    def measure(m: MeasureInput) -> Measure:
        return fold_measure(name, m)

    measure.__name__ = name
    measure.__doc__ = f"Fold step ``{name}`` against its goal: {CRITERIA[name].text()}."
    return measure


MEASURES: dict[str, Callable[[MeasureInput], Measure]] = {
    **{
        n: _fold(n)
        for n in ("hood_folded", "sleeves_at_center", "cuffs_at_hem", "legs_folded", "final_fold")
    },
    "tissue_pulled": tissue_pulled,
    "curtains_pulled": curtains_pulled,
    "lifted": lifted,
    "rolled": rolled,
}
for _name, _fn in MEASURES.items():  # each docstring ends with the criterion it is judged by
    if "Fold step" not in (_fn.__doc__ or ""):
        _fn.__doc__ = f"{_fn.__doc__} Passes when {CRITERIA[_name].text()}."


def compute(name: str, m: MeasureInput) -> Measure:
    """Run measure ``name`` on ``m``."""
    return MEASURES[name](m)
