"""Affordance-grounded skills; importing the package registers them (``skill: NAME`` in YAML).

- ``pick_place``: pick at one affordance, place at another, one or both arms
  (:mod:`skills.pick_place`).
- ``pull_out``, ``pull``, ``hang``: single-step primitives of the type layer
  (:mod:`skills.grasp_move`).

The pipeline pieces are usable on their own: :mod:`skills.grasp_points` (heatmap -> regions ->
pixel per arm), :mod:`skills.targets` (pixel -> world -> top-down pose), :mod:`skills.planning`,
:mod:`skills.motions` (the tick-driven motion sequence), :mod:`skills.overlay`.
"""

from skills.grasp_move import GraspMove, Hang, Pull, PullOut
from skills.pick_place import PickPlace

__all__ = ["GraspMove", "Hang", "PickPlace", "Pull", "PullOut"]
