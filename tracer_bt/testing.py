"""Deterministic test doubles shipped with the library (as py_trees ships ``StatusQueue``).

They let a tree, the runner, the journal and the CLI run without a simulator, a network or a
model, and still do real work: :class:`FakeRobot` integrates joint motion at a speed limit and
brakes on ``stop()``; :class:`ScriptedVLM` answers from a script and records every query;
:class:`ScriptedSkill` runs for a set number of ticks and then succeeds or fails with a reason;
:class:`MoveJoints` drives the robot and cancels the motion when interrupted.

``--backend fake`` (``open_fake``) gives the CLI a session made of these parts.
"""

from __future__ import annotations

import struct
import threading
import zlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import py_trees

from tracer_bt.errors import VLMError
from tracer_bt.geometry import Pose
from tracer_bt.protocols import (
    ArmState,
    CameraFrame,
    CameraIntrinsics,
    Measure,
    RobotState,
    VLMAnswer,
    VLMQuery,
)
from tracer_bt.skill import Skill, register_skill

__all__ = [
    "FakeMotion",
    "FakeRobot",
    "FakeSession",
    "FakeWorld",
    "MoveJoints",
    "ScriptedSkill",
    "ScriptedVLM",
    "open_fake",
    "write_png",
]

Status = py_trees.common.Status


# --------------------------------------------------------------------------- robot


class FakeMotion:
    """A joint motion of :class:`FakeRobot`: done when every joint is at its target."""

    def __init__(self, robot: FakeRobot, targets: Mapping[str, np.ndarray]):
        self._robot = robot
        self.targets = {arm: np.asarray(q, dtype=float).copy() for arm, q in targets.items()}
        self._goal = {arm: q.copy() for arm, q in self.targets.items()}
        self._start = {arm: robot.q[arm].copy() for arm in self.targets}
        self.cancelled = False
        self._error: str | None = None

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
        return self._error

    def cancel(self) -> None:
        """Stop where the arm is now (the fake has no deceleration phase)."""
        for arm in self.targets:
            self.targets[arm] = self._robot.q[arm].copy()
        self.cancelled = True


class FakeRobot:
    """Two 6-joint arms that move toward their targets at ``max_speed`` [rad/s] on ``spin``.

    Time advances only in :meth:`spin`, so a run is deterministic. Every command is logged in
    ``calls`` (name, args) so tests can assert what a tree did, e.g. that ``stop`` was called.
    """

    arms = ("left", "right")

    def __init__(self, max_speed: float = 1.0):
        self.max_speed = max_speed
        self.time = 0.0
        self.q = {arm: np.zeros(6) for arm in self.arms}
        self.gripper_closed = {arm: False for arm in self.arms}
        self.calls: list[tuple[str, Any]] = []
        self._motions: list[FakeMotion] = []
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

    def stop(self) -> FakeMotion:
        self.calls.append(("stop", None))
        for motion in self._motions:
            motion.cancel()
        return FakeMotion(self, {arm: self.q[arm] for arm in self.arms})

    def camera(self) -> CameraFrame:
        """A 48x64 frame whose red channel encodes the left arm's first joint (for snapshots)."""
        rgb = np.zeros((48, 64, 3), dtype=np.uint8)
        rgb[..., 0] = int(np.clip(abs(self.q["left"][0]) * 100, 0, 255))
        rgb[..., 2] = 80
        return CameraFrame(
            rgb=rgb,
            depth=np.full((48, 64), 0.8, dtype=np.float32),
            intrinsics=CameraIntrinsics(50.0, 50.0, 32.0, 24.0, 64, 48),
            camera_in_world=Pose(np.array([-0.2, 0.0, 0.9])),
            time=self.time,
        )

    def faults(self) -> tuple[str, ...]:
        return ()

    def spin(self, dt: float) -> None:
        step = self.max_speed * dt
        for motion in self._motions:
            for arm, target in motion.targets.items():
                delta = np.clip(target - self.q[arm], -step, step)
                self.q[arm] = self.q[arm] + delta
        self.time += dt

    def close(self) -> None:
        self.closed = True


# --------------------------------------------------------------------------- world / session


class FakeWorld:
    """A world whose measures are callables of the robot (or constants) given by the test."""

    def __init__(
        self,
        object_name: str = "towel",
        measures: Mapping[str, Callable[[], Measure]] | None = None,
    ):
        self.object_name = object_name
        self._measures = dict(measures or {})

    def affordance_map(self, frame: CameraFrame, affordance: str) -> np.ndarray:
        h, w = frame.rgb.shape[:2]
        yy, xx = np.mgrid[0:h, 0:w]
        return np.exp(-((xx - w / 2) ** 2 + (yy - h / 2) ** 2) / (2 * (w / 8) ** 2)).astype(
            np.float32
        )

    def object_mask(self, frame: CameraFrame) -> np.ndarray:
        return self.affordance_map(frame, "") > 0.1

    def measure(self, name: str) -> Measure:
        if name not in self._measures:
            raise KeyError(f"unknown measure {name!r}; measures are {sorted(self._measures)}")
        return self._measures[name]()

    def measures(self) -> tuple[str, ...]:
        return tuple(sorted(self._measures))


def _joint_measure(robot: FakeRobot, threshold: float = 0.5) -> Callable[[], Measure]:
    """``moved``: how far [rad] the left arm's first joint is from zero, passing at 0.5 rad."""

    def measure() -> Measure:
        value = float(abs(robot.q["left"][0]))
        return Measure("moved", value, threshold, value >= threshold)

    return measure


