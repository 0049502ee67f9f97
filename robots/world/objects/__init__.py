"""The object library: all 15 AGDDO15 objects as :class:`ObjectDef` values, by name.

The names, their order and what the VLM may say about each object come from
:mod:`tracer_bt.vocabulary`; this package builds each one's geometry.
"""

from __future__ import annotations

from collections.abc import Callable

from tracer_bt.robots.world.objects.base import ObjectDef
from tracer_bt.robots.world.objects.bottoms import pants, shorts
from tracer_bt.robots.world.objects.flat import bag, hat, mask, socks, tie, towel
from tracer_bt.robots.world.objects.special import CURTAIN_ROD, TISSUE_BOX, curtains, tissue
from tracer_bt.robots.world.objects.tops import dress, hoodie, long_tshirt, short_tshirt, sleeveless

from tracer_bt.vocabulary import OBJECT_NAMES, Names

__all__ = ["CURTAIN_ROD", "OBJECTS", "ObjectDef", "TISSUE_BOX", "object_def"]

_BUILDERS: dict[str, Callable[[], ObjectDef]] = {
    "bag": bag,
    "cloth_hat": hoodie,
    "cloth_sleeveless": sleeveless,
    "curtains": curtains,
    "dress": dress,
    "hat": hat,
    "long_T-shirt": long_tshirt,
    "mask": mask,
    "pants": pants,
    "short_T-shirt": short_tshirt,
    "shorts": shorts,
    "socks": socks,
    "tie": tie,
    "tissue": tissue,
    "towel": towel,
}
#: Each vocabulary object's builder, in the vocabulary's order (a missing one fails here).
OBJECTS: dict[str, Callable[[], ObjectDef]] = {name: _BUILDERS[name] for name in OBJECT_NAMES}


def object_def(name: str) -> ObjectDef:
    """The definition of object ``name``; raises ``KeyError`` naming the valid objects."""
    if name not in OBJECTS:
        message, hint = Names("object", tuple(OBJECTS)).problem(name)
        raise KeyError(f"{message}{' (' + hint + ')' if hint else ''}")
    return OBJECTS[name]()
