"""``--backend mujoco``: a simulated session (the cell, one object, the MuJoCo robot).

``open_sim(task, options)`` is the backend factory behind the entry point ``mujoco`` of
``tracer_bt.backends``: it edits a fresh cell spec, adds the task's object with
``tracer_bt.robots.world.make_world`` (placement, deformation, texture and lights all drawn
from the seed), compiles it, binds a :class:`MujocoRobot` with the world as its step hook and
lets the cloth settle. :class:`SimSession` implements :class:`tracer_bt.protocols.Session`.
A run is repeatable from what ``describe()`` prints:
the seed and the texture (both drawn when not given).

``options.extra`` (``--set key=value``) may name ``object`` (another AGDDO15 object than the
task's), ``settle_s`` (initial settle time, simulated seconds), ``sleep_at_rest`` (``false``:
resting cloth keeps the cell's sleep tolerance, ``tracer_bt.robots.mujoco.rest``),
``settle_at_rest`` (``false``: a skill's settle waits its full ``settle_s`` even once the cloth
rests) and
``world.*`` fields of ``tracer_bt.robots.world.WorldOptions``, ``world.grasp.*`` those of
``GraspOptions`` (``--set world.grasp.slip_probability=0.3`` makes grasps slip, to exercise
the retries).
"""

from __future__ import annotations

import secrets
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from tracer_bt.errors import RobotError, did_you_mean
from tracer_bt.protocols import camera_frame

if TYPE_CHECKING:
    from tracer_bt.robots.mujoco.recorder import Recorder
    from tracer_bt.robots.mujoco.robot import MujocoRobot
    from tracer_bt.robots.world import World

__all__ = ["SimSession", "open_sim"]

DEFAULT_SETTLE_S = 1.0


@dataclass
class SimSession:
    """What a simulated run holds: the robot, the world, and how the scene was drawn."""

    robot: MujocoRobot
    world: World
    seed: int
    texture: str
    object_name: str
    settle_s: float
    realtime: bool = False
    recorders: list[Recorder] = field(default_factory=list)
    options: Any = None  # the run's options: providers read their --set settings from it

    def describe(self) -> dict[str, Any]:
        """Seed, texture, object and scene details: enough to repeat the run."""
        return {
            "backend": "mujoco",
            "seed": self.seed,
            "texture": self.texture,
            "timestep_s": float(self.robot.model.opt.timestep),
            "settle_s": self.settle_s,
            **self.world.describe(),
        }

    def snapshot(self, path: str | Path) -> Path:
        """Save the ego camera's RGB image as PNG (the run's before / after images)."""
        import cv2

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        rgb = np.ascontiguousarray(camera_frame(self.robot, depth=False, segmentation=False).rgb)
        if not cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
            raise OSError(f"could not write snapshot {path}")
        return path

    def close(self) -> None:
        """Stop recordings and free the renderer."""
        self.robot.close()


def _object_name(task: Any, extra: dict[str, Any]) -> str:
    from tracer_bt.robots.world import OBJECTS

    name = extra.get("object") or getattr(task, "object", None)
    if not name:
        raise RobotError(
            "the mujoco backend needs an object: the tree has no `task: {object: ...}`; "
            f"pass --set object=NAME (one of: {', '.join(OBJECTS)})"
        )
    if name not in OBJECTS:
        hint = did_you_mean(name, OBJECTS)
        raise RobotError(
            f"unknown object {name!r}{'; ' + hint if hint else ''} "
            f"(choose from: {', '.join(OBJECTS)})"
        )
    return str(name)


def _world_options(settings: Any) -> Any:
    """``WorldOptions`` from the ``world`` settings mapping (``None``: the defaults)."""
    import dataclasses

    from tracer_bt.robots.world import GraspOptions, WorldOptions

    if not settings:
        return None
    if not isinstance(settings, dict):
        raise RobotError(f"--set world=... must name fields (world.FIELD=VALUE), got {settings!r}")

    def build(cls: type, values: dict, where: str) -> Any:
        fields = {f.name for f in dataclasses.fields(cls)}
        for key in values:
            if key not in fields:
                hint = did_you_mean(key, fields)
                raise RobotError(
                    f"unknown setting {where}.{key}{'; ' + hint if hint else ''} "
                    f"(choose from: {', '.join(sorted(fields))})"
                )
        return cls(**values)

    values = dict(settings)
    if isinstance(values.get("grasp"), dict):
        values["grasp"] = build(GraspOptions, values["grasp"], "world.grasp")
    return build(WorldOptions, values, "world")


def open_sim(task: Any, options: Any) -> SimSession:
    """Build and settle the simulated scene of ``task`` (a ``TaskInfo``) with ``options``.

    Args:
        task: the tree's task info (``object``; may be ``None`` with ``--set object=...``).
        options: a ``RunOptions``: ``seed`` and ``texture`` (drawn when ``None``), ``realtime``,
            ``video`` (an MP4 of the ego camera in ``run_dir``), ``extra``.

    Raises:
        RobotError: no or an unknown object.
    """
    from tracer_bt.robots.models import cell_spec
    from tracer_bt.robots.mujoco.robot import MujocoRobot
    from tracer_bt.robots.world import make_world

    extra = dict(getattr(options, "extra", None) or {})
    object_name = _object_name(task, extra)
    seed = options.seed if options.seed is not None else secrets.randbelow(2**31)
    spec = cell_spec()
    world = make_world(
        spec,
        object_name,
        seed=int(seed),
        texture=options.texture,
        options=_world_options(extra.get("world")),
    )
    model = spec.compile()
    # pacing, if any, is the runner's job
    robot = MujocoRobot(
        model,
        hooks=[world],
        sleep_at_rest=bool(extra.get("sleep_at_rest", True)),
        settle_at_rest=bool(extra.get("settle_at_rest", True)),
    )
    settle_s = float(extra.get("settle_s", DEFAULT_SETTLE_S))
    session = SimSession(
        robot,
        world,
        int(seed),
        world.texture,
        object_name,
        settle_s,
        bool(options.realtime),
        options=options,
    )
    if options.video and options.run_dir is not None:
        session.recorders.append(robot.record(Path(options.run_dir) / "video.mp4"))
    if settle_s > 0:
        world.settle(robot, settle_s)
    return session


#: What ``--set`` may give this backend (checked by tracer_bt.run_settings before it opens).
open_sim.SETTINGS = {  # type: ignore[attr-defined]
    "object": str,
    "world": dict,
    "settle_s": float,
    "sleep_at_rest": bool,
    "settle_at_rest": bool,
}
