"""Tops: hoodie (``cloth_hat``), long and short T-shirts, sleeveless top, dress.

All share one parametric outline (hem at v = 0, shoulder line at v = L) so that the regions mean
the same thing on each: cuffs are the last few centimetres of a sleeve, the hem is the bottom band,
the centre line is the band |u| < 3.5 cm that ``put_center`` targets. Sizes are children's (a
hoodie of chest width 0.30 m spans 0.64 m with its sleeves out) so that the flat garment fits the
cell's object area, x in [0.22, 0.78], y in [-0.5, 0.5].
"""

from __future__ import annotations

import numpy as np
from tracer_bt.robots.world.objects.base import ObjectDef, band_u, box, disc

from tracer_bt.vocabulary import object_spec

__all__ = ["hoodie", "long_tshirt", "short_tshirt", "sleeveless", "dress"]


def _arc(cu: float, cv: float, ru: float, rv: float, a0: float, a1: float, n: int) -> list:
    t = np.linspace(np.radians(a0), np.radians(a1), n)
    return [(cu + ru * np.cos(a), cv + rv * np.sin(a)) for a in t]


def _top_outline(
    width: float,
    length: float,
    neck: float,
    sleeve: float,
    armhole: float,
    angle_deg: float,
    hood: tuple[float, float] | None = None,
    strap: float | None = None,
    hem: float | None = None,
) -> tuple[np.ndarray, tuple[bool, ...]]:
    """CCW outline: hem, left side, left sleeve (or armhole), neck or hood, right side mirrored.

    Returns the outline and its seams (``ObjectDef.seams``): the sides, the sleeves' under and
    upper edges, the shoulders, the straps' tops and the hood's rim are sewn; the hem, the
    cuffs, the neckline and the armholes are open.
    """
    w2, hem2 = width / 2, (hem if hem is not None else width) / 2
    d = np.array([np.cos(np.radians(angle_deg)), -np.sin(np.radians(angle_deg))])
    left: list = [(hem2, 0.0)]
    armpit = np.array([w2, length - armhole])
    if strap is None:
        shoulder = np.array([w2, length])
        left += [tuple(armpit), tuple(armpit + d * sleeve), tuple(shoulder + d * sleeve)]
        left += [tuple(shoulder)]
        left += [(neck / 2, length)]
        sewn = [True, True, False, True, True]  # side, under the sleeve, cuff, top, shoulder
    else:  # sleeveless: armhole curves in to a strap of width ``strap``
        outer = neck / 2 + strap
        left += [tuple(armpit)]
        arc = _arc(outer + (w2 - outer), length, w2 - outer, armhole, -90, -180, 6)[1:-1]
        left += arc
        left += [(outer, length), (neck / 2, length)]
        sewn = [True] + [False] * (len(arc) + 1) + [True]  # side, armhole, strap top
    if hood is None:
        neck_dip = _arc(0.0, length, neck / 2, 0.06 if strap else 0.035, 0, -180, 9)[1:-1]
        top = neck_dip
    else:
        hw, hh = hood
        top = [(hw / 2, length + 0.35 * hh)]
        top += _arc(0.0, length + 0.35 * hh, hw / 2, 0.65 * hh, 0, 180, 11)[1:-1]
        top += [(-hw / 2, length + 0.35 * hh)]
    right = [(-u, v) for u, v in reversed(left)]
    hood_sewn = hood is not None  # the hood's rim is sewn (a pocket); a neckline is open
    seams = sewn + [hood_sewn] * len(top) + [hood_sewn] + sewn[::-1] + [False]  # hem last
    return np.array(left + top + right), tuple(seams)


