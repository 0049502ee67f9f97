"""The deformable world: AGDDO15 objects as MuJoCo flex cloth, with GT, grasping and measures.

``make_world(spec, name, seed=...)`` adds an object to a cell spec and returns the
:class:`World` hook that the MuJoCo robot binds (see docs/world.md).
"""

from robots.world.fixture import fixture_spec
from robots.world.grasp import GraspOptions
from robots.world.measures import MEASURES
from robots.world.objects import OBJECTS
from robots.world.regions import AFFORDANCES
from robots.world.render import render_frame
from robots.world.scene import WorldOptions, make_world
from robots.world.textures import TEXTURES
from robots.world.world import World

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
