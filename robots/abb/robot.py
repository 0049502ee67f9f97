"""ABB backend of ``tracer_bt.protocols.Robot``: the same motions as MuJoCo, streamed over EGM.

Commands are planned by the shared ``MotionStreamer`` (Ruckig, IK, linear moves sampled at the
4 ms EGM cycle) on the wall clock; the EGM driver thread samples each arm's setpoint whenever
that arm's controller reports, and checks it against the limits before it leaves. A fault
(missing feedback, a refused setpoint) brakes both arms and refuses new commands until
``reset_faults()``. Grippers are driven through the EGM RAPID data (see robots.abb.stub).
``camera()`` reads the camera source the session configured (``--set camera=...``: a RealSense,
a recording or saved frames, :mod:`tracer_bt.robots.cameras`); without one it raises RobotError.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Mapping, Sequence
from typing import Any, cast

import numpy as np
from tracer_bt.robots.abb.driver import EgmDriver
from tracer_bt.robots.abb.process import EgmProcess
from tracer_bt.robots.abb.stub import DEFAULT_PORTS
from tracer_bt.robots.collision import CollisionChecker
from tracer_bt.robots.handles import Handle, failed
from tracer_bt.robots.kinematics import arm_kinematics
from tracer_bt.robots.models import ARMS, GRIPPER_MAX_OPENING
from tracer_bt.robots.motion import MotionStreamer

from tracer_bt.errors import RobotError
from tracer_bt.failures import Failure, FailureKind
from tracer_bt.geometry import Pose
from tracer_bt.protocols import ArmState, CameraFrame, RobotState

__all__ = ["AbbRobot"]

_GRIPPER_TIMEOUT_S = 2.0
_PLAN_LEAD_S = 0.1  # [s] a command for moving arms blends in this far ahead (planning time)


class AbbRobot:
    """Two GoFa controllers over EGM (or ``tracer-bt abb-stub``).

    Args:
        ports: sensor UDP port per arm (the controllers' EGM targets).
        missing_cycles: feedback gap [cycles] that faults the robot.
        connect_timeout_s: how long to wait for the first feedback of both arms.
        cycle_s: EGM cycle [s].
        rt_priority: SCHED_FIFO priority for the EGM thread (None: normal scheduling).
        check_collisions: refuse motions in which the arms' capsules touch each other or go
            below the table top (robots.collision).
        controller: ``(host, port)`` each arm's controller sends from; only its datagrams are
            accepted (default 127.0.0.1, port 0: the first sender from it is latched).
        bind_host: local address of the EGM sockets (default: the one facing the controller).
        process: run the EGM loop in its own process (robots.abb.process), out of reach of
            the planner's GIL; otherwise on a thread of this one.
        egm_cpu: CPU the EGM loop runs on (None: any); a quiet core of its own on a real cell.
    """

    arms: tuple[str, ...] = ARMS

    def __init__(
        self,
        ports: Mapping[str, int] = DEFAULT_PORTS,
        *,
        missing_cycles: int = 15,
        connect_timeout_s: float = 2.0,
        cycle_s: float = 0.004,
        rt_priority: int | None = None,
        check_collisions: bool = True,
        controller: Mapping[str, tuple[str, int]] | None = None,
        bind_host: str | None = None,
        process: bool = False,
        egm_cpu: int | None = None,
    ):
        # Build what the first commands need before the EGM thread runs: Pinocchio models and
        # Ruckig imports hold the GIL for tens of ms, which would stall the 4 ms loop.
        import ruckig  # noqa: F401

        for a in ARMS:
            arm_kinematics(a)
        checker = CollisionChecker() if check_collisions else None
        self._faults: list[str] = []
        self._warnings: list[str] = []
        #: where ``camera()`` frames come from (robots.cameras: RealSense, recorded frames)
        self.camera_source: Any = None
        self._gripper_closed = dict.fromkeys(ARMS, False)
        self._grippers: dict[str, tuple[Handle, float]] = {}
        self._lock = threading.Lock()
        self.motion: MotionStreamer | None = None
        self._last_cycle: float | None = None
        driver_class = EgmProcess if process else EgmDriver
        self.driver = driver_class(
            ports,
            self._setpoint,
            on_cycle=self._cycle,
            on_fault=self._fault,
            missing_cycles=missing_cycles,
            cycle_s=cycle_s,
            rt_priority=rt_priority,
            controller=controller,
            bind_host=bind_host,
            on_warning=self._warnings.append,
            cpu=egm_cpu,
        )
        self.driver.start()
        try:
            feedback = self.driver.wait_connected(connect_timeout_s)
        except RobotError:
            self.driver.close()
            raise
        hold = {a: feedback[a].q for a in ARMS}
        self.motion = MotionStreamer(
            hold,
            cycle_s,
            clock=getattr(self.driver, "plan_now", self.driver.now),  # the EGM process plays later
            collisions=checker,
            plan_lead_s=_PLAN_LEAD_S,
            # No free-space limits on a real controller: at 0.9 of the datasheet speed one late
            # EGM cycle makes the controller clamp the command (the stub's speed check counted
            # 26 in a second on a long move); every motion keeps the handling limits here.
            carrying=None,
        )

    # -- driver callbacks (EGM thread) -------------------------------------------------
    def _setpoint(self, arm: str, t: float) -> tuple[np.ndarray, bool]:
        if self.motion is None:  # still connecting: hold where the arm is
            fb = self.driver.feedback[arm]
            return fb.q, self._gripper_closed[arm]
        return self.motion.sample(arm, t)[0], self._gripper_closed[arm]

    def _cycle(self, t: float) -> None:
        if self.motion is None:
            return
        dt = 0.0 if self._last_cycle is None else t - self._last_cycle
        self._last_cycle = t
        self.motion.advance(dt)
        with self._lock:
            for arm, (handle, started) in list(self._grippers.items()):
                fb = self.driver.feedback[arm]
                target = 0.0 if self._gripper_closed[arm] else GRIPPER_MAX_OPENING
                handle.elapsed = t - started
                if fb is not None and abs(fb.opening - target) < 1e-3:
                    handle.finish()
                    del self._grippers[arm]
                elif t - started > _GRIPPER_TIMEOUT_S:
                    handle.finish(
                        f"{arm} gripper did not reach {target * 1000:.0f} mm opening",
                        FailureKind.TIMEOUT,
                    )
                    del self._grippers[arm]

    def _fault(self, reason: str) -> None:
        """Refuse new commands, then brake: the braked commands end with this fault."""
        self._faults.append(reason)
        if self.motion is not None:
            self.motion.refusal = reason
            self.motion.stop(Failure(FailureKind.FAULT, reason))

    @property
    def _streamer(self) -> MotionStreamer:
        """The motion streamer (made once both controllers have answered)."""
        if self.motion is None:
            raise RobotError("the ABB robot is still connecting: no motion streamer yet")
        return self.motion

    # -- Robot protocol ------------------------------------------------------------------
    def state(self) -> RobotState:
        arms = {}
        for a in ARMS:
            fb = self.driver.feedback[a]
            dq = self._streamer.sample(a)[1]
            q = fb.q.copy()
            arms[a] = ArmState(
                q,
                dq,
                arm_kinematics(a).fk(q),
                fb.opening,
                self._gripper_closed[a] and fb.opening > 0.002,
            )
        return RobotState(self.driver.now(), arms, tuple(self._faults))

    def move_joints(self, targets: Mapping[str, Sequence[float]]) -> Handle:
        return self._streamer.move_joints(targets)

    def move_poses(self, targets: Mapping[str, Pose], *, linear: bool = False) -> Handle:
        return self._streamer.move_poses(targets, linear=linear)

    def set_gripper(self, arm: str, close: bool) -> Handle:
        why = self._streamer.refusal_for(arm)
        if why:
            return failed("set_gripper", why)
        with self._lock:
            old = self._grippers.pop(arm, None)
            if old is not None:
                old[0].finish("superseded by a new gripper command", FailureKind.SUPERSEDED)
            self._gripper_closed[arm] = bool(close)
            handle = Handle(f"set_gripper({arm}, close={close})", 0.4)
            self._grippers[arm] = (handle, self.driver.now())
        return handle

    def stop(self) -> Handle:
        """Brake both arms to rest (thread-safe, idempotent: the stop path may call it from
        its own thread while the tick runs, and again).
        """
        if self.motion is None:  # still connecting: nothing moves
            return failed("stop", "not connected", FailureKind.UNAVAILABLE)
        return self.motion.stop()

    def camera(self, *, depth: bool = True, segmentation: bool = True) -> CameraFrame:
        """A frame of the cell camera (``segmentation`` is always None: no ground truth here)."""
        if self.camera_source is None:
            raise RobotError(
                "the abb backend has no camera configured: --set camera=realsense (a D435i), "
                "camera=realsense:FILE.db3 (a recording) or camera=recorded:DIR (saved frames)"
            )
        return cast(CameraFrame, self.camera_source.read(depth=depth))

    def faults(self) -> tuple[str, ...]:
        return tuple(self._faults)

    def warnings(self) -> tuple[str, ...]:
        """Warnings about the EGM link so far (moderate loss, a clamped command)."""
        return tuple(self._warnings)

    def reset_faults(self) -> None:
        """Clear faults once feedback flows again (the arms hold where they are)."""
        if any(
            fb is None or time.perf_counter() - fb.received_at > 0.1
            for fb in self.driver.feedback.values()
        ):
            raise RobotError("cannot reset faults: EGM feedback is still missing")
        self._faults.clear()
        self.driver.resume()
        self._streamer.refusal = None

    def spin(self, dt: float) -> None:
        """Nothing to do: the EGM thread streams on the wall clock (the runner paces ticks)."""

    def close(self) -> None:
        if self.motion is not None:
            self.motion.close()
        self.driver.close()
        if self.camera_source is not None:
            self.camera_source.close()
