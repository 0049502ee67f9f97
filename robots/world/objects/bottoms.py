"""Bottoms: pants and shorts, waist band at v = L, leg ends at v = 0.

``put_pantslegs`` is the waist end, where the secondary leg fold of long pants lands the leg
ends (legs folded up to the waist); ``grasp_pantswaist`` is the waist band's corners.

The canonical fold of either is legs onto waist, in half (``final_fold``: coverage band and leg
end to waist corner pairs). Long pants reach it with their leg fold, so their finalization
feedback ends ``met``; shorts reach it with the finalization's waist-to-legs fold.
"""

from __future__ import annotations

import numpy as np
from tracer_bt.robots.world.objects.base import ObjectDef, box, disc

from tracer_bt.vocabulary import object_spec

__all__ = ["pants", "shorts"]


def _bottoms(
    name: str, *, waist: float, length: float, crotch: float, leg: float, gap: float, spacing: float
) -> ObjectDef:
    w2, outer = waist / 2, gap / 2 + leg
    outline = np.array(
        [
            (-outer, 0.0),
            (-gap / 2, 0.0),
            (0.0, length - crotch),
            (gap / 2, 0.0),
            (outer, 0.0),
            (w2, length),
            (-w2, length),
        ]
    )
    end_u = gap / 2 + leg / 2
    regions = {
        "waist": box(-w2, w2, length - 0.04, length + 0.01),
        "left_waist": disc(w2 - 0.03, length - 0.02, 0.045),
        "right_waist": disc(-w2 + 0.03, length - 0.02, 0.045),
        "left_leg_end": box(gap / 2, outer + 0.01, -0.01, 0.055),
        "right_leg_end": box(-outer - 0.01, -gap / 2, -0.01, 0.055),
        "crotch": disc(0.0, length - crotch + 0.02, 0.04),
        "waist_band": box(-w2, w2, length - 0.07, length + 0.01),
    }
    legs = ("left_leg_end", "right_leg_end")
    long = length - crotch > 0.2
    affordances = {
        "grasp_pantswaist": ("left_waist", "right_waist"),
        "pick": legs,
        "put_pantslegs": ("waist_band",),
        # the leg ends, not the crotch: placing them at the crotch folded the legs already, so the
        # leg fold was skipped and the final fold crumpled (the trees flatten with `flatten`)
        "place": legs,
        "put_hem": legs,
    }
    keypoints = {
        "waist_left": (w2 - 0.02, length - 0.01),
        "waist_right": (-w2 + 0.02, length - 0.01),
        "leg_left": (end_u, 0.01),
        "leg_right": (-end_u, 0.01),
    }
    measures = ("legs_folded", "final_fold") if long else ("final_fold",)
    return ObjectDef(
        name=name,
        rings=(outline,),
        spacing=spacing,
        regions=regions,
        affordances=affordances,
        keypoints=keypoints,
        facts=object_spec(name).facts(),
        measures=measures,
        fold_pairs=(("leg_left", "waist_left"), ("leg_right", "waist_right")),
        coverage_band=(0.25, 0.65) if long else (0.3, 0.7),
        mass=0.15,
        # leg end, inseam to the crotch and back down, leg end, outer side, waist, outer side
        seams=(False, True, True, False, True, False, True),
    )


def pants() -> ObjectDef:
    """``pants``: child's trousers, 0.46 m long, 0.30 m waist."""
    return _bottoms(
        "pants", waist=0.30, length=0.46, crotch=0.16, leg=0.13, gap=0.04, spacing=0.028
    )


def shorts() -> ObjectDef:
    """``shorts``: 0.26 m long, 0.32 m waist."""
    return _bottoms(
        "shorts", waist=0.32, length=0.26, crotch=0.15, leg=0.15, gap=0.03, spacing=0.025
    )
