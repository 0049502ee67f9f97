"""The robot stack: the dual-arm GoFa cell, kinematics, trajectories, MuJoCo and ABB backends.

Importing ``robots`` is cheap: each name below is imported on first use (MuJoCo, Pinocchio,
Ruckig and OpenCV load only when a name that needs them is touched).

    from robots import MujocoRobot, cell_spec, top_down_pose
    robot = MujocoRobot(cell_spec().compile())
    handle = robot.move_poses({"left": top_down_pose([0.5, 0.2, 0.05], 0.0)})
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = [
    "ARMS",
    "CELL_XML",
    "AbbRobot",
    "ArmKinematics",
    "CollisionChecker",
    "Handle",
    "IKError",
    "JointLimits",
    "MotionStreamer",
    "MujocoRobot",
    "TrajectoryError",
    "arm_kinematics",
    "arm_limits",
    "cell_limits",
    "cell_spec",
    "check_limits",
    "deproject",
    "load_hand_eye",
    "plan_brake",
    "plan_joint_motion",
    "plan_linear",
    "project",
    "sample",
    "top_down_pose",
]

_WHERE = {
    "ARMS": "robots.models",
    "CELL_XML": "robots.models",
    "cell_spec": "robots.models",
    "AbbRobot": "robots.abb.robot",
    "ArmKinematics": "robots.kinematics",
    "CollisionChecker": "robots.collision",
    "IKError": "robots.kinematics",
    "arm_kinematics": "robots.kinematics",
    "top_down_pose": "robots.kinematics",
    "Handle": "robots.handles",
    "JointLimits": "robots.limits",
    "arm_limits": "robots.limits",
    "cell_limits": "robots.limits",
    "MotionStreamer": "robots.motion",
    "MujocoRobot": "robots.mujoco.robot",
    "TrajectoryError": "robots.trajectory",
    "check_limits": "robots.trajectory",
    "plan_brake": "robots.trajectory",
    "plan_joint_motion": "robots.trajectory",
    "sample": "robots.trajectory",
    "plan_linear": "robots.cartesian",
    "deproject": "robots.camera",
    "project": "robots.camera",
    "load_hand_eye": "robots.camera",
}


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        return getattr(importlib.import_module(_WHERE[name]), name)
    raise AttributeError(f"module 'robots' has no attribute {name!r}")
