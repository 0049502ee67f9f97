"""Objects with a fixture: a tissue standing in its box, a curtain hanging from rings on a rod.

The fixtures themselves (box walls, rod, sliding rings) are rigid and are added by
``tracer_bt.robots.world.build``; this module holds only the cloth and its semantics.
"""

from __future__ import annotations

import numpy as np
from tracer_bt.robots.world.objects.base import ObjectDef, box

from tracer_bt.vocabulary import object_spec

__all__ = ["tissue", "curtains", "TISSUE_BOX", "CURTAIN_ROD"]

# Tissue box: outer half sizes (x, y) and height [m]; the slot is the inner gap along x.
TISSUE_BOX = {"half_x": 0.05, "half_y": 0.11, "height": 0.08, "wall": 0.005, "slot": 0.012}
# Curtain rod: height of the rod above the table [m] and distance along x of the rod.
CURTAIN_ROD = {"height": 0.36, "x": 0.58}


def tissue() -> ObjectDef:
    """``tissue``: a 0.14 x 0.15 m sheet standing in a box slot, 7 cm of tip above the box."""
    w2, h = 0.07, 0.15
    outline = np.array([(-w2, 0.0), (w2, 0.0), (w2, h), (-w2, h)])
    regions = {"tip": box(-w2, w2, h - 0.035, h + 0.01), "sheet": box(-w2, w2, 0.0, h)}
    return ObjectDef(
        name="tissue",
        rings=(outline,),
        spacing=0.018,
        regions=regions,
        affordances={"pull_out": ("tip",), "pick": ("tip",)},
        facts=object_spec("tissue").facts(),
        measures=("tissue_pulled",),
        mass=0.01,
        scale_range=(0.95, 1.05),
        mount="box",
    )


def curtains() -> ObjectDef:
    """``curtains``: a 0.32 m wide, 0.26 m drop curtain; ``pull`` = its free (right) edge."""
    w2, h = 0.16, 0.26
    outline = np.array([(-w2, 0.0), (w2, 0.0), (w2, h), (-w2, h)])
    regions = {
        "leading_edge": box(-w2 - 0.01, -w2 + 0.035, h - 0.09, h - 0.02),
        "top": box(-w2, w2, h - 0.005, h + 0.01),
    }
    return ObjectDef(
        name="curtains",
        rings=(outline,),
        spacing=0.024,
        regions=regions,
        affordances={"pull": ("leading_edge",), "pick": ("leading_edge",)},
        facts=object_spec("curtains").facts(),
        measures=("curtains_pulled",),
        mass=0.08,
        scale_range=(0.95, 1.05),
        mount="rod",
    )
