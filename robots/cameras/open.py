"""A camera from a spec string: what ``--set camera=...`` on the ABB backend takes."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from tracer_bt.robots.camera import HAND_EYE_YAML

from tracer_bt.errors import RobotError, did_you_mean

__all__ = ["CAMERA_KINDS", "open_camera"]

#: spec kind -> what follows the colon.
CAMERA_KINDS = {
    "recorded": "a frame recording folder (save_frames)",
    "realsense": "nothing (first device), a serial number, or a .bag / .db3 recording",
}


def open_camera(spec: str, hand_eye: Path | str = HAND_EYE_YAML) -> Any:
    """``recorded:DIR``, ``realsense``, ``realsense:SERIAL`` or ``realsense:FILE.bag|.db3``.

    Raises:
        RobotError: for an unknown kind (with a did-you-mean) or a camera that cannot open.
    """
    kind, _, rest = spec.partition(":")
    if kind == "recorded":
        from tracer_bt.robots.cameras.recorded import RecordedCamera

        if not rest:
            raise RobotError("camera 'recorded' needs a folder: recorded:DIR")
        return RecordedCamera(rest, hand_eye=hand_eye)
    if kind == "realsense":
        from tracer_bt.robots.cameras.realsense import RealSenseCamera

        if rest.endswith((".bag", ".db3")):
            return RealSenseCamera(bag=rest, hand_eye=hand_eye)
        return RealSenseCamera(serial=rest or None, hand_eye=hand_eye)
    hint = did_you_mean(kind, list(CAMERA_KINDS))
    options = "; ".join(f"{k}: {v}" for k, v in CAMERA_KINDS.items())
    raise RobotError(
        f"unknown camera {kind!r}" + (f" ({hint})" if hint else "") + f"; choose from {options}"
    )
