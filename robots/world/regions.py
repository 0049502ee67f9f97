"""Which semantic regions of an object each of the 15 affordances means.

Grasp affordances name where to pick (cuffs, hood tip, shoulders, waist corners, straps, the
tissue's tip, a curtain's free edge); place affordances (put_center, put_hem, put_pantslegs,
place) name where on the garment a grasped part should land. Left and right regions stay
separate vertex sets so a two-armed fold can tell them apart (+u, the garment's left, is the
image's left in the default placement).
"""

from __future__ import annotations

from tracer_bt.robots.world.objects import ObjectDef

from tracer_bt.vocabulary import AFFORDANCES

__all__ = ["AFFORDANCES", "affordance_regions"]


def affordance_regions(odef: ObjectDef, affordance: str) -> tuple[str, ...]:
    """Region names whose union is ``affordance``'s GT on ``odef`` (empty: does not apply)."""
    if affordance not in AFFORDANCES:
        from tracer_bt.errors import did_you_mean

        hint = did_you_mean(affordance, AFFORDANCES)
        raise KeyError(
            f"unknown affordance {affordance!r}{' (' + hint + ')' if hint else ''}; "
            f"affordances: {', '.join(AFFORDANCES)}"
        )
    return tuple(odef.affordances.get(affordance, ()))
