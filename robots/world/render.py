"""A :class:`CameraFrame` from the cell's camera without a robot (scene previews, tests, bench).

``MujocoRobot.camera()`` is the runtime path; this is the same rendering
(``tracer_bt.robots.mujoco.MujocoCamera``) for a bare model and data, with the simulator's
ground-truth
camera pose, e.g. on the world's own test fixture that has no arms.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from tracer_bt.protocols import CameraFrame

if TYPE_CHECKING:
    import mujoco
    from tracer_bt.robots.mujoco.camera import MujocoCamera

__all__ = ["render_frame"]


def render_frame(camera: MujocoCamera, data: mujoco.MjData) -> CameraFrame:
    """Render RGB, depth and segmentation of ``camera`` for ``data`` (kinematics refreshed)."""
    import mujoco
    from tracer_bt.robots.mujoco.camera import camera_in_world

    mujoco.mj_forward(camera.model, data)  # positions are one step stale after mj_step
    rgb, depth, seg = camera.render(data)
    return CameraFrame(
        rgb,
        depth,
        camera.intrinsics,
        camera_in_world(camera.model, data, camera.name),
        float(data.time),
        seg,
    )
