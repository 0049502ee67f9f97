"""The object library: all 15 AGDDO15 objects as :class:`ObjectDef` values, by name."""

from __future__ import annotations

from collections.abc import Callable

from tracer_bt.robots.world.objects.base import ObjectDef
from tracer_bt.robots.world.objects.bottoms import pants, shorts
from tracer_bt.robots.world.objects.flat import bag, hat, mask, socks, tie, towel
from tracer_bt.robots.world.objects.special import CURTAIN_ROD, TISSUE_BOX, curtains, tissue
from tracer_bt.robots.world.objects.tops import dress, hoodie, long_tshirt, short_tshirt, sleeveless

__all__ = ["CURTAIN_ROD", "OBJECTS", "ObjectDef", "TISSUE_BOX", "object_def"]

OBJECTS: dict[str, Callable[[], ObjectDef]] = {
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


def object_def(name: str) -> ObjectDef:
    """The definition of object ``name``; raises ``KeyError`` naming the valid objects."""
    from tracer_bt.errors import did_you_mean

    if name not in OBJECTS:
        hint = did_you_mean(name, OBJECTS)
        raise KeyError(
            f"unknown object {name!r}{' (' + hint + ')' if hint else ''}; "
            f"valid objects: {', '.join(sorted(OBJECTS))}"
        )
    return OBJECTS[name]()
