"""Settled scenes and their ground truth, one call each: for ``tracer-bt scene`` and datasets.

``scene_samples`` yields, per (object, seed), the camera frame of a settled scene with its object
mask and the GT heatmap of every affordance that applies: what a perception dataset of
simulated Fine-AGDDO15-style samples needs (resize to 224 as the metrics do).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from tracer_bt.protocols import CameraFrame

if TYPE_CHECKING:
    from tracer_bt.robots.world.world import World

__all__ = ["CELLS", "SceneSample", "build_scene", "scene_samples"]

CELLS = ("gofa", "fixture")


@dataclass(frozen=True)
class SceneSample:
    """One settled scene: its frame, object mask (H, W) bool and heatmaps (H, W) float32."""

    object_name: str
    seed: int
    texture: str
    frame: CameraFrame
    mask: np.ndarray
    heatmaps: dict[str, np.ndarray]
    description: dict


def build_scene(
    name: str, *, seed: int, texture: str | None, cell: str = "gofa", settle: float = 0.5
) -> tuple[World, CameraFrame, Callable[[], None]]:
    """(world, frame, closer) of a settled scene; ``closer()`` frees the renderer.

    Args:
        name: object name.
        seed: scene seed (as ``make_world``).
        texture: texture kind or image file, None to draw one (as ``make_world``).
        cell: ``gofa`` (the dual-arm cell, frames as the robot's camera gives them) or
            ``fixture`` (table, camera and mocap grippers only).
        settle: simulated seconds before the frame.
    """
    if cell not in CELLS:
        raise ValueError(f"unknown cell {cell!r}; cells: {', '.join(CELLS)}")
    import mujoco  # tracer_bt.robots, imported above, chose the GL backend
    from tracer_bt.robots.world import fixture_spec, make_world, render_frame

    if cell == "gofa":
        from tracer_bt.robots.models import cell_spec
        from tracer_bt.robots.mujoco import MujocoRobot

        spec = cell_spec()
        world = make_world(spec, name, seed=seed, texture=texture)
        robot = MujocoRobot(spec.compile(), hooks=[world])
        world.settle(robot, settle)
        return world, robot.camera(), robot.close
    from tracer_bt.robots.mujoco import MujocoCamera

    spec = fixture_spec()
    world = make_world(spec, name, seed=seed, texture=texture)
    model = spec.compile()
    data = mujoco.MjData(model)
    world.bind(model, data)
    world.settle(data, settle)
    camera = MujocoCamera(model)
    return world, render_frame(camera, data), camera.close


def scene_samples(
    objects: Iterable[str],
    seeds: Iterable[int],
    *,
    texture: str | None = None,
    cell: str = "gofa",
    settle: float = 0.5,
) -> Iterator[SceneSample]:
    """Yield a :class:`SceneSample` for every (object, seed) pair, objects outermost."""
    seeds = list(seeds)
    for name in objects:
        for seed in seeds:
            world, frame, close = build_scene(
                name, seed=seed, texture=texture, cell=cell, settle=settle
            )
            try:
                heat = {
                    a: world.affordance_map(frame, a)
                    for a, regions in sorted(world.built.odef.affordances.items())
                    if regions
                }
                yield SceneSample(
                    name,
                    seed,
                    world.texture,
                    frame,
                    world.object_mask(frame),
                    heat,
                    world.describe(),
                )
            finally:
                close()
