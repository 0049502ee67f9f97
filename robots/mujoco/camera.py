"""Render the cell's RGB-D camera with one reused ``mujoco.Renderer``.

Rendering is offscreen without a display (``tracer_bt.robots.gl.headless_gl`` chooses EGL when
the package is imported). The renderer is created once per camera object and reused: creating a
GL context per frame would cost more than the frame. Shadows are off in the model: measured here,
they are nearly the whole cost of a frame.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from tracer_bt.robots.camera import intrinsics_from_fovy
from tracer_bt.robots.models import CAMERA_NAME

from tracer_bt.errors import RobotError
from tracer_bt.geometry import Pose, matrix_to_quat
from tracer_bt.protocols import CameraIntrinsics

if TYPE_CHECKING:
    import mujoco

__all__ = ["MujocoCamera", "camera_in_world", "segmentation_id"]

# MuJoCo cameras look along -z with y up; the OpenCV optical frame has y down, z forward.
_MJ_TO_OPTICAL = np.diag([1.0, -1.0, -1.0])


def camera_in_world(model: mujoco.MjModel, data: mujoco.MjData, name: str = CAMERA_NAME) -> Pose:
    """Ground-truth optical frame (OpenCV convention) of a MuJoCo camera in world."""
    cid = model.camera(name).id
    rot = data.cam_xmat[cid].reshape(3, 3) @ _MJ_TO_OPTICAL
    return Pose(data.cam_xpos[cid].copy(), matrix_to_quat(rot))


def segmentation_id(model: mujoco.MjModel, kind: str, index: int) -> int:
    """Segmentation pixel value of a geom (its id) or a flex (``ngeom + flex id``)."""
    if kind == "geom":
        return int(index)
    if kind == "flex":
        return int(model.ngeom + index)
    raise RobotError(f"segmentation ids exist for 'geom' and 'flex', not {kind!r}")


class MujocoCamera:
    """RGB, depth and segmentation of one model camera at a fixed size."""

    def __init__(self, model, name: str = CAMERA_NAME, width: int = 640, height: int = 480):
        import mujoco

        self._mj = mujoco
        try:
            self.camera_id = model.camera(name).id
        except KeyError as e:
            names = [model.camera(i).name for i in range(model.ncam)]
            raise RobotError(f"model has no camera {name!r}; cameras: {names}") from e
        self.model, self.name = model, name
        fovy = float(model.cam_fovy[self.camera_id])
        self.intrinsics: CameraIntrinsics = intrinsics_from_fovy(fovy, width, height)
        self._renderer = mujoco.Renderer(model, height=height, width=width)

    def render(
        self, data: mujoco.MjData, *, depth: bool = True, segmentation: bool = True
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """(rgb (H, W, 3) uint8, depth (H, W) float32 [m] or None, seg (H, W) int32 or None)."""
        r = self._renderer
        r.update_scene(data, camera=self.camera_id)
        rgb = r.render().copy()
        z = seg = None
        if depth:
            r.enable_depth_rendering()
            r.update_scene(data, camera=self.camera_id)
            z = r.render().astype(np.float32)
            r.disable_depth_rendering()
            z[z >= self.model.stat.extent * self.model.vis.map.zfar * 0.999] = 0.0
        if segmentation:
            r.enable_segmentation_rendering()
            r.update_scene(data, camera=self.camera_id)
            raw = r.render()
            r.disable_segmentation_rendering()
            seg = self._ids(raw)
        return rgb, z, seg

    def _ids(self, raw: np.ndarray) -> np.ndarray:
        obj, typ = raw[..., 0].astype(np.int32), raw[..., 1]
        out = np.full(obj.shape, -1, dtype=np.int32)
        geom = typ == int(self._mj.mjtObj.mjOBJ_GEOM)
        flex = typ == int(self._mj.mjtObj.mjOBJ_FLEX)
        out[geom] = obj[geom]
        out[flex] = self.model.ngeom + obj[flex]
        return out

    def close(self) -> None:
        self._renderer.close()
