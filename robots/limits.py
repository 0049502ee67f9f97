"""Joint limits of the cell: positions and speeds from the MJCF, acceleration and jerk from YAML.

One source per number: the model file holds what the GoFa datasheet gives (ranges, speeds,
as ``<numeric name="max_speed_<joint>">``); ``robots/config/limits.yaml`` holds what it does not
(acceleration, jerk, the speed scale for normal motion, Cartesian limits). The XML is read with
ElementTree so that loading limits never imports MuJoCo.

Two sets: the handling limits (an arm whose gripper is closed lifts, carries and lays cloth,
whose motion shapes the fold) and the faster ``free_space`` ones (an open gripper carries
nothing: approach, descent to a grasp, retreat, home), both inside the datasheet speeds.
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from tracer_bt.robots.models import ARMS, CELL_XML, arm_joint_names, check_arm

from tracer_bt.errors import RobotError

__all__ = [
    "LIMITS_YAML",
    "CartesianLimits",
    "JointLimits",
    "arm_limits",
    "cartesian_limits",
    "cell_limits",
]

LIMITS_YAML: Path = Path(__file__).with_name("config") / "limits.yaml"


@dataclass(frozen=True)
class JointLimits:
    """Limits of a set of joints, each (n,): position [rad], velocity [rad/s], acc, jerk.

    ``velocity`` is the planning speed (datasheet speed x ``velocity_scale``);
    ``hard_velocity`` the datasheet speed that a controller must never exceed.
    """

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    hard_velocity: np.ndarray

    @property
    def dof(self) -> int:
        return len(self.names)

    def stack(self, other: JointLimits) -> JointLimits:
        """These joints followed by ``other``'s (e.g. left arm + right arm = 12 DoF)."""
        return JointLimits(
            self.names + other.names,
            *(np.concatenate([getattr(self, f), getattr(other, f)]) for f in _ARRAYS),
        )

    def scaled(self, factor: float) -> JointLimits:
        """Velocity, acceleration and jerk scaled by ``factor``, ``factor**2``, ``factor**3``."""
        if not 0.0 < factor <= 1.0:
            raise RobotError(f"limit scale must be in (0, 1], got {factor}")
        return JointLimits(
            self.names,
            self.lower,
            self.upper,
            self.velocity * factor,
            self.acceleration * factor**2,
            self.jerk * factor**3,
            self.hard_velocity,
        )

    def within_position(self, q: np.ndarray, tol: float = 1e-9) -> bool:
        """Whether ``q`` (n,) lies inside [lower, upper] (with ``tol`` [rad])."""
        q = np.asarray(q)
        return bool(np.all(q >= self.lower - tol) and np.all(q <= self.upper + tol))


_ARRAYS = ("lower", "upper", "velocity", "acceleration", "jerk", "hard_velocity")


@dataclass(frozen=True)
class CartesianLimits:
    """TCP limits for linear moves: velocity [m/s], acceleration [m/s^2], jerk [m/s^3]."""

    velocity: float
    acceleration: float
    jerk: float


@functools.cache
def _model_joints(path: str) -> dict[str, tuple[float, float, float]]:
    """{joint: (lower, upper, max_speed)} read from the MJCF file."""
    root = ET.parse(path).getroot()
    speeds = {
        n.get("name", "").removeprefix("max_speed_"): float(n.get("data", "nan"))
        for n in root.iter("numeric")
        if n.get("name", "").startswith("max_speed_")
    }
    joints = {}
    for j in root.iter("joint"):
        name = j.get("name", "")
        if name in speeds:
            lo, hi = (float(x) for x in j.get("range", "nan nan").split())
            joints[name] = (lo, hi, speeds[name])
    return joints


@functools.cache
def _yaml(path: str) -> dict:
    with open(path, encoding="utf-8") as f:
        return yaml.safe_load(f)


def _section(config: Path, free: bool) -> tuple[dict, str]:
    """The YAML's handling limits, or its ``free_space`` ones (missing keys fall back to the
    handling values), with the key prefix that error messages name.
    """
    cfg = _yaml(str(config))
    if not free:
        return cfg, ""
    free_cfg = cfg.get("free_space") or {}
    if not isinstance(free_cfg, dict):
        raise RobotError(f"{config}: free_space must be a mapping, got {free_cfg!r}")
    return {**cfg, **free_cfg}, "free_space." if "free_space" in cfg else ""


def arm_limits(
    arm: str, *, free: bool = False, model_xml: Path = CELL_XML, config: Path = LIMITS_YAML
) -> JointLimits:
    """Limits of ``arm``'s six joints (base to flange); ``free``: the free-space set."""
    check_arm(arm)
    joints = _model_joints(str(model_xml))
    cfg, where = _section(config, free)
    names = arm_joint_names(arm)
    missing = [n for n in names if n not in joints]
    if missing:
        raise RobotError(f"{model_xml} lacks range or max_speed for joints {missing}")
    lo, hi, vmax = (np.array([joints[n][i] for n in names]) for i in range(3))
    acc = np.asarray(cfg["acceleration"], dtype=float)
    jerk = np.asarray(cfg["jerk"], dtype=float)
    if acc.shape != (6,) or jerk.shape != (6,):
        raise RobotError(f"{config}: {where}acceleration and {where}jerk need 6 values each")
    scale = float(cfg.get("velocity_scale", 1.0))
    if not 0.0 < scale <= 1.0:
        raise RobotError(
            f"{config}: {where}velocity_scale must be in (0, 1] (1 = the datasheet speed), "
            f"got {scale}"
        )
    return JointLimits(names, lo, hi, vmax * scale, acc, jerk, vmax)


def cell_limits(arms: tuple[str, ...] = ARMS, *, free: bool = False) -> JointLimits:
    """Limits of the named arms' joints stacked in order (12 DoF for both)."""
    limits = arm_limits(arms[0], free=free)
    for arm in arms[1:]:
        limits = limits.stack(arm_limits(arm, free=free))
    return limits


def cartesian_limits(config: Path = LIMITS_YAML, *, free: bool = False) -> CartesianLimits:
    """TCP limits for linear moves, from the YAML; ``free``: the free-space set."""
    cfg, _ = _section(config, free)
    c = cfg["cartesian"]
    return CartesianLimits(float(c["velocity"]), float(c["acceleration"]), float(c["jerk"]))
