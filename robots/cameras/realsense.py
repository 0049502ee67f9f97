"""An Intel RealSense D435i-class RGB-D camera through ``pyrealsense2``, or a recording of one.

Recordings are what the RealSense Viewer and ``rs.recorder`` write: ``.bag`` (ROS 1, SDK up to
2.5x) or ``.db3`` (ROS 2, newer SDKs).

Depth is aligned to the colour image (``rs.align``), so one pixel means the same point in both,
as in the simulator; intrinsics are the colour stream's. ``pyrealsense2`` is imported when a
camera is opened, so the rest of the project works where its wheel does not install.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from tracer_bt.robots.camera import HAND_EYE_YAML, load_hand_eye

from tracer_bt.errors import RobotError
from tracer_bt.geometry import Pose
from tracer_bt.protocols import CameraFrame, CameraIntrinsics

__all__ = ["RealSenseCamera"]


class RealSenseCamera:
    """A RealSense pipeline streaming colour and aligned depth.

    Args:
        serial: the device's serial number (None: the first one found).
        bag: play this ``.bag`` / ``.db3`` recording instead of a device (as fast as read).
        size: (width, height) of both streams [px].
        fps: frame rate of both streams.
        hand_eye: the hand-eye YAML giving the camera's pose in the world.
    """

    def __init__(
        self,
        serial: str | None = None,
        bag: Path | str | None = None,
        size: tuple[int, int] = (640, 480),
        fps: int = 30,
        hand_eye: Path | str = HAND_EYE_YAML,
    ):
        try:
            import pyrealsense2 as rs
        except ImportError:
            raise RobotError(
                "the RealSense camera needs pyrealsense2: pip install pyrealsense2"
            ) from None
        self._rs = rs
        self.camera_in_world: Pose = load_hand_eye(hand_eye)
        config = rs.config()
        if bag is not None:
            if not Path(bag).is_file():
                raise RobotError(f"no RealSense recording {bag}")
            config.enable_device_from_file(str(bag), repeat_playback=False)
        else:
            if serial:
                config.enable_device(serial)
            config.enable_stream(rs.stream.color, size[0], size[1], rs.format.rgb8, fps)
            config.enable_stream(rs.stream.depth, size[0], size[1], rs.format.z16, fps)
        self._pipeline = rs.pipeline()
        try:
            profile = self._pipeline.start(config)
        except RuntimeError as exc:
            what = f"the recording {bag}" if bag else f"RealSense {serial or '(first found)'}"
            raise RobotError(f"cannot start {what}: {exc}") from None
        if bag is not None:
            profile.get_device().as_playback().set_real_time(False)
        self.depth_scale = float(profile.get_device().first_depth_sensor().get_depth_scale())
        colour = profile.get_stream(rs.stream.color).as_video_stream_profile().get_intrinsics()
        self.intrinsics = CameraIntrinsics(
            colour.fx, colour.fy, colour.ppx, colour.ppy, colour.width, colour.height
        )
        self._align = rs.align(rs.stream.color)

    def read(self, depth: bool = True, timeout_ms: int = 2000) -> CameraFrame:
        """The next frame: RGB (H, W, 3) uint8 and depth [m] aligned to it."""
        try:
            frames = self._align.process(self._pipeline.wait_for_frames(timeout_ms))
        except RuntimeError as exc:
            raise RobotError(f"RealSense gave no frame within {timeout_ms} ms: {exc}") from None
        colour = frames.get_color_frame()
        rgb = np.asanyarray(colour.get_data()).copy()
        if rgb.ndim == 3 and colour.get_profile().format() == self._rs.format.bgr8:
            rgb = rgb[..., ::-1].copy()
        z = None
        if depth:
            units = np.asanyarray(frames.get_depth_frame().get_data())
            z = units.astype(np.float32) * np.float32(self.depth_scale)
        stamp = colour.get_timestamp() / 1000.0  # [s], device clock
        return CameraFrame(rgb, z, self.intrinsics, self.camera_in_world, time=stamp)

    def close(self) -> None:
        """Stop the pipeline."""
        try:
            self._pipeline.stop()
        except RuntimeError:
            pass  # already stopped
