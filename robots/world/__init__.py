"""The deformable world: AGDDO15 objects as MuJoCo flex cloth, with GT, grasping and measures.

``make_world(spec, name, seed=...)`` adds an object to a cell spec and returns the
:class:`World` hook that the MuJoCo robot binds (see docs/world.md).
"""

from tracer_bt.robots.world.fixture import fixture_spec
from tracer_bt.robots.world.grasp import GraspOptions
from tracer_bt.robots.world.measures import MEASURES
from tracer_bt.robots.world.objects import OBJECTS
from tracer_bt.robots.world.options import WorldOptions
from tracer_bt.robots.world.regions import AFFORDANCES
from tracer_bt.robots.world.render import render_frame
from tracer_bt.robots.world.scene import make_world
from tracer_bt.robots.world.textures import TEXTURES
from tracer_bt.robots.world.world import World

__all__ = [
    "AFFORDANCES",
    "GraspOptions",
    "MEASURES",
    "OBJECTS",
    "TEXTURES",
    "World",
    "WorldOptions",
    "fixture_spec",
    "make_world",
    "render_frame",
]