def _top(
    name: str,
    *,
    width: float,
    length: float,
    neck: float,
    sleeve: float,
    armhole: float,
    angle: float,
    hood: tuple[float, float] | None = None,
    strap: float | None = None,
    hem: float | None = None,
    spacing: float = 0.026,
    strap_target: str = "strap_center",
) -> ObjectDef:
    outline, seams = _top_outline(width, length, neck, sleeve, armhole, angle, hood, strap, hem)
    d = np.array([np.cos(np.radians(angle)), -np.sin(np.radians(angle))])
    w2, hem2 = width / 2, (hem if hem is not None else width) / 2
    cuff_centre = np.array([w2, length - armhole / 2]) + d * sleeve
    cuff_r = 0.5 * armhole
    regions = {
        "hem": box(-hem2, hem2, -0.01, 0.04),
        "body_center": band_u(0.035, 0.05, length - 0.03),
        "collar": box(-neck / 2 - 0.02, neck / 2 + 0.02, length - 0.07, length + 0.01),
        "body": box(-w2, w2, -0.01, length),
        "hem_center": box(-0.06, 0.06, -0.01, 0.05),
    }
    keypoints = {
        "hem_left": (hem2 - 0.01, 0.01),
        "hem_right": (-hem2 + 0.01, 0.01),
    }
    facts = object_spec(name).facts()  # hood, sleeve length: the vocabulary's
    if strap is None:
        sh = np.array([w2 - 0.02, length - 0.02])
        regions["left_shoulder"] = disc(sh[0], sh[1], 0.04)
        regions["right_shoulder"] = disc(-sh[0], sh[1], 0.04)
        regions["left_cuff"] = disc(*cuff_centre, cuff_r)
        regions["right_cuff"] = disc(-cuff_centre[0], cuff_centre[1], cuff_r)
        keypoints.update(
            shoulder_left=tuple(sh),
            shoulder_right=(-sh[0], sh[1]),
            cuff_left=tuple(cuff_centre),
            cuff_right=(-cuff_centre[0], cuff_centre[1]),
        )
    else:
        su = neck / 2 + strap / 2
        regions["left_strap"] = disc(su, length - 0.01, 0.035)
        regions["right_strap"] = disc(-su, length - 0.01, 0.035)
        regions["left_shoulder"] = regions["left_strap"]
        regions["right_shoulder"] = regions["right_strap"]
        keypoints.update(
            shoulder_left=(su, length - 0.01),
            shoulder_right=(-su, length - 0.01),
            neck=(0.0, length - 0.07),  # bottom of the neck dip (0.06 deep)
        )
        # Straps go in to the top of the centre line (below the neck dip), so the top edge stays
        # together for the shoulder-to-hem fold; the whole centre line put them mid-body
        # (a diagonal drag that left the neckline unfolded). Wider than tall: two arms split it
        # left / right.
        regions["strap_center"] = box(-0.07, 0.07, length - 0.14, length - 0.07)
    shoulders = ("left_shoulder", "right_shoulder")
    affordances = {
        "grasp_shoulder": shoulders,
        "put_hem": ("hem",),
        "put_center": ("body_center",) if strap is None else (strap_target,),
        "pick": shoulders,
        "place": ("hem",),
    }
    measures = ["final_fold"]
    if hood:
        hw, hh = hood
        top_v = length + hh
        regions["hood"] = box(-hw / 2, hw / 2, length + 0.01, top_v + 0.01)
        regions["hood_tip"] = disc(0.0, top_v - 0.025, 0.05)
        regions["put_hood"] = band_u(0.06, length - 0.16, length - 0.04)
        affordances["grasp_hat"] = ("hood_tip",)
        affordances["place"] = ("put_hood",)
        measures.insert(0, "hood_folded")
    if strap is None:
        affordances["grasp_sleeve"] = ("left_cuff", "right_cuff")
        measures.insert(-1, "cuffs_at_hem" if facts["sleeve"] == "long" else "sleeves_at_center")
    else:
        affordances["grasp_strap"] = ("left_strap", "right_strap")
        measures.insert(-1, "sleeves_at_center")
    return ObjectDef(
        name=name,
        rings=(outline,),
        spacing=spacing,
        regions=regions,
        affordances=affordances,
        keypoints=keypoints,
        facts=facts,
        measures=tuple(measures),
        # Straps folded onto the centre line land on the hem's middle, not its corners; the neck
        # must come down with them (straps dragged down the centre line alone leave it on top).
        fold_pairs=(
            (("shoulder_left", "hem_left"), ("shoulder_right", "hem_right"))
            if strap is None
            else (("shoulder_left", "hem"), ("shoulder_right", "hem"), ("neck", "hem"))
        ),
        fold_pairs_each=strap is not None,
        coverage_band=(0.12, 0.62),
        mass=0.12,
        seams=seams,
    )


def hoodie() -> ObjectDef:
    """``cloth_hat``: a child's hoodie, long sleeves at 45 deg, hood above the neck."""
    return _top(
        "cloth_hat",
        width=0.30,
        length=0.29,
        neck=0.12,
        sleeve=0.24,
        armhole=0.11,
        angle=45,
        hood=(0.18, 0.17),
        spacing=0.028,
    )


def long_tshirt() -> ObjectDef:
    """``long_T-shirt``: long sleeves at 45 deg."""
    return _top(
        "long_T-shirt",
        width=0.30,
        length=0.32,
        neck=0.12,
        sleeve=0.24,
        armhole=0.11,
        angle=45,
        spacing=0.028,
    )


def short_tshirt() -> ObjectDef:
    """``short_T-shirt``: short sleeves at 25 deg."""
    return _top(
        "short_T-shirt",
        width=0.32,
        length=0.36,
        neck=0.12,
        sleeve=0.09,
        armhole=0.11,
        angle=25,
    )


def sleeveless() -> ObjectDef:
    """``cloth_sleeveless``: a tank top with 4 cm straps."""
    return _top(
        "cloth_sleeveless",
        width=0.30,
        length=0.38,
        neck=0.12,
        sleeve=0.0,
        armhole=0.12,
        angle=0,
        strap=0.04,
    )


def dress() -> ObjectDef:
    """``dress``: a sleeveless bodice flaring to a 0.40 m hem."""
    return _top(
        "dress",
        width=0.26,
        length=0.46,
        neck=0.11,
        sleeve=0.0,
        armhole=0.11,
        angle=0,
        strap=0.035,
        hem=0.40,
        spacing=0.03,
        # its straps are 14.5 cm apart: two palms on their own sides of strap_center stop
        # 3 cm short of the centre line (sleeves_at_center 0.20, measured); the whole centre
        # line, split top / bottom, brings one strap across it
        strap_target="body_center",
    )
