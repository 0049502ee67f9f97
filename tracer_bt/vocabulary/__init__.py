"""The domain vocabulary, stated once as data: objects, affordances, VLM topics, measures.

Every other package (the oracles, the world, the skills, the loader and the schema) reads these
names from here instead of keeping its own list. Pure data: importing it costs nothing.

- :mod:`~tracer_bt.vocabulary.objects`: the 15 objects, single- or multi-step, their group
  (the tree's branch), facts and measures.
- :mod:`~tracer_bt.vocabulary.affordances`: the 15 affordances (grasp or place).
- :mod:`~tracer_bt.vocabulary.topics`: the VLM's topics and their allowed answers.
- :mod:`~tracer_bt.vocabulary.measures`: the measures of an object's state.
- :mod:`~tracer_bt.vocabulary.names`: :class:`Names`, the marker that makes
  ``Annotated[str, Names(...)]`` (:data:`Affordance`, :data:`ObjectName`, :data:`MeasureName`)
  a checked, enumerated parameter type.
"""

from tracer_bt.vocabulary.affordances import (
    AFFORDANCE_SPECS,
    AFFORDANCES,
    ROLES,
    Affordance,
    AffordanceSpec,
)
from tracer_bt.vocabulary.measures import MEASURE_NAMES
from tracer_bt.vocabulary.names import Names
from tracer_bt.vocabulary.objects import (
    MULTI_STEP,
    OBJECT_NAMES,
    OBJECT_SPECS,
    SINGLE_STEP,
    Group,
    ObjectName,
    ObjectSpec,
    Steps,
    object_spec,
)
from tracer_bt.vocabulary.topics import (
    ATTRIBUTE_TOPICS,
    TOPIC_SPECS,
    TOPICS,
    YES_NO,
    MeasureName,
    TopicSpec,
)

__all__ = [
    "AFFORDANCES",
    "AFFORDANCE_SPECS",
    "ATTRIBUTE_TOPICS",
    "MEASURE_NAMES",
    "MULTI_STEP",
    "OBJECT_NAMES",
    "OBJECT_SPECS",
    "ROLES",
    "SINGLE_STEP",
    "TOPICS",
    "TOPIC_SPECS",
    "YES_NO",
    "Affordance",
    "AffordanceSpec",
    "Group",
    "MeasureName",
    "Names",
    "ObjectName",
    "ObjectSpec",
    "Steps",
    "TopicSpec",
    "object_spec",
]
