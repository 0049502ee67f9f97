"""EGM driver: stream joint setpoints to two ABB controllers and watch their feedback.

One UDP channel per arm (robots.abb.channel: bound to the address facing its controller,
accepting only that controller's datagrams). The controllers initiate: each sends an
``EgmRobot`` every cycle (4 ms), and the driver answers each with the arm's setpoint for that
instant (``setpoint(arm, t)``), so the controller's clock paces the loop. Safety lives here,
below every planner: a setpoint outside the joint limits, or a step larger than the datasheet
speed allows since the previous one, is never sent; the driver faults instead. Feedback missing
for ``missing_cycles`` cycles on either arm is a fault too, and so is an unhealthy link
(robots.abb.health: loss, clamping, following error, the controller's own state). On a fault
the driver calls ``on_fault(reason)`` once (the robot then brakes the arms that still listen);
warnings (moderate loss, a clamped command) go to ``on_warning(message)``.
"""

from __future__ import annotations

import select
import sys
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
from tracer_bt.robots.abb.channel import EgmChannel, EgmFeedback
from tracer_bt.robots.abb.cycle_log import CycleLog
from tracer_bt.robots.abb.health import FOLLOW_BOUND_RAD, LinkHealth
from tracer_bt.robots.abb.realtime import RunDelay, pin_cpu, try_realtime
from tracer_bt.robots.limits import JointLimits, arm_limits
from tracer_bt.robots.models import ARMS

from tracer_bt.errors import RobotError

__all__ = ["ArmFeedback", "EgmDriver", "wait_for_feedback"]

_GIL_SWITCH_S = 0.001  # [s] see EgmDriver.start


@dataclass
class ArmFeedback:
    """Latest feedback of one arm: joints [rad], gripper opening [m], arrival (perf_counter)."""

    q: np.ndarray
    planned: np.ndarray
    opening: float
    received_at: float
    count: int = 0


def wait_for_feedback(link: object, timeout_s: float) -> dict[str, ArmFeedback]:
    """Wait until ``link.feedback`` has both arms (a driver, or the EGM process's face);
    RobotError naming the silent ports of ``link.ports`` otherwise.
    """
    end = time.perf_counter() + timeout_s
    while time.perf_counter() < end:
        feedback = dict(link.feedback)  # type: ignore[attr-defined]
        if all(feedback.get(a) is not None for a in ARMS):
            return feedback
        time.sleep(0.002)
    ports = link.ports  # type: ignore[attr-defined]
    silent = {a: ports.get(a) for a in ARMS if link.feedback.get(a) is None}  # type: ignore[attr-defined]
    raise RobotError(
        f"no EGM feedback within {timeout_s} s from {silent} (UDP ports); is the controller "
        "running EGMRunJoint towards this host, or `tracer-bt abb-stub` started?"
    )


