"""The domain vocabulary, stated once as data: objects, affordances, VLM topics, measures.

Every other package (the oracles, the world, the skills, the loader and the schema) reads these
names from here instead of keeping its own list.
"""

from tracer_bt.vocabulary.measures import MEASURE_NAMES

__all__ = ["MEASURE_NAMES"]
