"""The one step hook of :class:`~tracer_bt.robots.mujoco.robot.MujocoRobot`.

Whatever follows the simulation step by step - the world (grasp attach, slip and release), a
video recorder, the interactive viewer - is a :class:`StepHook` that the robot calls at fixed
points: ``bind`` once when it is added, ``after_step`` after every ``mj_step``, ``on_gripper``
when a gripper has closed or starts to open, ``holding`` when the robot reports
``ArmState.holding``, and ``close`` when the robot closes. Subclass it and override what you
need; the defaults do nothing.

Hooks see only the model and the data they were bound to, never the robot, so this module and
the hooks import nothing of the robot (no import cycle between robot, recorder and viewer).
"""

from __future__ import annotations

from typing import Any

__all__ = ["StepHook"]


class StepHook:
    """Base of everything that follows a MuJoCo robot's physics steps (all methods optional)."""

    def bind(self, model: Any, data: Any) -> None:
        """Called once when added to a robot, with its ``MjModel`` and ``MjData``."""

    def after_step(self) -> None:
        """Called after every ``mj_step`` (the data's ``time`` is the new simulated time)."""

    def on_gripper(self, arm: str, closed: bool) -> Any:
        """A gripper has closed (``closed=True``) or starts to open; the return is ignored."""
        return None

    def holding(self, arm: str) -> bool | None:
        """Whether ``arm`` holds something, or ``None`` when this hook cannot tell."""
        return None

    def close(self) -> None:
        """Called once when the robot closes: finish files, release windows."""
