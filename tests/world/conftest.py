"""Fixtures for the world tests: a compiled fixture cell with one object, bound."""

import pytest
from tracer_bt.robots.world import WorldOptions, fixture_spec, make_world

FLAT = WorldOptions(fold_probability=0.0, wrinkle_probability=0.0, max_yaw_deg=0.0, jitter=0.0)


def build(name: str, seed: int = 0, options: WorldOptions = FLAT, texture: str | None = "solid"):
    """(world, model, data) for ``name`` on the fixture cell, bound, not yet settled."""
    import mujoco

    spec = fixture_spec()
    world = make_world(spec, name, seed=seed, texture=texture, options=options)
    model = spec.compile()
    data = mujoco.MjData(model)
    world.bind(model, data)
    return world, model, data


@pytest.fixture
def camera_for():
    """Factory of MujocoCamera objects, closed at teardown."""
    from tracer_bt.robots.mujoco import MujocoCamera

    made = []

    def make(model, width=320, height=240):
        cam = MujocoCamera(model, width=width, height=height)
        made.append(cam)
        return cam

    yield make
    for cam in made:
        cam.close()
