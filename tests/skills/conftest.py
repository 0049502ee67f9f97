"""Test doubles for skills: a fake dual-arm robot whose commands finish after N spins."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest

from tracer_bt.errors import RobotError
from tracer_bt.failures import Failure, FailureKind
from tracer_bt.geometry import Pose
from tracer_bt.protocols import ArmState, CameraFrame, CameraIntrinsics, RobotState


@dataclass
class FakeHandle:
    """Done after ``spins`` calls of the robot's spin; may end with a failure (a bare message
    is a fault)."""

    name: str
    spins: int
    fail_with: Failure | str | None = None
    cancelled: bool = False
    elapsed: int = 0

    @property
    def done(self) -> bool:
        return self.cancelled or self.elapsed >= self.spins

    @property
    def progress(self) -> float:
        return min(1.0, self.elapsed / max(self.spins, 1))

    @property
    def error(self) -> str | None:
        return self.failure.message if self.failure is not None else None

    @property
    def failure(self) -> Failure | None:
        if not self.done or self.fail_with is None:
            return None
        if isinstance(self.fail_with, Failure):
            return self.fail_with
        return Failure(FailureKind.FAULT, self.fail_with)

    def cancel(self) -> None:
        self.cancelled = True


@dataclass
class FakeRobot:
    """Records every command; the TCP jumps to a pose target when its handle finishes."""

    spins_per_motion: int = 3
    frame: CameraFrame | None = None
    arms: tuple[str, ...] = ("left", "right")
    log: list[tuple] = field(default_factory=list)
    handles: list[FakeHandle] = field(default_factory=list)
    holding: dict = field(default_factory=lambda: {"left": False, "right": False})
    unreachable_below_x: float = -1.0
    fail_next: dict = field(default_factory=dict)  # command name -> Failure or text, once
    time: float = 0.0
    tcp: dict = field(default_factory=lambda: {"left": Pose(), "right": Pose()})

    def _handle(self, name: str) -> FakeHandle:
        h = FakeHandle(name, self.spins_per_motion, self.fail_next.pop(name, None))
        self.handles.append(h)
        return h

    def state(self) -> RobotState:
        arms = {
            a: ArmState(np.zeros(6), np.zeros(6), self.tcp[a], 0.05, self.holding[a])
            for a in self.arms
        }
        return RobotState(self.time, arms)

    def move_joints(self, targets):
        self.log.append(("move_joints", {k: list(v) for k, v in targets.items()}))
        return self._handle("move_joints")

    def move_poses(self, targets, *, linear=False):
        for arm, pose in targets.items():
            if pose.position[0] < self.unreachable_below_x:
                raise RobotError(
                    f"IK found no solution for {arm} at {pose.position.tolist()}",
                    FailureKind.UNREACHABLE,
                )
        self.log.append(("move_poses", dict(targets), linear))
        for arm, pose in targets.items():
            self.tcp[arm] = pose
        return self._handle("move_poses")

    def set_gripper(self, arm, close):
        self.log.append(("set_gripper", arm, close))
        self.holding[arm] = bool(close)
        return self._handle("set_gripper")

    def stop(self):
        self.log.append(("stop",))
        for h in self.handles:
            h.cancel()
        return self._handle("stop")

    def camera(self) -> CameraFrame:
        assert self.frame is not None
        return self.frame

    def faults(self):
        return ()

    def spin(self, dt: float) -> None:
        self.time += dt
        for h in self.handles:
            if not h.done:
                h.elapsed += 1

    def close(self) -> None:
        pass


@pytest.fixture
def fake_robot():
    return FakeRobot


def make_frame(width=160, height=120, f=100.0, height_m=1.0) -> CameraFrame:
    """A camera at (0.5, 0, height_m) looking straight down (optical z = -world z).

    Optical x = world -y... chosen so that image right is world -y: R maps optical axes
    (x, y, z) to world (0,-1,0), (-1,0,0), (0,0,-1).
    """
    rot = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    t = np.eye(4)
    t[:3, :3] = rot
    t[:3, 3] = [0.5, 0.0, height_m]
    intr = CameraIntrinsics(f, f, width / 2, height / 2, width, height)
    depth = np.full((height, width), height_m, dtype=np.float32)
    rgb = np.zeros((height, width, 3), np.uint8)
    return CameraFrame(rgb, depth, intr, Pose.from_matrix(t))


@pytest.fixture
def down_frame():
    return make_frame


def make_blobs(centres, shape=(120, 160), radius=6):
    """A heatmap (H, W) with a disc of heat 1 around each ``(u, v)`` centre."""
    h, w = shape
    vv, uu = np.mgrid[0:h, 0:w]
    out = np.zeros(shape, np.float32)
    for u, v in centres:
        out[(uu - u) ** 2 + (vv - v) ** 2 <= radius**2] = 1.0
    return out


@pytest.fixture
def blobs():
    return make_blobs
