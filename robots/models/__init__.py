"""The dual-arm GoFa cell: one MJCF file for MuJoCo and Pinocchio, and the names in it.

``CELL_XML`` is the path; ``cell_spec()`` returns a fresh, editable ``mujoco.MjSpec`` of it
(the world engineer adds garments to it, then compiles). The naming helpers are the one place
that spells joint, site and actuator names (docs/contracts.md).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tracer_bt.errors import RobotError, did_you_mean

if TYPE_CHECKING:  # mujoco is heavy: imported only when a spec is built
    import mujoco

__all__ = [
    "ARMS",
    "CAMERA_NAME",
    "CELL_XML",
    "arm_joint_names",
    "cell_spec",
    "check_arm",
    "finger_joint_names",
    "gripper_actuator",
    "gripper_body",
    "home_joints",
    "tcp_site",
]

CELL_XML: Path = Path(__file__).with_name("gofa_dual") / "cell.xml"
ARMS: tuple[str, ...] = ("left", "right")
CAMERA_NAME = "ego_camera"
GRIPPER_MAX_OPENING = 0.08  # [m] between the fingers


def check_arm(arm: str) -> str:
    """Return ``arm`` if it names an arm of the cell, else raise RobotError with the options."""
    if arm not in ARMS:
        hint = did_you_mean(arm, ARMS)
        raise RobotError(
            f"unknown arm {arm!r}; the cell has {list(ARMS)}" + (f" ({hint})" if hint else "")
        )
    return arm


def arm_joint_names(arm: str) -> tuple[str, ...]:
    """The six revolute joints of ``arm``, base to flange: ``<arm>_joint_1..6``."""
    check_arm(arm)
    return tuple(f"{arm}_joint_{i}" for i in range(1, 7))


def finger_joint_names(arm: str) -> tuple[str, str]:
    """The two slide joints of ``arm``'s gripper (each 0..0.04 m; opening = their sum)."""
    check_arm(arm)
    return (f"{arm}_finger_a", f"{arm}_finger_b")


def tcp_site(arm: str) -> str:
    """Site between the fingertips; its z axis points out of the gripper."""
    return f"{check_arm(arm)}_tcp"


def gripper_body(arm: str) -> str:
    """The hand body; its frame coincides with the TCP site (grasp equalities attach here)."""
    return f"{check_arm(arm)}_gripper"


def gripper_actuator(arm: str) -> str:
    """Position actuator whose ctrl is the finger opening [m] in 0..0.08."""
    return f"{check_arm(arm)}_gripper"


def home_joints(path: Path = CELL_XML) -> dict[str, np.ndarray]:
    """Joints (6,) [rad] of each arm in the model's ``home`` keyframe (read without MuJoCo)."""
    import xml.etree.ElementTree as ET

    root = ET.parse(path).getroot()
    key = next((k for k in root.iter("key") if k.get("name") == "home"), None)
    if key is None:
        raise RobotError(f"{path} has no keyframe named 'home'")
    order = [j.get("name", "") for j in root.find("worldbody").iter("joint")]
    qpos = [float(x) for x in key.get("qpos", "").split()]
    if len(qpos) != len(order):
        raise RobotError(f"{path}: home qpos has {len(qpos)} values for {len(order)} joints")
    value = dict(zip(order, qpos))
    return {a: np.array([value[j] for j in arm_joint_names(a)]) for a in ARMS}


def cell_spec() -> mujoco.MjSpec:
    """A fresh editable spec of the cell (arms, grippers, table, camera, lights)."""
    import mujoco

    return mujoco.MjSpec.from_file(str(CELL_XML))