class EgmDriver:
    """The 250 Hz EGM loop on its own thread.

    Args:
        ports: sensor port per arm (the controllers send to these; 0 picks a free port).
        setpoint: ``(arm, t) -> (q [rad] (6,), gripper_closed)`` for time ``t`` [s].
        on_cycle: called with ``t`` after each pass of the loop (progress of handles).
        on_fault: called once with the reason of the first fault.
        missing_cycles: feedback gap, in cycles, that counts as a lost connection.
        cycle_s: nominal EGM cycle [s].
        rt_priority: SCHED_FIFO priority of the loop thread (None: normal scheduling; on a
            loaded machine only real-time scheduling keeps the cycle jitter under 1 ms).
        controller: ``(host, port)`` each arm's controller sends from (default 127.0.0.1 and
            port 0: the first sender from that host is latched).
        bind_host: local address of the sockets (default: the one facing the controller).
        on_warning: called with each warning about the link (once per kind and arm).
        follow_bound: following-error bound [rad] (None: not checked).
        cpu: CPU the loop thread runs on (None: any); see ``StubConfig.cpu``.
    """

    def __init__(
        self,
        ports: Mapping[str, int],
        setpoint: Callable[[str, float], tuple[np.ndarray, bool]],
        *,
        on_cycle: Callable[[float], None] = lambda t: None,
        on_fault: Callable[[str], None] = lambda reason: None,
        missing_cycles: int = 15,
        cycle_s: float = 0.004,
        rt_priority: int | None = None,
        controller: Mapping[str, tuple[str, int]] | None = None,
        bind_host: str | None = None,
        on_warning: Callable[[str], None] = lambda message: None,
        follow_bound: float | None = FOLLOW_BOUND_RAD,
        cpu: int | None = None,
    ):
        if missing_cycles < 1:
            raise RobotError(f"missing_cycles must be >= 1, got {missing_cycles}")
        controller = controller or dict.fromkeys(ARMS, ("127.0.0.1", 0))
        self.channels: dict[str, EgmChannel] = {}
        try:
            for a in ARMS:
                self.channels[a] = EgmChannel(int(ports[a]), controller[a], bind_host)
        except RobotError:
            for ch in self.channels.values():
                ch.close()
            raise
        self.ports = {a: self.channels[a].address[1] for a in ARMS}
        self.health = {a: LinkHealth(a, follow_bound) for a in ARMS}
        self._setpoint, self._on_cycle, self._on_fault = setpoint, on_cycle, on_fault
        self._on_warning = on_warning
        self.missing_cycles = missing_cycles
        self.cycle_s = cycle_s
        self.limits: dict[str, JointLimits] = {a: arm_limits(a) for a in ARMS}
        self.feedback: dict[str, ArmFeedback | None] = dict.fromkeys(ARMS)
        self._last_sent: dict[str, tuple[float, np.ndarray] | None] = dict.fromkeys(ARMS)
        self.fault: str | None = None
        self.fault_at: float | None = None
        self.sent = dict.fromkeys(ARMS, 0)
        self.refused = 0
        self.log = {a: CycleLog(cycle_s) for a in ARMS}
        self._t0 = time.perf_counter()
        self.rt_priority, self.cpu = rt_priority, cpu
        self.scheduling = "not started"
        self._stop = threading.Event()
        self._switch_interval: float | None = None  # the GIL switch interval before start()
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._run, name="egm-driver", daemon=True)

    # ------------------------------------------------------------------ life cycle
    def now(self) -> float:
        """Driver time [s] since construction (the time base of ``setpoint``)."""
        return time.perf_counter() - self._t0

    def start(self) -> EgmDriver:
        """Start the loop thread, and make other Python threads hand over the GIL every 1 ms.

        A thread busy in Python (the motion planner computing a line) otherwise keeps the GIL
        for the default 5 ms switch interval at a time: measured on 2 cores while lines were
        planned back to back, the EGM cycle's p99 jitter was 24.5 ms (max gap 39 ms, a missed
        deadline every few cycles) at 5 ms and 2.4 ms (max 6.6 ms) at 1 ms.
        """
        self._switch_interval = sys.getswitchinterval()
        sys.setswitchinterval(min(self._switch_interval, _GIL_SWITCH_S))
        self._thread.start()
        return self

    def wait_connected(self, timeout_s: float = 2.0) -> dict[str, ArmFeedback]:
        """Block until both arms have sent feedback; raise RobotError naming the silent ports."""
        return wait_for_feedback(self, timeout_s)

    def resume(self) -> None:
        """Clear the fault (the caller re-synchronised its setpoints to the feedback)."""
        with self._lock:
            self._last_sent = dict.fromkeys(ARMS)
            self.fault = self.fault_at = None

    def close(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=1.0)
        if self._switch_interval is not None:
            sys.setswitchinterval(self._switch_interval)
            self._switch_interval = None
        for ch in self.channels.values():
            ch.close()

    # ------------------------------------------------------------------ loop
    def _run(self) -> None:
        self.scheduling = try_realtime(self.rt_priority) + pin_cpu(self.cpu)
        socks = {self.channels[a].sock: a for a in ARMS}
        delay = RunDelay()
        try:
            while not self._stop.is_set():
                try:
                    ready, _, _ = select.select(list(socks), [], [], self.cycle_s)
                except (OSError, ValueError):
                    return
                # when the wait ended, and how long of it this kernel kept the thread runnable
                woke, waited = time.perf_counter(), delay.step()
                try:
                    for s in ready:
                        self._serve(socks[s], woke, waited)
                    self._watchdog()
                    self._on_cycle(self.now())
                except Exception as e:  # a bug must not kill the loop silently: fault, go on
                    self._raise_fault(f"EGM driver error: {type(e).__name__}: {e}")
        finally:
            delay.close()

    def _serve(self, arm: str, woke: float | None = None, run_delay: float | None = None) -> None:
        while True:  # everything queued: a burst after a stall must not lag the link
            state = self.channels[arm].receive()
            if state is None:
                if not self._pending(arm):
                    return
                continue
            self._answer(arm, state, woke, run_delay)
            run_delay = None  # the wait before the first message only

    def _pending(self, arm: str) -> bool:
        ready, _, _ = select.select([self.channels[arm].sock], [], [], 0)
        return bool(ready)

    def _answer(
        self,
        arm: str,
        state: EgmFeedback,
        woke: float | None = None,
        run_delay: float | None = None,
    ) -> None:
        now = time.perf_counter()
        row = self.log[arm].intake(now, time.time(), state.sent_at, state.seqno, woke, run_delay)
        opening = state.rapid[0] / 1000.0 if state.rapid else 0.0
        prev = self.feedback[arm]
        planned = state.planned_deg if state.planned_deg is not None else state.joints_deg
        q_fb = np.radians(state.joints_deg)
        self.feedback[arm] = ArmFeedback(
            q_fb, np.radians(planned), opening, now, (prev.count + 1) if prev else 1
        )
        t = now - self._t0
        health = self.health[arm]
        problem = health.on_feedback(state, q_fb, t)
        while health.warnings:
            self._on_warning(health.warnings.pop(0))
        if problem:
            self._raise_fault(problem)
        q, closed = self._setpoint(arm, t)
        q = np.asarray(q, dtype=float)
        problem = self._unsafe(arm, t, q)
        if problem:
            self.refused += 1
            self._raise_fault(problem)
            return
        if self.channels[arm].send(np.degrees(q), (1.0 if closed else 0.0,)):
            self._last_sent[arm] = (t, q.copy())
            health.on_sent(t, q.copy())
            self.sent[arm] += 1
            self.log[arm].replied(row, time.perf_counter())

    def _unsafe(self, arm: str, t: float, q: np.ndarray) -> str:
        lim = self.limits[arm]
        if q.shape != (6,) or not np.all(np.isfinite(q)):
            return f"refused a malformed setpoint for {arm}: {q!r}"
        # 1e-5 rad: the planner checks limits on a 2 ms grid; between grid points a peak can
        # rise by at most acc * dt^2 / 8 = 2.5e-6 rad.
        out = (q < lim.lower - 1e-5) | (q > lim.upper + 1e-5)
        if out.any():
            j = int(np.argmax(out))
            return (
                f"refused a setpoint beyond the limits: {lim.names[j]} = "
                f"{np.degrees(q[j]):.2f} deg (range {np.degrees(lim.lower[j]):.0f}.."
                f"{np.degrees(lim.upper[j]):.0f})"
            )
        last = self._last_sent[arm]
        if last is not None:
            dt = max(t - last[0], 1e-6)
            speed = np.abs(q - last[1]) / dt
            # Setpoints are sampled at the same t they are timed by, so no slack for jitter.
            fast = speed > lim.hard_velocity * 1.001 + 1e-6 / dt
            if fast.any():
                j = int(np.argmax(speed / lim.hard_velocity))
                return (
                    f"refused a setpoint beyond the speed limit: {lim.names[j]} would move at "
                    f"{np.degrees(speed[j]):.1f} deg/s (max {np.degrees(lim.hard_velocity[j]):.0f})"
                )
        return ""

    def _watchdog(self) -> None:
        if self.fault is not None:
            return
        limit = self.missing_cycles * self.cycle_s
        now = time.perf_counter()
        for a in ARMS:
            fb = self.feedback[a]
            if fb is not None and now - fb.received_at > limit:
                ch = self.channels[a]
                others = ""
                if ch.foreign:
                    host, port = ch.last_foreign or ("?", 0)
                    others = (
                        f"; {ch.foreign} datagrams from other senders ignored, last {host}:{port}"
                    )
                self._raise_fault(
                    f"EGM feedback from {a} (port {self.ports[a]}) missing for "
                    f"{(now - fb.received_at) * 1000:.0f} ms (> {self.missing_cycles} cycles)"
                    f"{others}"
                )
                return

    def _raise_fault(self, reason: str) -> None:
        with self._lock:
            if self.fault is not None:
                return
            self.fault, self.fault_at = reason, time.perf_counter()
        self._on_fault(reason)

    # ------------------------------------------------------------------ stats
    def link_stats(self) -> dict[str, dict[str, float]]:
        """Per arm: received, lost, clamps, worst following error, foreign and malformed."""
        out = {}
        for a in ARMS:
            ch = self.channels[a]
            out[a] = {**self.health[a].stats(), "foreign": ch.foreign, "malformed": ch.malformed}
        return out

    def cycle_stats(self, arm: str = "left", skip: int = 10) -> dict[str, float]:
        """Message timing of ``arm``: rate [Hz], p50/p99 |interval - cycle| [ms], the sender's
        own jitter, delivery and reply times (robots.abb.cycle_log).
        """
        stats: dict[str, float] = self.log[arm].stats(skip)
        return stats

    def cycle_rows(self, arm: str = "left") -> np.ndarray:
        """The message log of ``arm`` itself (robots.abb.cycle_log.COLUMNS), oldest first."""
        rows: np.ndarray = self.log[arm].rows()
        return rows
