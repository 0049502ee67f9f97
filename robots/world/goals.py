"""Goal configurations of the fold steps, built analytically from the flat mesh.

A fold step is one or two moves, each taking a pick point (a keypoint, or a region's centroid) onto
a place point, as the tree's pick-and-place does. A move's fold line is the perpendicular
bisector of its pick and place points: the vertices on the pick side are reflected across it,
``p' = p - 2((p - o) . n) n``, and land upside down (a folded stack flips) one layer thickness
above the cloth they land on. Steps compose: each starts from the goal of the step before (hood
onto the body, sleeves in, then shoulders to hem), so a later fold carries the earlier layers.

The steps per object, and the measure that checks each, are :data:`FOLD_STEPS`; ``final_fold``
is the goal after the last step. Goals are built in the flat frame (u across, v along) and
placed on the table like the flat cloth (:func:`goal_configuration`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "FOLD_STEPS",
    "FoldMove",
    "FoldStep",
    "StepGoal",
    "build_goals",
    "goal_configuration",
    "on_table",
]

LAYER = 0.006  # [m] one cloth layer: twice the flex vertex radius (robots.world.build.RADIUS)


@dataclass(frozen=True)
class FoldMove:
    """One arm's move of a fold step, in the flat frame.

    Attributes:
        pick: a keypoint or a region (its centroid) that is picked.
        place: the region it is placed on (its centroid, unless overridden below).
        u: the place point's u: ``None`` the region centroid's, ``"pick"`` the pick point's, a
            number: that fraction of the place region's half-width, on the pick's side.
        v: the place point's v: ``None`` the region centroid's, ``"pick"`` the pick point's,
            ``"top"`` the place region's top (a dress's strap laid on the centre line's upper
            end, where the skill lays it: the band's point nearest the strap).
        keep: a region that stays put although it lies on the pick side (a T-shirt's body when
            its sleeve folds in: an arm laying the cuff at the centre folds the sleeve along
            the shoulder, it does not fold the body's side along the bisector).
        above: only vertices above this fraction of the flat length fold (a strap laid in
            folds the top of a dress, not the skirt below it on the same side).
    """

    pick: str
    place: str
    u: float | str | None = None
    v: str | None = None
    keep: str | None = None
    above: float | None = None


@dataclass(frozen=True)
class FoldStep:
    """A fold step: the measure that checks it and the moves that make it.

    ``edge``: the two moves carry one edge (a top's shoulders onto its hem), so both share one
    fold line: each pick moves by the mean displacement less its part along the edge (the
    edge laid straight across itself, as ``tracer_bt.skills.motions.edge_places`` moves it).
    Each move's own bisector would tilt the fold by the mesh's small left-right asymmetry
    (a short T-shirt's shoulders lie 1.6 cm off symmetric: a line tilted 4.3 degrees, its folded
    half turned 8.6 degrees), a fold no neat two-arm fold makes.
    """

    measure: str
    moves: tuple[FoldMove, ...]
    edge: bool = False


def _pair(pick: str, place: str, **kw: float | str | None) -> tuple[FoldMove, FoldMove]:
    """The move of both arms: ``left_*`` / ``*_left`` names and their right twins."""

    def right(name: str) -> str:
        return name.replace("left", "right")

    return FoldMove(pick, place, **kw), FoldMove(right(pick), right(place), **kw)


_TOP_FINAL = FoldStep("final_fold", _pair("shoulder_left", "hem_left"), edge=True)
_STRAP_FINAL = FoldStep("final_fold", _pair("left_strap", "hem", u="pick"))
_HOOD = FoldStep("hood_folded", (FoldMove("hood_tip", "put_hood"),))

#: The fold steps of each object, in the order its tree folds them.
FOLD_STEPS: dict[str, tuple[FoldStep, ...]] = {
    "towel": (FoldStep("final_fold", _pair("far_left", "near_left")),),
    "cloth_hat": (
        _HOOD,
        FoldStep("cuffs_at_hem", _pair("left_cuff", "hem", u=0.5, keep="body")),
        _TOP_FINAL,
    ),
    "long_T-shirt": (
        FoldStep("cuffs_at_hem", _pair("left_cuff", "hem", u=0.5, keep="body")),
        _TOP_FINAL,
    ),
    "short_T-shirt": (
        # the cuff laid on the body half way to the centre line: the sleeve folds along its
        # seam (the side line), where two arms laying both cuffs at once can put it
        FoldStep("sleeves_at_center", _pair("left_cuff", "body", u=0.5, v="pick", keep="body")),
        _TOP_FINAL,
    ),
    "cloth_sleeveless": (
        FoldStep("sleeves_at_center", _pair("left_strap", "strap_center", u=0.5, above=0.6)),
        _STRAP_FINAL,
    ),
    "dress": (
        # each strap onto the upper end of the centre line, folding the top fifth (straight
        # across at the strap's height, the top 40 %, folded the whole bodice side: a fold a
        # strap carried there cannot make, a neat scripted fold measured region error 0.227)
        FoldStep(
            "sleeves_at_center", _pair("left_strap", "body_center", u=0.5, v="top", above=0.8)
        ),
        _STRAP_FINAL,
    ),
    "pants": (
        FoldStep("legs_folded", _pair("leg_left", "waist_left", u="pick")),
        FoldStep("final_fold", ()),  # the leg fold is the half fold
    ),
    "shorts": (FoldStep("final_fold", _pair("waist_left", "leg_left", u="pick")),),
}


@dataclass(frozen=True)
class StepGoal:
    """The goal after one step: flat-frame positions (n, 3) [m] and the vertices the step moved."""

    measure: str
    uvh: np.ndarray  # (u, v, height above the flat cloth)
    moved: np.ndarray  # indices of the vertices this step folded
    places: tuple[tuple[str, np.ndarray], ...] = ()  # (pick name, flat place point (2,)) a move


def _point(uvh: np.ndarray, name: str, regions: dict, keypoints: dict) -> np.ndarray:
    if name in keypoints:
        return uvh[keypoints[name], :2]
    return uvh[regions[name], :2].mean(axis=0)


def _place(move: FoldMove, uvh: np.ndarray, pick: np.ndarray, regions: dict, keypoints: dict):
    place = _point(uvh, move.place, regions, keypoints).copy()
    if move.u == "pick":
        place[0] = pick[0]
    elif move.u is not None:
        half = np.abs(uvh[regions[move.place], 0] - place[0]).max()
        place[0] += np.sign(pick[0] - place[0]) * float(move.u) * half
    if move.v == "pick":
        place[1] = pick[1]
    elif move.v == "top":
        place[1] = uvh[regions[move.place], 1].max()
    return place


def _edge_places(picks: list[np.ndarray], places: list[np.ndarray]) -> list[np.ndarray]:
    """Places of two picks on one edge moved by one shift across it (``FoldStep.edge``)."""
    shift = np.mean([q - p for p, q in zip(picks, places)], axis=0)
    edge = picks[1] - picks[0]
    if np.linalg.norm(edge) > 0:
        along = edge / np.linalg.norm(edge)
        shift = shift - (shift @ along) * along
    return [p + shift for p in picks]


def _landed_heights(before: np.ndarray, landed: np.ndarray, folded: np.ndarray) -> np.ndarray:
    """Heights of folded vertices: upside down, one layer above what they land on.

    The folded stack flips (its top layer lands lowest); it rests one layer above the highest
    cloth that stayed within about 2 cm of where each vertex lands (on the table if none).
    """
    flipped = before[folded, 2].max() - before[folded, 2]
    stay = before[~folded]
    if not len(stay):
        return flipped
    cell = 0.02
    keys = {}
    for (i, j), z in zip(np.floor(stay[:, :2] / cell).astype(int).tolist(), stay[:, 2]):
        keys[(i, j)] = max(keys.get((i, j), 0.0), z)
    base = np.zeros(len(landed))
    for k, (i, j) in enumerate(np.floor(landed / cell).astype(int).tolist()):
        near = [keys.get((i + a, j + b)) for a in (-1, 0, 1) for b in (-1, 0, 1)]
        base[k] = max((z for z in near if z is not None), default=-LAYER)
    return base + LAYER + flipped


def build_goals(
    flat_uv: np.ndarray,
    regions: dict,
    keypoints: dict,
    steps: tuple[FoldStep, ...],
    heights: np.ndarray | None = None,
) -> list[StepGoal]:
    """The goal after each step, from the flat (scaled) mesh ``flat_uv`` (n, 2) [m].

    ``heights`` (n,) [m]: each vertex's flat height over the lowest layer (a two-layer
    garment's front lies a gap above its back; a folded part flips, its back landing on top).
    """
    uvh = np.column_stack([flat_uv, np.zeros(len(flat_uv)) if heights is None else heights])
    out = []
    for step in steps:
        before = uvh.copy()
        folded = np.zeros(len(uvh), bool)
        places = []
        picks = [_point(before, m.pick, regions, keypoints) for m in step.moves]
        targets = [_place(m, before, p, regions, keypoints) for m, p in zip(step.moves, picks)]
        if step.edge and len(picks) == 2:
            targets = _edge_places(picks, targets)
        for move, pick, place in zip(step.moves, picks, targets):
            n = (pick - place) / np.linalg.norm(pick - place)
            o = 0.5 * (pick + place)
            side = ((before[:, :2] - o) @ n > 0) & ~folded
            if move.keep is not None:
                side[regions[move.keep]] = False
            if move.above is not None:
                v = flat_uv[:, 1]
                side &= v >= v.min() + move.above * np.ptp(v)
            d = (before[side, :2] - o) @ n
            uvh[side, :2] = before[side, :2] - 2 * d[:, None] * n
            folded |= side
            places.append((move.pick, place))
        if folded.any():
            uvh[folded, 2] = _landed_heights(before, uvh[folded, :2], folded)
        out.append(StepGoal(step.measure, uvh.copy(), np.flatnonzero(folded), tuple(places)))
    return out


def on_table(uv: np.ndarray, flat_uv: np.ndarray, rest: np.ndarray) -> np.ndarray:
    """Flat-frame points (k, 2) on the table (k, 2) [m], where the flat cloth ``rest`` lies.

    The flat frame maps to the table by the affine map that takes ``flat_uv`` onto ``rest``'s xy
    (a rotation with the frame's handedness flip, and a shift).
    """
    design = np.column_stack([flat_uv, np.ones(len(flat_uv))])
    affine, *_ = np.linalg.lstsq(design, rest[:, :2], rcond=None)
    return np.column_stack([uv, np.ones(len(uv))]) @ affine


def goal_configuration(uvh: np.ndarray, flat_uv: np.ndarray, rest: np.ndarray) -> np.ndarray:
    """Flat-frame goal (n, 3) placed on the table (:func:`on_table`).

    Heights add to the lowest rest height (where a flat sheet, or a two-layer garment's back,
    lies).
    """
    return np.column_stack([on_table(uvh[:, :2], flat_uv, rest), rest[:, 2].min() + uvh[:, 2]])
