"""The small contracts that the other packages implement.

tracer_bt owns these so that dependencies point one way (skills -> tracer_bt, perception,
robots) and so that ``tracer-bt validate`` / ``show`` never import torch, mujoco or pinocchio.

Frames and units: every pose is expressed in the cell's ``world`` frame (z up, metres) unless
a name says otherwise; joint values are radians; images are (H, W, 3) uint8 RGB and (H, W)
float32 depth in metres (0 where invalid).
"""

from __future__ import annotations

import inspect
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np

from tracer_bt.failures import Failure
from tracer_bt.geometry import Pose

__all__ = [
    "AffordanceModel",
    "ArmState",
    "CameraFrame",
    "CameraIntrinsics",
    "Measure",
    "MotionHandle",
    "Robot",
    "RobotState",
    "Session",
    "VLM",
    "VLMAnswer",
    "VLMQuery",
    "World",
    "camera_frame",
]

ARMS = ("left", "right")


# --------------------------------------------------------------------------- robot


@dataclass(frozen=True)
class ArmState:
    """One arm: joints (6,) [rad], joint velocities (6,) [rad/s], TCP pose in world, gripper."""

    q: np.ndarray
    dq: np.ndarray
    tcp: Pose
    gripper_opening: float  # [m] between the fingers
    holding: bool = False  # the backend believes something is in the gripper


@dataclass(frozen=True)
class RobotState:
    """Both arms at one instant; ``time`` is the backend's clock [s]."""

    time: float
    arms: Mapping[str, ArmState]
    faults: tuple[str, ...] = ()


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics [px] of an image of ``width`` x ``height``."""

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    def as_matrix(self) -> np.ndarray:
        """K (3, 3)."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class CameraFrame:
    """One RGB-D frame and where it was taken from.

    ``camera_in_world`` is the optical frame (x right, y down, z forward, OpenCV convention)
    expressed in the world frame, as read from the hand-eye calibration.
    """

    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray | None  # (H, W) float32 [m]; None only if the caller asked for none
    intrinsics: CameraIntrinsics
    camera_in_world: Pose
    time: float = 0.0
    segmentation: np.ndarray | None = None  # (H, W) int, simulator only (-1 background)


@runtime_checkable
class MotionHandle(Protocol):
    """A command in flight. Never blocks; poll it from a tick."""

    @property
    def done(self) -> bool:
        """True once the command has ended: reached, cancelled to rest, or failed."""
        ...

    @property
    def progress(self) -> float:
        """Fraction of the planned duration elapsed, in [0, 1]."""
        ...

    @property
    def error(self) -> str | None:
        """Why the command failed (``None`` while fine or when it succeeded)."""
        ...

    @property
    def failure(self) -> Failure | None:
        """Why the command failed as a kind to branch on and the same message as ``error``
        (``None`` while fine or when it succeeded); see :mod:`tracer_bt.failures`.
        """
        ...

    def cancel(self) -> None:
        """Brake to rest with jerk-limited deceleration; ``done`` turns true once stopped."""
        ...


@runtime_checkable
class Robot(Protocol):
    """A dual-arm robot, simulated or real. All commands return at once with a handle."""

    arms: tuple[str, ...]

    def state(self) -> RobotState:
        """The latest joint, TCP and gripper state (what the backend last measured)."""
        ...

    def move_joints(self, targets: Mapping[str, Sequence[float]]) -> MotionHandle:
        """Move the named arms to joint targets [rad], time-synchronised."""
        ...

    def move_poses(self, targets: Mapping[str, Pose], *, linear: bool = False) -> MotionHandle:
        """Move the named arms' TCPs to world poses (IK inside); ``linear`` follows a line."""
        ...

    def set_gripper(self, arm: str, close: bool) -> MotionHandle:
        """Close (``close=True``) or open one arm's gripper; ``done`` once it has finished."""
        ...

    def stop(self) -> MotionHandle:
        """Jerk-limited brake of both arms to rest; cancels whatever is running."""
        ...

    def camera(self, *, depth: bool = True, segmentation: bool = True) -> CameraFrame:
        """The latest RGB-D frame of the egocentric camera, with intrinsics and its pose.

        ``depth=False`` / ``segmentation=False`` let a backend skip rendering what the caller
        does not need (``depth`` and ``segmentation`` are then None); a backend may ignore them.
        Callers go through :func:`camera_frame`, which also serves backends written before
        these keywords existed.
        """
        ...

    def faults(self) -> tuple[str, ...]:
        """Active faults, one message each (empty while the robot is healthy)."""
        ...

    def spin(self, dt: float) -> None:
        """Advance the backend's own time by ``dt`` [s].

        Simulated backends step their physics here (the runner calls it once per tick, so a
        run is deterministic and can go faster than real time); real backends stream on their
        own thread and do nothing.
        """
        ...

    def close(self) -> None:
        """Release the backend (threads, sockets, the simulation); the robot is unusable after."""
        ...


# --------------------------------------------------------------------------- perception


