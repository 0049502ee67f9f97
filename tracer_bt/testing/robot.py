"""FakeRobot: two 6-joint arms that move (speed-limited) on ``spin`` and stop on ``stop``."""

from __future__ import annotations

import threading
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from tracer_bt.failures import Failure
from tracer_bt.geometry import Pose
from tracer_bt.protocols import ArmState, CameraFrame, CameraIntrinsics, RobotState

__all__ = ["FakeMotion", "FakeRobot"]


class FakeMotion:
    """A joint motion of :class:`FakeRobot`: done when every joint is at its target."""

    def __init__(self, robot: FakeRobot, targets: Mapping[str, np.ndarray]):
        self._robot = robot
        self.targets = {arm: np.asarray(q, dtype=float).copy() for arm, q in targets.items()}
        self._goal = {arm: q.copy() for arm, q in self.targets.items()}
        self._start = {arm: robot.q[arm].copy() for arm in self.targets}
        self.cancelled = False
        self._failure: Failure | None = None

    @property
    def done(self) -> bool:
        return self.cancelled or all(
            np.allclose(self._robot.q[a], q, atol=1e-9) for a, q in self.targets.items()
        )

    @property
    def progress(self) -> float:
        total = max(float(np.max(np.abs(q - self._start[a]))) for a, q in self._goal.items())
        if total == 0.0:
            return 1.0
        left = max(float(np.max(np.abs(q - self._robot.q[a]))) for a, q in self._goal.items())
        return float(np.clip(1.0 - left / total, 0.0, 1.0))

    @property
    def error(self) -> str | None:
        return self._failure.message if self._failure is not None else None

    @property
    def failure(self) -> Failure | None:
        return self._failure

    def cancel(self, failure: Failure | None = None) -> None:
        """Stop where the arm is now (the fake has no deceleration phase); with ``failure`` the
        motion ends failed with it (a fault's reason), as a real backend's braked command.
        """
        if failure is not None and self._failure is None and not self.done:
            self._failure = failure
        for arm in self.targets:
            self.targets[arm] = self._robot.q[arm].copy()
        self.cancelled = True


class FakeRobot:
    """Two 6-joint arms that move toward their targets at ``max_speed`` [rad/s] on ``spin``.

    Time advances only in :meth:`spin`, so a run is deterministic. Every command is logged in
    ``calls`` (name, args) so tests can assert what a tree did, e.g. that ``stop`` was called.
    Thread-safe like a real backend: the runner's stop path may call ``stop`` from its own
    thread while the tick runs.
    """

    arms = ("left", "right")

    def __init__(self, max_speed: float = 1.0):
        self.max_speed = max_speed
        self.time = 0.0
        self.q = {arm: np.zeros(6) for arm in self.arms}
        self.gripper_closed = {arm: False for arm in self.arms}
        self.calls: list[tuple[str, Any]] = []
        self._motions: list[FakeMotion] = []
        self._lock = threading.RLock()
        self.closed = False

    def state(self) -> RobotState:
        arms = {
            arm: ArmState(
                q=self.q[arm].copy(),
                dq=np.zeros(6),
                tcp=Pose(np.array([0.5, 0.33 if arm == "left" else -0.33, 0.3])),
                gripper_opening=0.0 if self.gripper_closed[arm] else 0.08,
            )
            for arm in self.arms
        }
        return RobotState(time=self.time, arms=arms)

    def move_joints(self, targets: Mapping[str, Sequence[float]]) -> FakeMotion:
        unknown = set(targets) - set(self.arms)
        if unknown:
            raise ValueError(f"unknown arm(s) {sorted(unknown)}; arms are {list(self.arms)}")
        with self._lock:
            self.calls.append(("move_joints", {a: list(map(float, q)) for a, q in targets.items()}))
            motion = FakeMotion(self, {a: np.asarray(q, dtype=float) for a, q in targets.items()})
            self._motions = [m for m in self._motions if not m.done] + [motion]
            return motion

    def move_poses(self, targets: Mapping[str, Pose], *, linear: bool = False) -> FakeMotion:
        raise NotImplementedError("FakeRobot has no kinematics: use move_joints")

    def set_gripper(self, arm: str, close: bool) -> FakeMotion:
        self.calls.append(("set_gripper", (arm, close)))
        self.gripper_closed[arm] = close
        return FakeMotion(self, {arm: self.q[arm]})

    def stop(self, failure: Failure | None = None) -> FakeMotion:
        """Stop every motion; with ``failure`` they end failed with it (an emergency stop)."""
        with self._lock:
            self.calls.append(("stop", None))
            for motion in self._motions:
                motion.cancel(failure)
            return FakeMotion(self, {arm: self.q[arm] for arm in self.arms})

    def camera(self, *, depth: bool = True, segmentation: bool = True) -> CameraFrame:
        """A 48x64 frame whose red channel encodes the left arm's first joint (for snapshots);
        no segmentation, depth 0.8 m everywhere (None when ``depth=False``).
        """
        rgb = np.zeros((48, 64, 3), dtype=np.uint8)
        rgb[..., 0] = int(np.clip(abs(self.q["left"][0]) * 100, 0, 255))
        rgb[..., 2] = 80
        return CameraFrame(
            rgb=rgb,
            depth=np.full((48, 64), 0.8, dtype=np.float32) if depth else None,
            intrinsics=CameraIntrinsics(50.0, 50.0, 32.0, 24.0, 64, 48),
            camera_in_world=Pose(np.array([-0.2, 0.0, 0.9])),
            time=self.time,
        )

    def faults(self) -> tuple[str, ...]:
        return ()

    def spin(self, dt: float) -> None:
        step = self.max_speed * dt
        with self._lock:
            for motion in self._motions:
                for arm, target in motion.targets.items():
                    delta = np.clip(target - self.q[arm], -step, step)
                    self.q[arm] = self.q[arm] + delta
            self.time += dt

    def close(self) -> None:
        self.closed = True
