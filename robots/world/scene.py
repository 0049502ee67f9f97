"""Building a scene: ``make_world`` (its options are ``robots/world/options.py``).

``make_world`` edits a cell spec (adds the object, its texture and fixtures, the grasp
equalities) and returns the :class:`tracer_bt.robots.world.world.World` that the robot backend
binds after
``spec.compile()``. Everything random comes from one generator seeded by ``seed``.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np
from tracer_bt.robots.world.build import add_object
from tracer_bt.robots.world.objects import object_def
from tracer_bt.robots.world.options import WorldOptions
from tracer_bt.robots.world.randomise import sample_deformation, sample_placement
from tracer_bt.robots.world.textures import make_texture, texture_kind
from tracer_bt.robots.world.world import World

if TYPE_CHECKING:
    import mujoco

__all__ = ["WorldOptions", "make_world"]


def _jitter_scene(spec: mujoco.MjSpec, options: WorldOptions, rng: np.random.Generator) -> None:
    for light in spec.lights:
        if options.light_jitter > 0:
            light.diffuse = np.clip(
                np.asarray(light.diffuse) * (1 + rng.uniform(-1, 1) * options.light_jitter), 0, 1
            )
            light.pos = np.asarray(light.pos) + rng.uniform(-1, 1, 3) * 0.2 * options.light_jitter
    camera = spec.camera("ego_camera")
    if options.camera_jitter > 0 and camera is not None:
        camera.pos = np.asarray(camera.pos) + rng.uniform(-1, 1, 3) * options.camera_jitter


def make_world(
    spec: mujoco.MjSpec,
    object_name: str,
    *,
    seed: int,
    texture: str | None = None,
    options: WorldOptions | None = None,
) -> World:
    """Add ``object_name`` to ``spec`` (randomised from ``seed``) and return its World.

    Args:
        spec: an editable cell spec with ``left_gripper`` / ``right_gripper`` bodies.
        object_name: one of ``tracer_bt.robots.world.OBJECTS``.
        seed: everything random (placement, deformation, texture, lights) comes from it.
        texture: a kind of ``tracer_bt.robots.world.TEXTURES``, an image file, or None for a random
        kind.
        options: randomisation and grasp settings.
    """
    options = options or WorldOptions()
    odef = object_def(object_name)
    if options.layers not in (1, 2):
        raise ValueError(f"layers must be 1 or 2, got {options.layers}")
    for key in ("mesh_scale", "layer_mesh_scale"):
        if not 0.3 <= getattr(options, key) <= 3.0:
            raise ValueError(f"{key} must be in [0.3, 3], got {getattr(options, key):g}")
    if not 0.0005 <= options.layer_radius <= 0.005:
        raise ValueError(f"layer_radius must be in [0.0005, 0.005] m, got {options.layer_radius:g}")
    if options.mesh_scale != 1.0:
        odef = dataclasses.replace(odef, spacing=odef.spacing * options.mesh_scale)
    rng = np.random.default_rng(seed)
    kind = texture_kind(texture, rng)
    image = make_texture(kind, rng)
    placement = sample_placement(odef, rng, max_yaw_deg=options.max_yaw_deg, jitter=options.jitter)
    deformation = sample_deformation(
        odef,
        rng,
        fold_probability=options.fold_probability,
        wrinkle_probability=options.wrinkle_probability,
    )
    _jitter_scene(spec, options, rng)
    built = add_object(
        spec,
        odef,
        placement,
        image,
        layers=options.layers,
        interior=options.layer_mesh_scale,
        layer_radius=options.layer_radius,
    )
    return World(
        built,
        seed=seed,
        texture=kind,
        placement=placement,
        deformation=deformation,
        options=options,
        rng=rng,
    )
