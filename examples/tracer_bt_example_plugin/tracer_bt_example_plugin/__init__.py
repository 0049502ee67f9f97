"""An example tracer-bt plug-in: the ``wave_arm`` skill and ``trees/wave.yaml``."""

from pathlib import Path

__all__ = ["TREE"]

#: The example tree's path (pass it to ``tracer-bt run`` / ``show``).
TREE = str(Path(__file__).parent / "trees" / "wave.yaml")
