"""The measures of an object's state that trees check and tasks succeed by, with their criteria.

Each measure has exactly one :data:`Criterion` here, pure data: a :class:`Bound` on one figure
(``error < 0.1``), a :class:`Band` (``0.25 <= coverage <= 0.7``) or an :class:`AllOf` of them.
The world computes the figures (``tracer_bt.robots.world.measures``); the comparison
(:func:`judge`), the line a run prints (:func:`verdict_line`) and the measures' documentation
(:func:`describe`) all come from the criterion, so what is printed is what was compared.

The fold measures compare the cloth with the analytic goal of the fold step (the step's folding
region reflected across its fold line, one layer up): ``error`` is the mean vertex distance to
the goal after a rigid alignment in the table plane, divided by the square root of the flat
area; ``iou`` is the top-down silhouette overlap with the goal's. The thresholds are justified
with measured neat and crumpled values in docs/world.md ("Measures and success").
"""

from __future__ import annotations

import operator
from collections.abc import Mapping
from dataclasses import dataclass

__all__ = [
    "AllOf",
    "Band",
    "Bound",
    "CRITERIA",
    "Criterion",
    "FOLD_ERROR_MAX",
    "FOLD_IOU_MIN",
    "FOLD_REGION_ERROR_MAX",
    "MEASURE_NAMES",
    "describe",
    "judge",
    "verdict_line",
]

_OPS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge}


@dataclass(frozen=True)
class Bound:
    """``figure op limit``, e.g. ``Bound("error", "<", 0.1)``."""

    figure: str
    op: str
    limit: float

    def __post_init__(self) -> None:
        if self.op not in _OPS:
            raise ValueError(f"Bound op must be one of {', '.join(_OPS)}, got {self.op!r}")

    def holds(self, figures: Mapping[str, float]) -> bool:
        """Whether the figure satisfies the bound."""
        return bool(_OPS[self.op](figures[self.figure], self.limit))

    def text(self, figures: Mapping[str, float] | None = None) -> str:
        """``error < 0.1``, or with figures ``error 0.043 < 0.1``."""
        got = "" if figures is None else f" {figures[self.figure]:.4g}"
        return f"{self.figure}{got} {self.op} {self.limit:g}"

    @property
    def figures(self) -> tuple[str, ...]:
        """The figures the bound reads."""
        return (self.figure,)


@dataclass(frozen=True)
class Band:
    """``low <= figure <= high``."""

    figure: str
    low: float
    high: float

    def holds(self, figures: Mapping[str, float]) -> bool:
        """Whether the figure lies inside the band (ends included)."""
        return bool(self.low <= figures[self.figure] <= self.high)

    def text(self, figures: Mapping[str, float] | None = None) -> str:
        """``0.25 <= coverage <= 0.7``, with figures ``coverage 0.26 in [0.25, 0.7]``."""
        if figures is None:
            return f"{self.low:g} <= {self.figure} <= {self.high:g}"
        return f"{self.figure} {figures[self.figure]:.4g} in [{self.low:g}, {self.high:g}]"

    @property
    def figures(self) -> tuple[str, ...]:
        """The figures the band reads."""
        return (self.figure,)


@dataclass(frozen=True)
class AllOf:
    """Every part holds (a compound criterion)."""

    parts: tuple[Bound | Band, ...]

    def holds(self, figures: Mapping[str, float]) -> bool:
        """Whether every part holds."""
        return all(p.holds(figures) for p in self.parts)

    def text(self, figures: Mapping[str, float] | None = None) -> str:
        """The parts joined by ``and``."""
        return " and ".join(p.text(figures) for p in self.parts)

    @property
    def figures(self) -> tuple[str, ...]:
        """The figures the parts read, in order."""
        return tuple(f for p in self.parts for f in p.figures)


Criterion = Bound | Band | AllOf

#: Goal-aligned fold error (mean vertex distance / sqrt(flat area)) a fold step must stay under.
#: Cloth Funnels uses 0.10 with ICP; ours is the same figure (docs/world.md: neat scripted folds
#: measure 0.01-0.06, crumples 0.15-0.5).
FOLD_ERROR_MAX = 0.1
#: Top-down silhouette IoU with the goal's a fold step must reach (agent-arena's garment tasks).
FOLD_IOU_MIN = 0.8

#: The same error over the vertices an intermediate step folds (a hood is a tenth of a hoodie).
FOLD_REGION_ERROR_MAX = 0.15

_FOLD = AllOf((Bound("error", "<", FOLD_ERROR_MAX), Bound("iou", ">=", FOLD_IOU_MIN)))
_STEP = AllOf(
    (
        Bound("error", "<", FOLD_ERROR_MAX),
        Bound("region_error", "<", FOLD_REGION_ERROR_MAX),
        Bound("iou", ">=", FOLD_IOU_MIN),
    )
)

#: The one criterion of every measure a tree's ``task.success`` or a ``check`` may name.
CRITERIA: dict[str, Criterion] = {
    "hood_folded": _STEP,
    "sleeves_at_center": _STEP,
    "cuffs_at_hem": _STEP,
    "legs_folded": _STEP,
    "final_fold": _FOLD,
    "tissue_pulled": Bound("out_of_box", ">=", 0.95),
    "curtains_pulled": Bound("opened", ">=", 0.35),
    "lifted": Bound("lifted", ">=", 0.9),
    "rolled": Bound("extent", "<", 0.6),
}

#: Every measure a tree's ``task.success`` or a ``check`` may name.
MEASURE_NAMES: tuple[str, ...] = tuple(CRITERIA)


def judge(name: str, figures: Mapping[str, float]) -> bool:
    """Whether the figures of measure ``name`` meet its criterion."""
    return CRITERIA[name].holds(figures)


def verdict_line(name: str, figures: Mapping[str, float], passed: bool) -> str:
    """``final_fold: error 0.043 < 0.1 and iou 0.86 >= 0.8: pass`` (the line a run prints).

    A part that failed is marked ``(fails)`` so the line never reads as a contradiction.
    """
    criterion = CRITERIA[name]
    parts = criterion.parts if isinstance(criterion, AllOf) else (criterion,)
    text = " and ".join(p.text(figures) + ("" if p.holds(figures) else " (fails)") for p in parts)
    return f"{name}: {text}: {'pass' if passed else 'FAIL'}"


def describe() -> str:
    """One line per measure with its criterion (for docs and ``--help`` texts)."""
    return "\n".join(f"- ``{n}``: {c.text()}" for n, c in CRITERIA.items())
