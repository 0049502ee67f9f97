"""A stand-in for the two GoFa controllers: EGM over UDP on 127.0.0.1, one channel per arm.

Like a real controller running ``EGMRunJoint``, the stub *initiates* the exchange: every cycle
(4 ms) it sends an ``EgmRobot`` message (feedback joints, planned joints, TCP pose, motor and
RAPID state; mm and degrees, quaternion wxyz) to the sensor's port and applies the latest
``EgmSensor`` reply it received. The simulated arm follows the commanded joints with a
transport delay and a first-order lag, never faster than the datasheet speeds and never outside
the joint limits (a command beyond them is clamped and counted in ``limit_events``). A gripper
is simulated too: ``RAPIDtoRobot.dnum[0]`` = 1 closes, 0 opens; ``RAPIDfromRobot.dnum[0]`` reports
the opening [mm], as a RAPID program wired to the gripper would.

Each controller sends from its own address (``addresses``: 127.0.0.1 and ``source_ports``, or
free ports), numbers its messages (``header.seqno``, one per message generated, so lost ones
show as gaps) and reports its cumulative count of clamped commands in ``RAPIDfromRobot.dnum[1]``.

Faults to test the driver against: ``loss`` (probability of dropping each packet, both ways),
``latency_s`` (extra delay of outgoing feedback), ``kill()`` (the controller goes silent, as on
a lost connection), ``block(arm)`` (the arm stops following, as against an obstacle) and
``motors_off()`` (an emergency stop: the arms stop, the messages say MOTORS_OFF).
"""

from __future__ import annotations

import heapq
import math
import os
import socket
import threading
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from tracer_bt.robots.abb.cycle_log import SendLog
from tracer_bt.robots.abb.realtime import RunDelay, pace_until, pin_cpu, try_realtime
from tracer_bt.robots.kinematics import arm_kinematics
from tracer_bt.robots.limits import arm_limits
from tracer_bt.robots.models import ARMS, GRIPPER_MAX_OPENING

__all__ = ["ArmSim", "EgmControllerStub", "StubConfig"]

DEFAULT_PORTS = {"left": 6510, "right": 6511}
_TOP_PRIORITY = 99  # SCHED_FIFO's highest (Linux), for the sends of one tick only
#: Ports ``tracer-bt abb-stub`` sends from (what ``--backend abb`` trusts by default).
STUB_SOURCE_PORTS = {"left": 6610, "right": 6611}


@dataclass
class StubConfig:
    """How the stub behaves. Times in seconds.

    Attributes:
        ports: sensor UDP port per arm (where feedback is sent, on 127.0.0.1).
        cycle_s: EGM cycle (4 ms = 250 Hz).
        lag_s: time constant of the first-order joint response.
        delay_cycles: transport delay of commands, in cycles (at least 1: each message is built
            a cycle before it leaves, see ``EgmControllerStub``).
        loss: probability of dropping each packet (each direction).
        latency_s: extra delay added to every feedback packet (rounded up to whole cycles:
            the stub sends on its ticks).
        gripper_speed: gripper opening speed [m/s].
        seed: random seed of packet loss.
        start_q: joints [rad] per arm at start (zeros when not given).
        rt_priority: SCHED_FIFO priority of the stub thread (None: normal scheduling).
        source_ports: UDP port each controller sends from (None or 0: a free port).
        cpu: CPU the stub thread runs on (None: any). With the EGM loop on the same CPU at a
            higher real-time priority, the driver runs the moment a message is sent (no
            cross-CPU wake-up; see docs/robots.md).
        spin_s: sleep until this long before each send, then spin to it (0: sleep only). A
            late wake-up within the margin costs nothing; the price is ``spin_s / cycle_s``
            of a CPU.
    """

    ports: dict[str, int] = field(default_factory=lambda: dict(DEFAULT_PORTS))
    cycle_s: float = 0.004
    lag_s: float = 0.012
    delay_cycles: int = 1
    loss: float = 0.0
    latency_s: float = 0.0
    gripper_speed: float = 0.2
    seed: int = 0
    start_q: dict[str, np.ndarray] | None = None
    rt_priority: int | None = None
    source_ports: dict[str, int] | None = None
    cpu: int | None = None
    spin_s: float = 0.0


