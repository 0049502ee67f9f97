"""tracer-bt: behaviour trees for deformable-object manipulation (the TRACER method).

Import-light on purpose: nothing here pulls torch, mujoco or pinocchio.
"""

from tracer_bt.errors import (
    Diagnostic,
    PerceptionError,
    RobotError,
    SkillError,
    TracerError,
    TreeLoadError,
    VLMError,
)
from tracer_bt.geometry import Pose
from tracer_bt.skill import Skill, register_skill

__version__ = "0.1.0"

__all__ = [
    "Diagnostic",
    "PerceptionError",
    "Pose",
    "RobotError",
    "Skill",
    "SkillError",
    "TracerError",
    "TreeLoadError",
    "VLMError",
    "register_skill",
]
