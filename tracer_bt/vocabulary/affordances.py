"""The 15 AGDDO15 affordances: the regions of an object a skill grasps at or places onto.

Grasp affordances name where to pick (cuffs, the hood's tip, shoulders, waist corners, straps,
the tissue's tip, a curtain's free edge); place affordances name where a grasped part lands.
Which regions of which object each one means is the simulated world's business
(``tracer_bt.robots.world.regions``); a learned model predicts the same 15 heatmaps.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Annotated

from tracer_bt.vocabulary.names import Names

__all__ = ["AFFORDANCES", "AFFORDANCE_SPECS", "Affordance", "AffordanceSpec", "ROLES"]


@dataclass(frozen=True)
class AffordanceSpec:
    """One affordance: its name, whether it is grasped at or placed onto, what it means."""

    name: str
    role: str  # one of ROLES: "grasp" (a gripper closes on it), "place" (a part lands on it)
    description: str


#: Values of :attr:`AffordanceSpec.role`.
ROLES: tuple[str, ...] = ("grasp", "place")

_SPECS = (
    AffordanceSpec("clip", "place", "where a rolled or gathered part is pressed down"),
    AffordanceSpec("grasp_hat", "grasp", "the hood's tip (a hoodie) or a cap's crown"),
    AffordanceSpec("grasp_pantswaist", "grasp", "the waistband's corners of pants and shorts"),
    AffordanceSpec("grasp_shoulder", "grasp", "a top's shoulders (a towel's far corners)"),
    AffordanceSpec("grasp_sleeve", "grasp", "the cuffs of a sleeved top"),
    AffordanceSpec("grasp_strap", "grasp", "straps: a tank top's or a dress's, a mask's, a bag's"),
    AffordanceSpec("hang", "grasp", "where an object is lifted to hang (straps, crown, handle)"),
    AffordanceSpec("pick", "grasp", "the generic grasp region of the object's main fold"),
    AffordanceSpec("place", "place", "the generic release region of the object's main fold"),
    AffordanceSpec("pull", "grasp", "a curtain's leading edge, pulled along its rod"),
    AffordanceSpec("pull_out", "grasp", "the tip of a tissue standing in its box"),
    AffordanceSpec("put_center", "place", "the garment's centre line (sleeves, straps, hood)"),
    AffordanceSpec("put_hem", "place", "the hem (a towel's near edge): where a fold lands"),
    AffordanceSpec("put_pantslegs", "place", "the waistband, where the legs fold up to"),
    AffordanceSpec("roll", "grasp", "where a roll starts (a tie's wide blade, a sock's toe)"),
)

#: The 15 affordance names, sorted.
AFFORDANCES: tuple[str, ...] = tuple(spec.name for spec in _SPECS)
#: Each affordance's :class:`AffordanceSpec`, by name.
AFFORDANCE_SPECS: Mapping[str, AffordanceSpec] = MappingProxyType({s.name: s for s in _SPECS})

#: A ``str`` that must be one of :data:`AFFORDANCES` (for ``Params`` fields; see ``names``).
Affordance = Annotated[str, Names("affordance", AFFORDANCES)]
