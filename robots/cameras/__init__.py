"""RGB-D cameras for backends without a simulator: recorded frames and Intel RealSense.

A camera source gives :class:`tracer_bt.protocols.CameraFrame` s (RGB, depth [m], intrinsics and
the optical frame in the world from the hand-eye file), the same frames the MuJoCo backend
renders, so camera-based skills run unchanged on ``--backend abb``:

- :class:`RecordedCamera` replays a folder of frames (:func:`save_frames` writes one, e.g. from
  a simulated run), for tests and dry runs against the EGM stub;
- :class:`RealSenseCamera` reads a D435i-class camera through ``pyrealsense2`` (depth aligned to
  colour), or plays a ``.bag`` / ``.db3`` recording.

:func:`open_camera` builds one from a spec string (``recorded:DIR``, ``realsense``,
``realsense:SERIAL``, ``realsense:FILE.db3``).
"""

from tracer_bt.robots.cameras.open import CAMERA_KINDS, open_camera
from tracer_bt.robots.cameras.realsense import RealSenseCamera
from tracer_bt.robots.cameras.recorded import RecordedCamera, save_frames

__all__ = ["CAMERA_KINDS", "RealSenseCamera", "RecordedCamera", "open_camera", "save_frames"]
