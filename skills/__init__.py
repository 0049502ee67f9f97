"""Affordance-grounded skills; importing the package registers them (``skill: NAME`` in YAML).

- ``pick_place``: pick at one affordance, place at another, one or both arms
  (:mod:`tracer_bt.skills.pick_place`).
- ``pull_out``, ``pull``, ``hang``: single-step primitives of the type layer
  (:mod:`tracer_bt.skills.grasp_move`).
- ``flatten``: lay folded-over flaps back flat, read from depth (:mod:`tracer_bt.skills.flatten`;
  registered by its own entry point, imported only by the trees that use it).
- ``pull_crease``: draw a fold's crease out with both arms, read from depth and the last fold's
  carry (:mod:`tracer_bt.skills.pull_crease`; its own entry point too).

All are :class:`~tracer_bt.skills.pipeline.PipelineSkill` subclasses: perceive -> plan -> record
-> move, with the shared :class:`~tracer_bt.skills.pipeline.PipelineParams`; a new affordance
skill subclasses it too. The pipeline pieces are usable on their own:
:mod:`tracer_bt.skills.grasp_points` (heatmap -> regions -> pixel per arm),
:mod:`tracer_bt.skills.targets` (pixel -> world -> top-down pose), :mod:`tracer_bt.skills.planning`,
:mod:`tracer_bt.skills.motions` (the tick-driven motion sequence), :mod:`tracer_bt.skills.overlay`.
"""

from tracer_bt.skills.grasp_move import GraspMove, Hang, Pull, PullOut
from tracer_bt.skills.pick_place import PickPlace
from tracer_bt.skills.pipeline import PipelineParams, PipelineSkill

__all__ = ["GraspMove", "Hang", "PickPlace", "PipelineParams", "PipelineSkill", "Pull", "PullOut"]
