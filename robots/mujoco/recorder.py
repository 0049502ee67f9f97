"""Record the cell camera to MP4 (H.264) or GIF (cv2 animation), in simulated time.

A frame is grabbed every ``1 / fps`` seconds of simulated time, so a video plays at the speed
of the simulation whatever the host's speed. MP4 is H.264 in yuv420p with the index at the
front (``+faststart``): what browsers, VS Code and phones play. OpenCV's own MP4 writer only
offers MPEG-4 Part 2 (``mp4v``), which browsers refuse, so frames stream to the ffmpeg that the
``imageio-ffmpeg`` wheel ships. GIF frames are kept in memory until ``close()`` (keep GIFs
short and small).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from tracer_bt.robots.models import CAMERA_NAME
from tracer_bt.robots.mujoco.camera import MujocoCamera
from tracer_bt.robots.mujoco.hooks import StepHook

from tracer_bt.errors import RobotError

if TYPE_CHECKING:
    import mujoco

__all__ = ["Recorder"]

_FORMATS = (".mp4", ".gif")


def _h264_writer(path: Path, size: tuple[int, int], fps: float):
    """A started imageio-ffmpeg frame writer: ``send(rgb)`` per frame, ``close()`` at the end."""
    try:
        import imageio_ffmpeg
    except ImportError:
        raise RobotError(
            "MP4 video needs imageio-ffmpeg: pip install 'tracer-bt[sim]' (or record a .gif)"
        ) from None
    writer = imageio_ffmpeg.write_frames(
        str(path),
        size,
        fps=fps,
        codec="libx264",
        pix_fmt_in="rgb24",
        pix_fmt_out="yuv420p",
        quality=None,
        macro_block_size=2,
        output_params=["-preset", "veryfast", "-crf", "23", "-movflags", "+faststart"],
        ffmpeg_log_level="error",
    )
    writer.send(None)  # start ffmpeg
    return writer


class Recorder(StepHook):
    """Writes the named camera of a MuJoCo robot to ``path`` while the robot steps.

    A step hook: ``MujocoRobot.record`` binds it to the robot's data and closes it with the
    robot.
    """

    def __init__(
        self,
        model,
        path: Path | str,
        *,
        fps: float = 25.0,
        size: tuple[int, int] = (640, 480),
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
        self._next: float | None = None
        self._data: mujoco.MjData | None = None
        self._frames: list[np.ndarray] = []
        self._writer = None
        if self.path.suffix.lower() == ".mp4":
            if size[0] % 2 or size[1] % 2:
                raise RobotError(f"H.264 (yuv420p) needs an even width and height, got {size}")
            self._writer = _h264_writer(self.path, size, fps)
        self.frames_written = 0
        self.closed = False

    def bind(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Record from ``data`` (the robot's)."""
        self._data = data

    def after_step(self) -> None:
        """Grab a frame when a period of simulated time has passed (called by the robot)."""
        if self.closed or self._data is None:
            return
        t = float(self._data.time)
        if self._next is None or t + 1e-9 >= self._next:
            self._next = (t if self._next is None else self._next) + self.period
            self.add(self._camera.render(self._data, depth=False, segmentation=False)[0])

    def add(self, rgb: np.ndarray) -> None:
        """Append one RGB frame (H, W, 3) uint8."""
        if self._writer is not None:
            self._writer.send(np.ascontiguousarray(rgb, dtype=np.uint8))
        else:
            self._frames.append(np.ascontiguousarray(rgb[..., ::-1]))
        self.frames_written += 1

    def close(self) -> Path:  # type: ignore[override]  # the path, for callers that want it
        """Finish the file and return its path."""
        if self.closed:
            return self.path
        self.closed = True
        if self._writer is not None:
            self._writer.close()  # ffmpeg finishes the file (and moves the index to the front)
        elif self._frames:
            anim = self._cv2.Animation()
            anim.frames = self._frames
            anim.durations = [int(round(1000 * self.period))] * len(self._frames)
            if not self._cv2.imwriteanimation(str(self.path), anim):
                raise RobotError(f"OpenCV could not write the GIF {self.path}")
        self._camera.close()
        return self.path
