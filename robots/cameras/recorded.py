"""A folder of RGB-D frames: written by :func:`save_frames`, replayed by :class:`RecordedCamera`.

Layout (what a RealSense recording exported frame by frame also looks like)::

    DIR/camera.yaml          intrinsics [px] (fx fy cx cy width height), depth_scale [m/unit]
    DIR/000000.png           colour, 8-bit RGB (stored as PNG)
    DIR/000000.depth.png     depth, 16-bit, metres = value * depth_scale (0: no reading)

Depth is quantised to ``depth_scale`` (1 mm by default, as the D435i reports it). The camera's
pose is not part of a recording: it comes from the hand-eye file, as on the real cell.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np
import yaml
from tracer_bt.robots.camera import HAND_EYE_YAML, load_hand_eye

from tracer_bt.errors import RobotError
from tracer_bt.geometry import Pose
from tracer_bt.protocols import CameraFrame, CameraIntrinsics

__all__ = ["RecordedCamera", "save_frames"]

_INTRINSICS = ("fx", "fy", "cx", "cy", "width", "height")


def save_frames(
    frames: Iterable[CameraFrame], folder: Path | str, depth_scale: float = 0.001
) -> Path:
    """Write frames as a recording folder (created; existing frames are refused).

    Args:
        frames: frames of one camera (same intrinsics), each with depth.
        folder: the recording folder.
        depth_scale: metres per depth unit of the 16-bit depth images.

    Returns:
        The folder.
    """
    import cv2

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    if any(folder.glob("*.depth.png")):
        raise RobotError(f"{folder} already holds a recording; write to an empty folder")
    intrinsics = None
    for i, frame in enumerate(frames):
        if frame.depth is None:
            raise RobotError(f"frame {i} has no depth: record frames with depth=True")
        if intrinsics is None:
            intrinsics = frame.intrinsics
        elif frame.intrinsics != intrinsics:
            raise RobotError(f"frame {i} has other intrinsics than frame 0: one camera per folder")
        depth = np.nan_to_num(np.asarray(frame.depth, dtype=np.float64), nan=0.0)
        units = np.clip(np.round(depth / depth_scale), 0, 65535).astype(np.uint16)
        bgr = np.ascontiguousarray(frame.rgb[..., ::-1])
        if not (
            cv2.imwrite(str(folder / f"{i:06d}.png"), bgr)
            and cv2.imwrite(str(folder / f"{i:06d}.depth.png"), units)
        ):
            raise RobotError(f"could not write frame {i} to {folder}")
    if intrinsics is None:
        raise RobotError("no frames to save")
    data = {k: getattr(intrinsics, k) for k in _INTRINSICS}
    data = {k: (int(v) if k in ("width", "height") else float(v)) for k, v in data.items()}
    (folder / "camera.yaml").write_text(
        yaml.safe_dump({"intrinsics": data, "depth_scale": float(depth_scale)}), encoding="utf-8"
    )
    return folder


class RecordedCamera:
    """Replays a recording folder frame by frame; the last frame holds once they are used up.

    Args:
        folder: a folder written by :func:`save_frames` (or laid out the same way).
        hand_eye: the hand-eye YAML giving the camera's pose in the world.
        loop: start again at the first frame after the last instead of holding it.
    """

    def __init__(
        self, folder: Path | str, hand_eye: Path | str = HAND_EYE_YAML, loop: bool = False
    ):
        self.folder = Path(folder)
        meta = self.folder / "camera.yaml"
        if not meta.is_file():
            raise RobotError(
                f"{self.folder} is not a frame recording: no camera.yaml "
                "(write one with tracer_bt.robots.cameras.save_frames)"
            )
        try:
            data = yaml.safe_load(meta.read_text(encoding="utf-8"))
            k = data["intrinsics"]
            self.intrinsics = CameraIntrinsics(*(k[name] for name in _INTRINSICS))
            self.depth_scale = float(data.get("depth_scale", 0.001))
        except (KeyError, TypeError, ValueError, yaml.YAMLError) as exc:
            raise RobotError(
                f"{meta}: expected intrinsics: {{fx, fy, cx, cy, width, height}} and "
                f"depth_scale ({exc})"
            ) from None
        self.frames = sorted(p for p in self.folder.glob("[0-9]*.png") if ".depth" not in p.name)
        if not self.frames:
            raise RobotError(f"{self.folder} holds no frames (000000.png, 000000.depth.png, ...)")
        self.camera_in_world: Pose = load_hand_eye(hand_eye)
        self.loop = loop
        self.index = 0

    def read(self, depth: bool = True) -> CameraFrame:
        """The next frame (RGB, and depth [m] unless ``depth`` is False)."""
        import cv2

        path = self.frames[min(self.index, len(self.frames) - 1)]
        self.index = (self.index + 1) % len(self.frames) if self.loop else self.index + 1
        bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if bgr is None:
            raise RobotError(f"cannot read the frame {path}")
        z = None
        if depth:
            units = cv2.imread(str(path.with_suffix(".depth.png")), cv2.IMREAD_UNCHANGED)
            if units is None or units.dtype != np.uint16:
                raise RobotError(f"{path.with_suffix('.depth.png')}: expected a 16-bit depth PNG")
            z = units.astype(np.float32) * np.float32(self.depth_scale)
        k = self.intrinsics
        if bgr.shape[:2] != (k.height, k.width):
            raise RobotError(
                f"{path}: {bgr.shape[1]}x{bgr.shape[0]}, camera.yaml says {k.width}x{k.height}"
            )
        return CameraFrame(
            bgr[..., ::-1].copy(), z, k, self.camera_in_world, time=float(self.index)
        )

    def close(self) -> None:
        """Nothing to release (files are read per frame)."""
