"""The 15 AGDDO15 objects and the category data the trees route on.

An object is *multi-step* (folded through all four TA-CoT layers: structure, attribute and
finalization after the type layer) or *single-step* (one affordance primitive at the type
layer). Its group says which branch of the universal tree handles it; its facts are the answers
the VLM gives about it (hood, sleeve, leg); its measures are the states a tree checks, the
task's success measure last. The simulated world builds each of these objects and states the
same facts and measures (a test holds the two together).
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Annotated

from tracer_bt.vocabulary.names import Names

__all__ = [
    "MULTI_STEP",
    "OBJECT_NAMES",
    "OBJECT_SPECS",
    "SINGLE_STEP",
    "Group",
    "ObjectName",
    "ObjectSpec",
    "Steps",
    "object_spec",
]


class Steps(enum.Enum):
    """How many TA-CoT layers handle an object (the value is the expression constant's name)."""

    SINGLE = "single_step"
    MULTI = "multi_step"


class Group(enum.Enum):
    """The branch of the universal tree that handles an object.

    Multi-step objects: tops (hood, sleeves), bottoms (legs), the towel (nothing to adapt).
    Single-step objects are grouped by their one primitive (the skill of the same name).
    """

    TOP = "top"
    BOTTOM = "bottom"
    TOWEL = "towel"
    PULL_OUT = "pull_out"
    PULL = "pull"
    HANG = "hang"
    ROLL = "roll"


@dataclass(frozen=True)
class ObjectSpec:
    """One object: its name, steps, group, the VLM's facts about it and its measures.

    Attributes:
        name: the AGDDO15 name (``task.object``, the ``category`` answer).
        steps: single- or multi-step.
        group: the tree's branch for it.
        description: what it is, for listings and editor hovers.
        hood: whether it has a hood (the ``hood`` topic: ``yes`` / ``no``).
        sleeve: the ``sleeve`` topic: ``sleeveless``, ``short``, ``long`` or ``none``.
        leg: the ``leg`` topic: ``short``, ``long`` or ``none``.
        measures: the state measures that apply to it, its success measure last.
    """

    name: str
    steps: Steps
    group: Group
    description: str
    measures: tuple[str, ...]
    hood: bool = False
    sleeve: str = "none"
    leg: str = "none"

    @property
    def multi_step(self) -> bool:
        """Folded through all four layers."""
        return self.steps is Steps.MULTI

    @property
    def success(self) -> str:
        """The measure a task on this object succeeds by (the last of :attr:`measures`)."""
        return self.measures[-1]

    def facts(self) -> dict[str, str]:
        """The answers of the attribute topics about this object (``category`` included)."""
        return {
            "category": self.name,
            "hood": "yes" if self.hood else "no",
            "sleeve": self.sleeve,
            "leg": self.leg,
        }


_M, _S = Steps.MULTI, Steps.SINGLE
_FOLD = "final_fold"
_SPECS = (
    ObjectSpec("bag", _S, Group.HANG, "a tote bag with a handle loop", ("lifted",)),
    ObjectSpec(
        "cloth_hat", _M, Group.TOP, "a hoodie: hood, long sleeves",
        ("hood_folded", "cuffs_at_hem", _FOLD), hood=True, sleeve="long",
    ),
    ObjectSpec(
        "cloth_sleeveless", _M, Group.TOP, "a tank top with straps",
        ("sleeves_at_center", _FOLD), sleeve="sleeveless",
    ),
    ObjectSpec("curtains", _S, Group.PULL, "a curtain on a rod", ("curtains_pulled",)),
    ObjectSpec(
        "dress", _M, Group.TOP, "a strapped dress flaring to the hem",
        ("sleeves_at_center", _FOLD), sleeve="sleeveless",
    ),
    ObjectSpec("hat", _S, Group.HANG, "a cap (crown and brim)", ("lifted",)),
    ObjectSpec(
        "long_T-shirt", _M, Group.TOP, "a long-sleeved T-shirt",
        ("cuffs_at_hem", _FOLD), sleeve="long",
    ),
    ObjectSpec("mask", _S, Group.HANG, "a face mask with ear straps", ("lifted",)),
    ObjectSpec(
        "pants", _M, Group.BOTTOM, "trousers", ("legs_folded", _FOLD), leg="long"
    ),
    ObjectSpec(
        "short_T-shirt", _M, Group.TOP, "a short-sleeved T-shirt",
        ("sleeves_at_center", _FOLD), sleeve="short",
    ),
    ObjectSpec("shorts", _M, Group.BOTTOM, "shorts", (_FOLD,), leg="short"),
    ObjectSpec("socks", _S, Group.HANG, "a sock (cuff and toe)", ("lifted",)),
    ObjectSpec("tie", _S, Group.ROLL, "a necktie, rolled from its wide blade", ("rolled",)),
    ObjectSpec("tissue", _S, Group.PULL_OUT, "a tissue standing in its box", ("tissue_pulled",)),
    ObjectSpec("towel", _M, Group.TOWEL, "a hand towel", (_FOLD,)),
)  # fmt: skip

#: Every object's :class:`ObjectSpec`, by name (sorted).
OBJECT_SPECS: Mapping[str, ObjectSpec] = MappingProxyType({s.name: s for s in _SPECS})
#: The 15 object names, sorted.
OBJECT_NAMES: tuple[str, ...] = tuple(OBJECT_SPECS)
#: Objects folded through all four TA-CoT layers.
MULTI_STEP: tuple[str, ...] = tuple(s.name for s in _SPECS if s.steps is Steps.MULTI)
#: Objects handled by one affordance primitive at the type layer.
SINGLE_STEP: tuple[str, ...] = tuple(s.name for s in _SPECS if s.steps is Steps.SINGLE)

_NAMES = Names("object", OBJECT_NAMES)
#: A ``str`` that must be one of :data:`OBJECT_NAMES`.
ObjectName = Annotated[str, _NAMES]


def object_spec(name: str) -> ObjectSpec:
    """The spec of object ``name``.

    Raises:
        KeyError: no such object; the message lists them, with "did you mean".
    """
    spec = OBJECT_SPECS.get(name)
    if spec is None:
        message, hint = _NAMES.problem(name)
        raise KeyError(f"{message}{' (' + hint + ')' if hint else ''}")
    return spec
