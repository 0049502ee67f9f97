"""MuJoCo backend: the robot, its step hooks (camera recorder, viewer, the world), its camera and
the simulated session (``--backend mujoco``); mujoco is imported on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

__all__ = [
    "MujocoCamera",
    "MujocoRobot",
    "Recorder",
    "SimSession",
    "StepHook",
    "camera_in_world",
    "open_sim",
]

if TYPE_CHECKING:
    from tracer_bt.robots.mujoco.camera import MujocoCamera, camera_in_world
    from tracer_bt.robots.mujoco.hooks import StepHook
    from tracer_bt.robots.mujoco.recorder import Recorder
    from tracer_bt.robots.mujoco.robot import MujocoRobot
    from tracer_bt.robots.mujoco.session import SimSession, open_sim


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
    if name == "StepHook":
        from tracer_bt.robots.mujoco.hooks import StepHook

        return StepHook
    if name in ("SimSession", "open_sim"):
        from tracer_bt.robots.mujoco import session

        return getattr(session, name)
    raise AttributeError(f"module 'tracer_bt.robots.mujoco' has no attribute {name!r}")
