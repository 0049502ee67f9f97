"""``--backend abb``: a session that drives the two controllers over EGM.

``open_abb(task, options)`` connects to the controllers (or ``tracer-bt abb-stub``) on the
ports in ``options.extra`` (``--set left_port=6510 --set right_port=6511``, and
``missing_cycles``, ``connect_timeout_s``, ``rt_priority`` for SCHED_FIFO on the EGM thread).
There is no simulated world: measures and oracle providers are unavailable.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tracer_bt.robots.abb.robot import AbbRobot

from tracer_bt.errors import RobotError

__all__ = ["AbbSession", "open_abb"]


@dataclass
class AbbSession:
    """Robot over EGM; ``world`` is None (no ground truth on a real cell)."""

    robot: AbbRobot
    world: None = None
    realtime: bool = True  # the runner paces ticks to the wall clock

    def describe(self) -> dict[str, Any]:
        return {
            "backend": "abb",
            "ports": dict(self.robot.driver.ports),
            "missing_cycles": self.robot.driver.missing_cycles,
            "cycle_s": self.robot.driver.cycle_s,
            "scheduling": self.robot.driver.scheduling,
        }

    def snapshot(self, path: str | Path) -> Path:
        raise RobotError("the abb backend has no camera: no snapshot")

    def close(self) -> None:
        self.robot.stop()
        self.robot.close()


def open_abb(task: Any, options: Any) -> AbbSession:
    """Connect to both controllers; raises RobotError when either stays silent."""
    extra = dict(getattr(options, "extra", {}) or {})
    ports = {"left": int(extra.get("left_port", 6510)), "right": int(extra.get("right_port", 6511))}
    robot = AbbRobot(
        ports,
        missing_cycles=int(extra.get("missing_cycles", 15)),
        connect_timeout_s=float(extra.get("connect_timeout_s", 3.0)),
        rt_priority=int(extra["rt_priority"]) if "rt_priority" in extra else None,
    )
    return AbbSession(robot)
