"""A minimal cell for developing and testing the world without the robot model.

It has exactly the names the world relies on (docs/contracts.md): a table whose top is z = 0,
the ``ego_camera`` (640x480, fovy 42.5 deg, behind the table looking at the workspace centre),
mocap bodies ``left_gripper`` / ``right_gripper`` with ``left_tcp`` / ``right_tcp`` sites, and
shadows off. ``make_world`` works on any spec with these names, the real cell included.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from tracer_bt.geometry import matrix_to_quat

if TYPE_CHECKING:
    import mujoco

__all__ = ["fixture_spec", "look_at_quat", "CAMERA_POS", "CAMERA_TARGET"]

CAMERA_POS = (0.05, 0.0, 0.95)
CAMERA_TARGET = (0.5, 0.0, 0.0)


def look_at_quat(pos: np.ndarray, target: np.ndarray) -> np.ndarray:
    """MuJoCo camera quaternion (w, x, y, z) looking from ``pos`` at ``target`` with z up.

    A MuJoCo camera looks along its -z axis with +y up in the image.
    """
    forward = np.asarray(target, float) - np.asarray(pos, float)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    return matrix_to_quat(np.stack([right, up, -forward], axis=1))


def fixture_spec(timestep: float = 0.002) -> mujoco.MjSpec:
    """A fresh spec of the minimal test cell (table, camera, two mocap grippers)."""
    import mujoco

    spec = mujoco.MjSpec()
    spec.modelname = "world_fixture"
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.visual.quality.shadowsize = 0
    spec.visual.quality.offsamples = 0  # no multisampling: most of a software render's cost
    spec.visual.global_.offwidth = 640
    spec.visual.global_.offheight = 480
    spec.worldbody.add_light(
        pos=[0.5, 0.0, 2.0], dir=[0, 0, -1], castshadow=False, diffuse=[0.6, 0.6, 0.6]
    )
    spec.worldbody.add_light(
        pos=[-0.3, 0.5, 1.5], dir=[0.5, -0.3, -1], castshadow=False, diffuse=[0.3, 0.3, 0.3]
    )
    spec.worldbody.add_geom(
        name="table",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.45, 0.6, 0.02],
        pos=[0.55, 0.0, -0.02],
        rgba=[0.55, 0.45, 0.35, 1.0],
        friction=[0.8, 0.005, 0.0001],
    )
    spec.worldbody.add_camera(
        name="ego_camera",
        pos=list(CAMERA_POS),
        fovy=42.5,
        quat=list(look_at_quat(CAMERA_POS, CAMERA_TARGET)),
        resolution=[640, 480],
    )
    for arm, y in (("left", 0.33), ("right", -0.33)):
        body = spec.worldbody.add_body(name=f"{arm}_gripper", mocap=True, pos=[0.3, y, 0.35])
        body.add_geom(
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.01, 0.03, 0.01],
            contype=0,
            conaffinity=0,
            rgba=[0.2, 0.2, 0.2, 1.0],
        )
        body.add_site(name=f"{arm}_tcp", pos=[0.0, 0.0, 0.0])
    return spec
