"""Optional interactive viewer (MuJoCo's passive viewer), when a display exists.

Headless machines (CI, this project's servers) have none: ``MujocoRobot.show()`` then raises
a RobotError saying so, and recording (``MujocoRobot.record``) is the way to watch a run.
"""

from __future__ import annotations

import os
import time

from tracer_bt.robots.mujoco.hooks import StepHook

from tracer_bt.errors import RobotError

__all__ = ["Viewer", "display_available"]


def display_available() -> bool:
    """Whether an X11 or Wayland display is reachable."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


class Viewer(StepHook):
    """Mirror a MujocoRobot's data into MuJoCo's passive viewer, at most ``fps`` times a second.

    ``MujocoRobot.show()`` creates one and adds it as a step hook.
    """

    def __init__(self, model, data, fps: float = 30.0):
        if not display_available():
            raise RobotError("no display (DISPLAY/WAYLAND_DISPLAY unset): record a video instead")
        import mujoco.viewer

        self._handle = mujoco.viewer.launch_passive(model, data)
        self._period = 1.0 / fps
        self._last = 0.0

    def after_step(self) -> None:
        now = time.perf_counter()
        if now - self._last >= self._period and self._handle.is_running():
            self._handle.sync()
            self._last = now

    def close(self) -> None:
        self._handle.close()
