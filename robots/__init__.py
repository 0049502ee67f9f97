"""The robot stack: the dual-arm GoFa cell, kinematics, trajectories, MuJoCo and ABB backends.

Importing ``robots`` is cheap: each name below is imported on first use (MuJoCo, Pinocchio,
Ruckig and OpenCV load only when a name that needs them is touched).

    from tracer_bt.robots import MujocoRobot, cell_spec, top_down_pose
    robot = MujocoRobot(cell_spec().compile())
    handle = robot.move_poses({"left": top_down_pose([0.5, 0.2, 0.05], 0.0)})
"""

from __future__ import annotations

import importlib
from typing import Any

from tracer_bt.robots.gl import headless_gl

headless_gl()  # before anything below imports mujoco (robots/gl.py says why)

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
    "headless_gl",
    "load_hand_eye",
    "plan_brake",
    "plan_joint_motion",
    "plan_linear",
    "project",
    "sample",
    "top_down_pose",
]

_WHERE = {
    "ARMS": "tracer_bt.robots.models",
    "CELL_XML": "tracer_bt.robots.models",
    "cell_spec": "tracer_bt.robots.models",
    "AbbRobot": "tracer_bt.robots.abb.robot",
    "ArmKinematics": "tracer_bt.robots.kinematics",
    "CollisionChecker": "tracer_bt.robots.collision",
    "IKError": "tracer_bt.robots.kinematics",
    "arm_kinematics": "tracer_bt.robots.kinematics",
    "top_down_pose": "tracer_bt.robots.kinematics",
    "Handle": "tracer_bt.robots.handles",
    "JointLimits": "tracer_bt.robots.limits",
    "arm_limits": "tracer_bt.robots.limits",
    "cell_limits": "tracer_bt.robots.limits",
    "MotionStreamer": "tracer_bt.robots.motion",
    "MujocoRobot": "tracer_bt.robots.mujoco.robot",
    "TrajectoryError": "tracer_bt.robots.trajectory",
    "check_limits": "tracer_bt.robots.trajectory",
    "plan_brake": "tracer_bt.robots.trajectory",
    "plan_joint_motion": "tracer_bt.robots.trajectory",
    "sample": "tracer_bt.robots.trajectory",
    "plan_linear": "tracer_bt.robots.cartesian",
    "deproject": "tracer_bt.robots.camera",
    "project": "tracer_bt.robots.camera",
    "load_hand_eye": "tracer_bt.robots.camera",
}


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        return getattr(importlib.import_module(_WHERE[name]), name)
    raise AttributeError(f"module 'robots' has no attribute {name!r}")
