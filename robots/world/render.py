"""Render a camera of the simulated cell into a :class:`tracer_bt.protocols.CameraFrame`.

Used by ``tracer-bt scene``, the world's tests and benchmarks. The optical frame follows OpenCV
(x right, y down, z forward): MuJoCo's camera frame (x right, y up, looking along -z) with its
y and z axes flipped. Intrinsics come from the camera's vertical field of view.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from tracer_bt.geometry import Pose
from tracer_bt.protocols import CameraFrame, CameraIntrinsics

if TYPE_CHECKING:
    import mujoco

__all__ = ["FrameRenderer", "intrinsics_from_fovy", "camera_pose"]


def intrinsics_from_fovy(fovy_deg: float, width: int, height: int) -> CameraIntrinsics:
    """Pinhole intrinsics [px] of a MuJoCo camera of vertical field of view ``fovy_deg``."""
    f = 0.5 * height / np.tan(np.radians(fovy_deg) / 2)
    return CameraIntrinsics(fx=f, fy=f, cx=width / 2, cy=height / 2, width=width, height=height)


def camera_pose(data: mujoco.MjData, cam_id: int) -> Pose:
    """Optical frame (OpenCV) of camera ``cam_id`` in world, from ``data.cam_xpos/xmat``."""
    rot = data.cam_xmat[cam_id].reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
    return Pose.from_matrix(
        np.block([[rot, data.cam_xpos[cam_id][:, None]], [np.zeros((1, 3)), np.ones((1, 1))]])
    )


class FrameRenderer:
    """RGB, depth and segmentation of one camera at one size (one ``mujoco.Renderer``)."""

    def __init__(
        self, model: mujoco.MjModel, camera: str = "ego_camera", width: int = 640, height: int = 480
    ):
        import mujoco

        self.model = model
        self.cam_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if self.cam_id < 0:
            names = [model.camera(i).name for i in range(model.ncam)]
            raise ValueError(f"no camera {camera!r} in the model; cameras: {names}")
        self.renderer = mujoco.Renderer(model, height=height, width=width)
        self.intrinsics = intrinsics_from_fovy(float(model.cam_fovy[self.cam_id]), width, height)

    def render(self, data: mujoco.MjData, *, segmentation: bool = True) -> CameraFrame:
        """One frame; ``segmentation`` (H, W) holds MuJoCo object ids (-1 background)."""
        import mujoco

        mujoco.mj_forward(self.model, data)  # flexvert_xpos / xpos are stale after mj_step
        r = self.renderer
        r.update_scene(data, camera=self.cam_id)
        rgb = r.render().copy()
        r.enable_depth_rendering()
        depth = r.render().astype(np.float32)
        r.disable_depth_rendering()
        seg = None
        if segmentation:
            r.enable_segmentation_rendering()
            seg = r.render()[..., 0].astype(np.int32)
            r.disable_segmentation_rendering()
        return CameraFrame(
            rgb=rgb,
            depth=depth,
            intrinsics=self.intrinsics,
            camera_in_world=camera_pose(data, self.cam_id),
            time=float(data.time),
            segmentation=seg,
        )

    def close(self) -> None:
        """Free the GL context."""
        self.renderer.close()
