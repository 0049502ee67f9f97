"""Record the cell camera to MP4 (cv2.VideoWriter) or GIF (cv2 animation), in simulated time.

A frame is grabbed every ``1 / fps`` seconds of simulated time, so a video plays at the speed
of the simulation whatever the host's speed. MP4 frames stream to disk; GIF frames are kept in
memory until ``close()`` (keep GIFs short and small).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from tracer_bt.robots.models import CAMERA_NAME
from tracer_bt.robots.mujoco.camera import MujocoCamera

from tracer_bt.errors import RobotError

if TYPE_CHECKING:
    from tracer_bt.robots.mujoco.robot import MujocoRobot

__all__ = ["Recorder"]

_FORMATS = (".mp4", ".gif")


class Recorder:
    """Writes the named camera of a MuJoCo robot to ``path`` while the robot steps."""

    def __init__(
        self,
        model,
        path: Path | str,
        *,
        fps: float = 25.0,
        size: tuple[int, int] = (320, 240),
        camera: str = CAMERA_NAME,
    ):
        import cv2

        self._cv2 = cv2
        self.path = Path(path)
        if self.path.suffix.lower() not in _FORMATS:
            raise RobotError(f"cannot record to {self.path.name!r}: use one of {list(_FORMATS)}")
        if fps <= 0:
            raise RobotError(f"fps must be positive, got {fps}")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.period = 1.0 / fps
        self.fps = fps
        self._camera = MujocoCamera(model, camera, width=size[0], height=size[1])
        self._next = None
        self._frames: list[np.ndarray] = []
        self._writer = None
        if self.path.suffix.lower() == ".mp4":
            self._writer = cv2.VideoWriter(
                str(self.path), cv2.VideoWriter_fourcc(*"mp4v"), fps, size
            )
            if not self._writer.isOpened():
                raise RobotError(f"OpenCV could not open {self.path} for MP4 writing")
        self.frames_written = 0
        self.closed = False

    def after_step(self, robot: MujocoRobot) -> None:
        """Grab a frame when a period of simulated time has passed (called by the robot)."""
        if self.closed:
            return
        t = robot.time
        if self._next is None or t + 1e-9 >= self._next:
            self._next = (t if self._next is None else self._next) + self.period
            self.add(self._camera.render(robot.data, depth=False, segmentation=False)[0])

    def add(self, rgb: np.ndarray) -> None:
        """Append one RGB frame (H, W, 3) uint8."""
        bgr = np.ascontiguousarray(rgb[..., ::-1])
        if self._writer is not None:
            self._writer.write(bgr)
        else:
            self._frames.append(bgr)
        self.frames_written += 1

    def close(self) -> Path:
        """Finish the file and return its path."""
        if self.closed:
            return self.path
        self.closed = True
        if self._writer is not None:
            self._writer.release()
        elif self._frames:
            anim = self._cv2.Animation()
            anim.frames = self._frames
            anim.durations = [int(round(1000 * self.period))] * len(self._frames)
            if not self._cv2.imwriteanimation(str(self.path), anim):
                raise RobotError(f"OpenCV could not write the GIF {self.path}")
        self._camera.close()
        return self.path