@runtime_checkable
class AffordanceModel(Protocol):
    """Affordance grounding: one heatmap per (image, affordance)."""

    def predict(
        self, frame: CameraFrame, affordance: str, object_name: str | None = None
    ) -> np.ndarray:
        """Heatmap (H, W) float32 in [0, 1] over the frame's image."""
        ...


# --------------------------------------------------------------------------- VLM


@dataclass(frozen=True)
class VLMQuery:
    """A question about the object in view, with the answers the tree accepts.

    ``topic`` is the blackboard key the answer goes to; oracle backends answer by topic.
    ``image`` is the RGB image; ``frame`` the whole RGB-D frame when the backend asked for depth
    (a VLM with ``needs_depth = True``; never with segmentation). ``context`` holds what the
    tree concluded so far (``{"layer": "attribute", "concluded": {"category": "dress"}}``),
    which TA-CoT prompting puts into the prompt.
    """

    question: str
    answers: tuple[str, ...]
    topic: str
    image: np.ndarray | None = None
    context: Mapping[str, object] = field(default_factory=dict)
    frame: CameraFrame | None = None

    @property
    def images(self) -> tuple[np.ndarray, ...]:
        """The images the question is about (one RGB image today; empty without a camera)."""
        return () if self.image is None else (self.image,)


@dataclass(frozen=True)
class VLMAnswer:
    """The chosen answer (always one of the query's answers), a confidence, the raw text and
    how long the backend took [s] (0 when it did not say).
    """

    answer: str
    confidence: float = 1.0
    raw: str = ""
    latency_s: float = 0.0


@runtime_checkable
class VLM(Protocol):
    """A vision-language backend. ``ask`` may block: the tree runs it off the tick."""

    def ask(self, query: VLMQuery) -> VLMAnswer:
        """Answer ``query`` with one of ``query.answers``.

        Raises:
            VLMError: the backend failed or could not choose an allowed answer.
        """
        ...


# --------------------------------------------------------------------------- world


@dataclass(frozen=True)
class Measure:
    """A state measure: its value, the threshold, and whether it passes."""

    name: str
    value: float
    threshold: float
    passed: bool
    detail: Mapping[str, float] = field(default_factory=dict)


@runtime_checkable
class World(Protocol):
    """Ground truth of a simulated scene, for oracle providers and success measures."""

    object_name: str

    def affordance_map(self, frame: CameraFrame, affordance: str) -> np.ndarray:
        """GT soft heatmap (H, W) in [0, 1] for the frame, occlusion-aware."""
        ...

    def object_mask(self, frame: CameraFrame) -> np.ndarray:
        """Object mask (H, W) bool of the frame."""
        ...

    def measure(self, name: str) -> Measure:
        """The named state measure (one of :meth:`measures`) of the scene now."""
        ...

    def measures(self) -> tuple[str, ...]:
        """Names of the measures this world computes (what ``task.success`` may name)."""
        ...

    def fact(self, topic: str) -> str | None:
        """The true answer to a VLM topic (``category``, ``final_fold``, ...) in the scene now.

        ``None`` when the world cannot tell (a topic it does not know): the oracle VLM then
        refuses to answer rather than guess.
        """
        ...


# --------------------------------------------------------------------------- session


@runtime_checkable
class Session(Protocol):
    """What a backend's ``open(task, options)`` returns: one run's robot, world and record.

    The runner ticks ``robot``, gives ``world`` to oracle providers and to the success measure,
    journals ``describe()`` (enough to repeat the run: seed, texture, ports) and takes
    ``snapshot``s before and after. ``close()`` is always called, even after a failed run.
    """

    robot: Robot
    world: World | None  # None on a real cell (no ground truth)
    realtime: bool  # the runner paces ticks to the wall clock

    def describe(self) -> Mapping[str, object]:
        """How the session was set up, as JSON-able values (the journal's ``session``)."""
        ...

    def snapshot(self, path: str | Path) -> Path:
        """Save the camera's RGB image as PNG at ``path``; raise when there is no camera."""
        ...

    def close(self) -> None:
        """Brake and release the robot, stop recordings; the session is unusable after."""
        ...


def camera_frame(robot: Robot, *, depth: bool = True, segmentation: bool = True) -> CameraFrame:
    """``robot.camera(depth=..., segmentation=...)``, or ``robot.camera()`` for a backend
    written before those keywords existed (it then returns everything).

    Asking only for what is used matters: a MuJoCo frame at 640x480 costs ~33 ms in full,
    ~24 ms without segmentation and ~9 ms as RGB alone, against a 20 ms tick.
    """
    try:
        params: Iterable[inspect.Parameter] = inspect.signature(robot.camera).parameters.values()
    except (TypeError, ValueError):  # a builtin or C-implemented camera(): no keywords known
        params = ()
    if any(p.name == "depth" or p.kind is p.VAR_KEYWORD for p in params):
        return robot.camera(depth=depth, segmentation=segmentation)
    return robot.camera()