class ArmSim:
    """One arm's joint response: delay, first-order lag, speed and position limits [rad]."""

    def __init__(self, arm: str, q0: np.ndarray, config: StubConfig):
        self.arm = arm
        self.limits = arm_limits(arm)
        self.q = np.asarray(q0, dtype=float).copy()
        self.planned = self.q.copy()
        self._pipeline = [self.q.copy()] * max(config.delay_cycles, 0)
        self._alpha = 1.0 - np.exp(-config.cycle_s / config.lag_s) if config.lag_s > 0 else 1.0
        self._cycle = config.cycle_s
        self._grip_speed = config.gripper_speed
        self.opening = GRIPPER_MAX_OPENING
        self.close_gripper = False
        self.limit_events = 0
        self.blocked = False  # stops following (an obstacle): q stays where it is

    def command(self, q_cmd: np.ndarray) -> None:
        """Accept a commanded position; out-of-range values are clamped and counted."""
        q_cmd = np.asarray(q_cmd, dtype=float)
        clamped = np.clip(q_cmd, self.limits.lower, self.limits.upper)
        if np.any(np.abs(clamped - q_cmd) > 1e-9):
            self.limit_events += 1
        self.planned = clamped

    def step(self, elapsed_s: float | None = None) -> None:
        """Advance one cycle that took ``elapsed_s`` of wall time (default: the nominal cycle).

        The speed limit applies over the time that really passed: on a host without real-time
        scheduling a late cycle receives a command that advanced by more than one nominal cycle
        (the driver samples its stream by the clock), which is not a speed violation.
        """
        dt = self._cycle if elapsed_s is None else min(max(elapsed_s, self._cycle), 4 * self._cycle)
        self._pipeline.append(self.planned.copy())
        target = self._pipeline.pop(0)
        if self.blocked:
            return
        dq = self._alpha * (target - self.q)
        vmax = self.limits.hard_velocity * dt
        if np.any(np.abs(dq) > vmax + 1e-12):
            self.limit_events += 1
        self.q = np.clip(self.q + np.clip(dq, -vmax, vmax), self.limits.lower, self.limits.upper)
        goal = 0.0 if self.close_gripper else GRIPPER_MAX_OPENING
        step = self._grip_speed * self._cycle
        self.opening = float(np.clip(goal, self.opening - step, self.opening + step))


