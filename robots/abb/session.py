"""``--backend abb``: a session that drives the two controllers over EGM.

``open_abb(task, options)`` connects to the controllers (or ``tracer-bt abb-stub``) on the
ports in ``options.extra`` (``--set left_port=6510 --set right_port=6511``, and
``missing_cycles``, ``connect_timeout_s``, ``rt_priority`` for SCHED_FIFO on the EGM thread,
the EGM loop in its own process unless ``egm_process=false``: robots.abb.process;
``egm_cpu=N`` runs the loop on CPU N only).
``camera`` gives the camera skills their frames (``realsense``, ``realsense:SERIAL``,
``realsense:FILE.db3`` or ``recorded:DIR``: see :mod:`tracer_bt.robots.cameras`), posed by the
hand-eye file ``hand_eye`` (default: robots/calibration/hand_eye.yaml).
Only the controllers are trusted: ``controller_host`` (127.0.0.1) and ``left_controller_port``
/ ``right_controller_port`` (6610 / 6611, the stub's; 0 latches the first sender from the host)
name where their datagrams come from, ``bind_host`` the local address (default: the one facing
``controller_host``).
There is no simulated world: measures and oracle providers are unavailable.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tracer_bt.robots.abb.robot import AbbRobot
from tracer_bt.robots.abb.stub import STUB_SOURCE_PORTS
from tracer_bt.robots.models import ARMS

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
            "controllers": {a: list(ch.controller) for a, ch in self.robot.driver.channels.items()},
            "bound": {a: list(ch.address) for a, ch in self.robot.driver.channels.items()},
        }

    def snapshot(self, path: str | Path) -> Path:
        """The camera's RGB as a PNG (``--set camera=...``; RobotError without a camera)."""
        import cv2

        frame = self.robot.camera(depth=False)
        path = Path(path)
        if not cv2.imwrite(str(path), frame.rgb[..., ::-1]):
            raise OSError(f"could not write snapshot {path}")
        return path

    def close(self) -> None:
        self.robot.stop()
        self.robot.close()


def open_abb(task: Any, options: Any) -> AbbSession:
    """Connect to both controllers; raises RobotError when either stays silent."""
    extra = dict(getattr(options, "extra", {}) or {})
    ports = {"left": int(extra.get("left_port", 6510)), "right": int(extra.get("right_port", 6511))}
    host = str(extra.get("controller_host", "127.0.0.1"))
    controller = {
        a: (host, int(extra.get(f"{a}_controller_port", STUB_SOURCE_PORTS[a]))) for a in ARMS
    }
    robot = AbbRobot(
        ports,
        controller=controller,
        bind_host=str(extra["bind_host"]) if "bind_host" in extra else None,
        missing_cycles=int(extra.get("missing_cycles", 15)),
        connect_timeout_s=float(extra.get("connect_timeout_s", 3.0)),
        rt_priority=int(extra["rt_priority"]) if "rt_priority" in extra else None,
        process=str(extra.get("egm_process", "true")).lower() in ("1", "true", "yes"),
        egm_cpu=int(extra["egm_cpu"]) if "egm_cpu" in extra else None,
    )
    if "camera" in extra:  # camera skills: a D435i, a recording of one, or saved frames
        from tracer_bt.robots.camera import HAND_EYE_YAML
        from tracer_bt.robots.cameras import open_camera

        try:
            robot.camera_source = open_camera(
                str(extra["camera"]), hand_eye=extra.get("hand_eye", HAND_EYE_YAML)
            )
        except BaseException:
            robot.stop()
            robot.close()
            raise
    return AbbSession(robot)


#: What ``--set`` may give this backend (checked by tracer_bt.run_settings before it opens).
open_abb.SETTINGS = {  # type: ignore[attr-defined]
    "left_port": int, "right_port": int, "controller_host": str, "left_controller_port": int,
    "right_controller_port": int, "bind_host": str, "missing_cycles": int,
    "connect_timeout_s": float, "rt_priority": int, "egm_process": bool, "camera": str,
    "hand_eye": str, "egm_cpu": int,
}  # fmt: skip
