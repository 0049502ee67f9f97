"""The VLM's fact topics and the answers each allows.

A tree's ``ask`` node writes the answer into the blackboard key of the same name as its topic
(``key: sleeve``); the oracle VLM answers it from the simulated world's facts. Attribute topics
describe the object (what it is, its hood, sleeves and legs); measure topics ask whether a
state is reached (``cuffs_at_hem``: ``yes`` / ``no``), one per measure.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Annotated

from tracer_bt.vocabulary.measures import MEASURE_NAMES
from tracer_bt.vocabulary.names import Names
from tracer_bt.vocabulary.objects import OBJECT_NAMES

__all__ = [
    "ATTRIBUTE_TOPICS",
    "MeasureName",
    "TOPICS",
    "TOPIC_SPECS",
    "TopicSpec",
    "YES_NO",
]

#: The answers of a yes / no topic (quoted in YAML: a bare ``yes`` is a boolean there).
YES_NO: tuple[str, ...] = ("yes", "no")


@dataclass(frozen=True)
class TopicSpec:
    """One topic: its name (the blackboard key), its allowed answers and what it asks."""

    name: str
    answers: tuple[str, ...]
    description: str
    measure: bool = False  # a measure topic (yes: the state is reached)


_ATTRIBUTES = (
    TopicSpec("category", OBJECT_NAMES, "the AGDDO15 object in view (type layer)"),
    TopicSpec("hood", YES_NO, "a hood is present"),
    TopicSpec("sleeve", ("sleeveless", "short", "long", "none"), "how long the sleeves are"),
    TopicSpec("leg", ("short", "long", "none"), "how long the legs are"),
)
#: Topics about the object itself (the world's facts).
ATTRIBUTE_TOPICS: tuple[str, ...] = tuple(t.name for t in _ATTRIBUTES)
#: Every topic's :class:`TopicSpec`: the attributes, then one yes / no topic per measure.
TOPIC_SPECS: Mapping[str, TopicSpec] = MappingProxyType(
    {
        **{t.name: t for t in _ATTRIBUTES},
        **{m: TopicSpec(m, YES_NO, f"is {m} reached", measure=True) for m in MEASURE_NAMES},
    }
)
#: Every topic name.
TOPICS: tuple[str, ...] = tuple(TOPIC_SPECS)

#: A ``str`` that must be one of the measure names (``task.success``, measure params).
MeasureName = Annotated[str, Names("measure", MEASURE_NAMES)]