class EgmControllerStub:
    """Both simulated controllers on one thread; ``start()``, ``kill()``, ``close()``.

    Each tick sends the messages built at the end of the previous one (the state the arms reach
    at this tick under the commands received by then), then takes in the commands and builds
    the next: a command received at one tick shows in the feedback of the next, as before.
    Ticks lie on a fixed grid from the start, as a controller's clock: a tick missed by more
    than a cycle (the host stopped the stub) is skipped, the next on the grid comes on time.
    ``ticks`` (robots.abb.cycle_log.SendLog) logs each tick's due time, wake-up and sends.
    """

    def __init__(self, config: StubConfig | None = None):
        from abb_robot_client._egm_protobuf import egm_pb2

        self._pb = egm_pb2
        self.config = config or StubConfig()
        q0 = self.config.start_q or {}
        # One cycle of the delay is the send-ahead (below): the arms delay the rest.
        ahead = replace(self.config, delay_cycles=max(self.config.delay_cycles - 1, 0))
        self.arms = {a: ArmSim(a, q0.get(a, np.zeros(6)), ahead) for a in ARMS}
        self._socks = {}
        source = self.config.source_ports or {}
        for a in ARMS:
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            s.bind(("127.0.0.1", int(source.get(a, 0))))  # loopback only; we send to the sensor
            s.setblocking(False)
            self._socks[a] = s
        self._rng = np.random.default_rng(self.config.seed)
        self._outbox: list[tuple[float, int, str, tuple[float, Any]]] = []
        self._seq = 0
        self._seqno = dict.fromkeys(ARMS, 0)  # messages generated per arm (lost ones too)
        self._motors_on = True
        self._alive = threading.Event()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.sent = dict.fromkeys(ARMS, 0)
        self.received = dict.fromkeys(ARMS, 0)
        self.dropped = 0
        self.started_at = 0.0
        self.scheduling = "not started"
        self.ticks = SendLog()  # each tick's due time, wake-up and sends (robots.abb.lateness)

    # ------------------------------------------------------------------ control
    def start(self) -> EgmControllerStub:
        for a in ARMS:  # build the kinematics (tens of ms) before the loop needs them
            arm_kinematics(a)
        self._alive.set()
        self._thread = threading.Thread(target=self._run, name="egm-stub", daemon=True)
        self.started_at = time.perf_counter()
        self._thread.start()
        return self

    def kill(self) -> None:
        """Go silent at once (no feedback, commands ignored), like a lost connection."""
        self._alive.clear()

    def revive(self) -> None:
        """Start talking again after ``kill()``."""
        self._alive.set()

    def block(self, arm: str, blocked: bool = True) -> None:
        """The arm stops following its commands (an obstacle), or follows again."""
        self.arms[arm].blocked = blocked

    def motors_off(self) -> None:
        """An emergency stop: both arms stop where they are and report MOTORS_OFF."""
        self._motors_on = False
        for sim in self.arms.values():
            sim.blocked = True

    @property
    def addresses(self) -> dict[str, tuple[str, int]]:
        """``(host, port)`` each controller sends from (what the driver must trust)."""
        return {a: self._socks[a].getsockname()[:2] for a in ARMS}

    @property
    def alive(self) -> bool:
        """Whether the stub is sending feedback (False after ``kill()``)."""
        return self._alive.is_set()

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
        for s in self._socks.values():
            s.close()

    def __enter__(self) -> EgmControllerStub:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ loop
    def _run(self) -> None:
        self.scheduling = try_realtime(self.config.rt_priority) + pin_cpu(self.config.cpu)
        cycle, spin = self.config.cycle_s, self.config.spin_s
        next_t = last_step = time.perf_counter()
        ready: dict[str, Any] = {}  # each arm's message for the coming tick
        delay = RunDelay()
        try:
            while not self._stop.is_set():
                # The tick: take in the commands of the last cycle, send what was built for
                # this tick, then move the arms to the next one and build its messages.
                # Building (0.3 ms median, 0.6 ms p99 here) then never shifts when a message
                # leaves, as on a controller that samples and sends on its clock; every reply
                # had a whole cycle to arrive, so each tick moves on the command of the one
                # before (none skipped). Taken in before the send, never after it: a fast
                # reply to this tick's message would otherwise move some ticks a cycle ahead
                # of others (steps of two cycles' motion, clamped at the speed limit).
                self.ticks.tick(next_t, time.perf_counter(), delay.step())
                alive = self._alive.is_set()
                for a in ARMS:
                    if alive:
                        self._receive(a)
                        if a in ready:
                            self._queue(a, ready[a], next_t)
                ready.clear()
                self._flush(next_t)
                now = time.perf_counter()
                elapsed, last_step = now - last_step, now
                if alive:
                    for a in ARMS:
                        self.arms[a].step(elapsed)
                        ready[a] = self._message(a)
                next_t += cycle
                behind = time.perf_counter() - next_t
                if behind > cycle:  # stalled (the host): skip the ticks lost, keep the clock
                    next_t += math.floor(behind / cycle) * cycle
                pace_until(next_t, spin)
        finally:
            delay.close()

    def _receive(self, arm: str) -> None:
        sock = self._socks[arm]
        while True:
            try:
                buf = sock.recv(65536)
            except (BlockingIOError, OSError):
                return
            if self.config.loss and self._rng.random() < self.config.loss:
                self.dropped += 1
                continue
            msg = self._pb.EgmSensor()
            msg.ParseFromString(buf)
            self.received[arm] += 1
            sim = self.arms[arm]
            if len(msg.planned.joints.joints) == 6:
                sim.command(np.radians(np.array(msg.planned.joints.joints)))
            if len(msg.RAPIDtoRobot.dnum) >= 1:
                sim.close_gripper = msg.RAPIDtoRobot.dnum[0] > 0.5

    def _queue(self, arm: str, payload: Any, tick: float) -> None:
        """Send ``payload`` at the first tick ``latency_s`` after ``tick`` (the nominal time of
        this one: the delay is a whole number of cycles, the same for every message).
        """
        if self.config.loss and self._rng.random() < self.config.loss:
            self.dropped += 1
            return
        due = tick + self.config.latency_s - 1e-6
        heapq.heappush(self._outbox, (due, self._seq, arm, (time.time(), payload)))
        self._seq += 1

    def _flush(self, tick: float) -> None:
        due = []
        while self._outbox and self._outbox[0][0] <= tick:
            _, _, arm, (t, msg) = heapq.heappop(self._outbox)
            # Stamped with when it would have left without the simulated network delay: on
            # one host the driver can tell the sender's timing from the delivery.
            msg.feedBack.time.sec = int(t)
            msg.feedBack.time.usec = int((t % 1) * 1e6)
            due.append((arm, msg.SerializeToString(), msg.header.seqno))
        # Two controllers send at the same tick, each on its own: the driver's answer to the
        # first must not hold up the second's send. On the EGM loop's CPU (a priority below
        # it, see StubConfig.cpu) the first send would wake the loop at once, so the sends go
        # out at the top real-time priority, then the stub steps back.
        boost = len(due) > 1 and self.config.cpu is not None and bool(self.config.rt_priority)
        if boost:
            _fifo(_TOP_PRIORITY)
        for arm, data, seqno in due:
            at = time.perf_counter()
            try:
                self._socks[arm].sendto(data, ("127.0.0.1", self.config.ports[arm]))
            except OSError:
                continue
            self.sent[arm] += 1
            self.ticks.sent(ARMS.index(arm), at, seqno)
        if boost:
            _fifo(int(self.config.rt_priority or 0))

    def _message(self, arm: str) -> Any:
        pb, sim = self._pb, self.arms[arm]
        m = pb.EgmRobot()
        self._seqno[arm] += 1
        m.header.seqno = self._seqno[arm]
        m.header.tm = int((time.perf_counter() - self.started_at) * 1000) & 0xFFFFFFFF
        m.header.mtype = pb.EgmHeader.MessageType.Value("MSGTYPE_DATA")
        m.feedBack.joints.joints.extend(np.degrees(sim.q).tolist())
        _set_pose(m.feedBack.cartesian, arm, sim.q)
        m.planned.joints.joints.extend(np.degrees(sim.planned).tolist())
        _set_pose(m.planned.cartesian, arm, sim.planned)
        motors = "MOTORS_ON" if self._motors_on else "MOTORS_OFF"
        m.motorState.state = pb.EgmMotorState.MotorStateType.Value(motors)
        m.mciState.state = pb.EgmMCIState.MCIStateType.Value("MCI_RUNNING")
        m.rapidExecState.state = pb.EgmRapidCtrlExecState.RapidCtrlExecStateType.Value(
            "RAPID_RUNNING"
        )
        m.RAPIDfromRobot.dnum.extend([sim.opening * 1000.0, float(sim.limit_events)])
        return m


def _fifo(priority: int) -> None:
    """SCHED_FIFO ``priority`` for the calling thread (the stub's loop got it at start)."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (AttributeError, OSError):
        pass


def _set_pose(pose: Any, arm: str, q: np.ndarray) -> None:
    """TCP pose in the arm's base frame, mm and quaternion wxyz (every required field set)."""
    tcp = arm_kinematics(arm).fk(q)
    base = arm_kinematics(arm).base_in_world
    x, y, z = (tcp.position - base) * 1000.0
    pose.pos.x, pose.pos.y, pose.pos.z = float(x), float(y), float(z)
    w, qx, qy, qz = tcp.quaternion
    pose.orient.u0, pose.orient.u1, pose.orient.u2, pose.orient.u3 = (
        float(w),
        float(qx),
        float(qy),
        float(qz),
    )
