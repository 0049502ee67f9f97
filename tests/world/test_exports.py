"""Every name the world package exports imports; protocols are implemented."""

import importlib

import tracer_bt.robots.world as world_pkg

from tracer_bt.protocols import World as WorldProtocol

from .conftest import build


def test_all_exports_import():
    for name in world_pkg.__all__:
        assert getattr(world_pkg, name) is not None, name
    for module in (
        "objects",
        "mesh",
        "textures",
        "randomise",
        "regions",
        "gt",
        "grasp",
        "measures",
        "world",
        "cli",
        "build",
        "fixture",
        "render",
        "scripted",
        "overlay",
    ):
        mod = importlib.import_module(f"tracer_bt.robots.world.{module}")
        for name in getattr(mod, "__all__", ()):
            assert hasattr(mod, name), (module, name)


def test_world_implements_the_protocol():
    world, _, _ = build("towel")
    assert isinstance(world, WorldProtocol)
    assert world.object_name == "towel"