@dataclass
class FakeSession:
    """A backend session of fakes (what ``open_fake`` returns)."""

    robot: FakeRobot = field(default_factory=FakeRobot)
    world: FakeWorld | None = None
    seed: int | None = 0
    snapshots: list[Path] = field(default_factory=list)
    closed: bool = False
    options: Any = None

    def describe(self) -> dict[str, Any]:
        return {
            "backend": "fake",
            "seed": self.seed,
            "object": getattr(self.world, "object_name", None),
        }

    def snapshot(self, path: str | Path) -> Path:
        path = Path(path)
        write_png(path, self.robot.camera().rgb)
        self.snapshots.append(path)
        return path

    def close(self) -> None:
        self.robot.close()
        self.closed = True


def open_fake(task: Any, options: Any) -> FakeSession:
    """Backend factory ``fake``: a :class:`FakeRobot` and a world with the measure ``moved``.

    ``options.extra["fake_speed"]`` sets the joint speed [rad/s] (default 1.0).
    """
    extra = getattr(options, "extra", {}) or {}
    robot = FakeRobot(max_speed=float(extra.get("fake_speed", 1.0)))
    obj = getattr(task, "object", None) or "towel"
    world = FakeWorld(obj, {"moved": _joint_measure(robot)})
    return FakeSession(robot=robot, world=world, seed=getattr(options, "seed", 0), options=options)


def write_png(path: str | Path, rgb: np.ndarray) -> None:
    """Write an (H, W, 3) uint8 image as PNG with zlib only (no imaging library needed)."""
    rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
    h, w = rgb.shape[:2]
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(kind: bytes, data: bytes) -> bytes:
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    header = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw))
    Path(path).write_bytes(png + chunk(b"IEND", b""))


# --------------------------------------------------------------------------- VLM


class ScriptedVLM:
    """Answers from a script: ``{topic: answer}`` or ``{topic: [answer, answer, ...]}``.

    A list is consumed one answer per query (the last one repeats), so a feedback loop can see
    "not yet" then "done". A topic without a script gets the query's first answer. Every query
    is kept in ``queries``. Called as a VLM factory (``factory(session)``) it reads its script
    from ``session.options.extra["vlm_answers"]`` when present.
    """

    def __init__(self, script: Any = None, delay_s: float = 0.0):
        if script is not None and not isinstance(script, Mapping):  # a session
            options = getattr(script, "options", None)
            script = (getattr(options, "extra", None) or {}).get("vlm_answers", {})
        self._script = {
            k: list(v) if isinstance(v, list | tuple) else [v] for k, v in (script or {}).items()
        }
        self.delay_s = delay_s
        self.queries: list[VLMQuery] = []
        self._lock = threading.Lock()

    def ask(self, query: VLMQuery) -> VLMAnswer:
        if self.delay_s:
            threading.Event().wait(self.delay_s)
        with self._lock:
            self.queries.append(query)
            answers = self._script.get(query.topic)
            answer = answers.pop(0) if answers and len(answers) > 1 else (answers or [None])[0]
        if answer is None:
            answer = query.answers[0]
        if answer not in query.answers:
            raise VLMError(
                f"scripted answer {answer!r} for {query.topic!r}: not one of {list(query.answers)}"
            )
        return VLMAnswer(answer=answer, confidence=1.0, raw=f"scripted: {answer}")


# --------------------------------------------------------------------------- skills


@register_skill("scripted")
class ScriptedSkill(Skill):
    """Stay RUNNING for ``ticks`` ticks, then succeed or fail with ``reason``.

    Counts its life cycle in ``starts``, ``polls`` and ``stops`` so tests can check that a halt
    reached it.
    """

    @dataclass
    class Params:
        ticks: int = 1
        outcome: Literal["success", "failure"] = "success"
        reason: str = "scripted failure"

    def __init__(self, name: str, params: Any = None):
        super().__init__(name, params)
        self.starts = self.polls = self.stops = 0
        self._left = 0

    def start(self) -> None:
        self.starts += 1
        self._left = self.params.ticks

    def poll(self) -> Status:
        self.polls += 1
        self._left -= 1
        if self._left > 0:
            self.feedback_message = f"{self._left} tick(s) left"
            return Status.RUNNING
        if self.params.outcome == "failure":
            return self.fail(self.params.reason)
        self.context.record("scripted_done", node=self.name, ticks=self.params.ticks)
        return Status.SUCCESS

    def halt(self) -> None:
        self.stops += 1
        self.context.record("scripted_halted", node=self.name)


@register_skill("fake_move")
class MoveJoints(Skill):
    """Move one arm's joints to ``q`` [rad] with the run's robot; cancel the motion on halt."""

    @dataclass
    class Params:
        arm: Literal["left", "right"] = "left"
        q: list[float] = field(default_factory=lambda: [0.6, 0.0, 0.0, 0.0, 0.0, 0.0])

    handle: Any = None

    def start(self) -> None:
        if self.context.robot is None:
            self.fail("no robot in this run (start it with a backend)")
            return
        self.handle = self.context.robot.move_joints({self.params.arm: self.params.q})

    def poll(self) -> Status:
        if self.handle.error:
            return self.fail(self.handle.error)
        if self.handle.done:
            return Status.SUCCESS
        self.feedback_message = f"{self.handle.progress:.0%}"
        return Status.RUNNING

    def halt(self) -> None:
        if self.handle is not None:
            self.handle.cancel()
            self.context.record("motion_cancelled", node=self.name, progress=self.handle.progress)
