"""MuJoCo backend: the robot, its camera and a recorder (mujoco is imported on first use)."""

from __future__ import annotations

from typing import TYPE_CHECKING

__all__ = ["MujocoCamera", "MujocoRobot", "Recorder", "camera_in_world"]

if TYPE_CHECKING:
    from tracer_bt.robots.mujoco.camera import MujocoCamera, camera_in_world
    from tracer_bt.robots.mujoco.recorder import Recorder
    from tracer_bt.robots.mujoco.robot import MujocoRobot


def __getattr__(name: str):
    if name in ("MujocoCamera", "camera_in_world"):
        from tracer_bt.robots.mujoco import camera

        return getattr(camera, name)
    if name == "Recorder":
        from tracer_bt.robots.mujoco.recorder import Recorder

        return Recorder
    if name == "MujocoRobot":
        from tracer_bt.robots.mujoco.robot import MujocoRobot

        return MujocoRobot
    raise AttributeError(f"module 'tracer_bt.robots.mujoco' has no attribute {name!r}")
