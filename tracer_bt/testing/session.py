"""The ``fake`` backend: a FakeRobot, a world with one measure, snapshots as real PNG files.

The fake world's one measure stands in for the task's success measure (the vocabulary's, for
the task's object: ``final_fold`` of a towel), so trees written for the simulator validate and
run against it unchanged.
"""

from __future__ import annotations

import logging
import struct
import zlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tracer_bt.protocols import CameraFrame, Measure
from tracer_bt.testing.robot import FakeRobot
from tracer_bt.vocabulary import OBJECT_SPECS

log = logging.getLogger(__name__)

__all__ = ["FakeSession", "FakeWorld", "open_fake", "write_png"]


class FakeWorld:
    """A world whose measures are callables of the robot (or constants) given by the test."""

    def __init__(
        self,
        object_name: str = "towel",
        measures: Mapping[str, Callable[[], Measure]] | None = None,
        facts: Mapping[str, str] | None = None,
    ):
        self.object_name = object_name
        self._measures = dict(measures or {})
        self._facts = {"category": object_name, **dict(facts or {})}

    def affordance_map(self, frame: CameraFrame, affordance: str) -> np.ndarray:
        h, w = frame.rgb.shape[:2]
        yy, xx = np.mgrid[0:h, 0:w]
        heat: np.ndarray = np.exp(-((xx - w / 2) ** 2 + (yy - h / 2) ** 2) / (2 * (w / 8) ** 2))
        return heat.astype(np.float32)

    def object_mask(self, frame: CameraFrame) -> np.ndarray:
        return self.affordance_map(frame, "") > 0.1

    def measure(self, name: str) -> Measure:
        if name not in self._measures:
            raise KeyError(f"unknown measure {name!r}; measures are {sorted(self._measures)}")
        return self._measures[name]()

    def measures(self) -> tuple[str, ...]:
        return tuple(sorted(self._measures))

    def fact(self, topic: str) -> str | None:
        return self._facts.get(topic)


def _joint_measure(robot: FakeRobot, name: str, threshold: float = 0.5) -> Callable[[], Measure]:
    """Measure ``name``: how far [rad] the left arm's first joint is from zero, passing at 0.5."""

    def measure() -> Measure:
        value = float(abs(robot.q["left"][0]))
        return Measure(name, value, threshold, value >= threshold)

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
    realtime: bool = False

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
    """Backend factory ``fake``: a :class:`FakeRobot` and a world with one joint measure.

    The measure is named after the object's success measure (``final_fold`` for a towel).

    ``options.extra["fake_speed"]`` sets the joint speed [rad/s] (default 1.0).
    """
    extra = getattr(options, "extra", {}) or {}
    texture = getattr(options, "texture", None)
    if texture is not None:  # said once, not silently dropped: the fake backend has no cloth
        log.warning("the fake backend draws no scene: --texture %r has no effect", texture)
    robot = FakeRobot(max_speed=float(extra.get("fake_speed", 1.0)))
    obj = getattr(task, "object", None) or "towel"
    spec = OBJECT_SPECS.get(obj)
    success = spec.success if spec is not None else "final_fold"
    world = FakeWorld(obj, {success: _joint_measure(robot, success)})
    return FakeSession(robot=robot, world=world, seed=getattr(options, "seed", 0), options=options)


open_fake.SETTINGS = {"fake_speed": float}  # type: ignore[attr-defined]  # tracer_bt.run_settings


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
