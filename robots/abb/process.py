"""The EGM loop in its own process, so that planning and rendering never delay a cycle.

In one process the 250 Hz loop shares the GIL with the planner: a thread computing a line
holds it for up to the switch interval at a time (p99 jitter 2.4 ms at 1 ms, 24.5 ms at the
default 5 ms; see benchmarks/bench_robots.py). Here the :class:`~tracer_bt.robots.abb.driver.
EgmDriver` runs in a child process (a fresh interpreter running robots.abb.egm_child: nothing of the
main process - threads, locks, a user's ``__main__`` - is inherited), and the two sides share
memory:

- **setpoints**, main -> EGM process: a feeder thread samples the ``MotionStreamer`` every
  :data:`FEED_S`, every :data:`SAMPLE_S` over the next :data:`HORIZON` samples (512 ms),
  into a shared buffer (with a
  sequence counter: odd while it is written); the child interpolates the setpoint for each
  controller message. A stall of the main process up to the horizon costs nothing.
- **feedback**, EGM process -> main: each arm's joints, planned joints, opening and arrival
  time, read by ``feedback``; faults, warnings and statistics come over a pipe.

The plan's clock (``plan_now``, the ``MotionStreamer``'s) runs :data:`PLAN_AHEAD_S` (100 ms)
ahead of what the EGM process plays: a motion planned to start now (arms at rest start at once)
is due 100 ms later, so it is in the buffer in time though the feeder may be held up (the
planner's GIL, a loaded host); a later buffer would make the stream jump, which the driver
refuses (a fault). Samples that fall behind the plan's clock are kept as first written. The
price: commands and the brake reach the arms 100 ms after they are given.

A fault in either process stops the arms. Main process gone or stalled (no new buffer for
:data:`STALE_S`): the child brakes from the setpoint state it streamed last (Ruckig, the
datasheet limits) and holds, and faults. EGM process dead: the main side faults ("EGM process
died") and brakes its motions; the controllers, no longer answered, stop on their own EGM
timeout. Only the fault reasons cross the pipe; the brake never waits for the other process.
"""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from multiprocessing import shared_memory
from multiprocessing.connection import Connection
from typing import Any, cast

import numpy as np
from tracer_bt.robots.abb.cycle_log import COLUMNS
from tracer_bt.robots.abb.driver import ArmFeedback, wait_for_feedback
from tracer_bt.robots.abb.egm_shared import (
    FB_SIZE,
    FEED_S,
    HORIZON,
    PLAN_AHEAD_S,
    SAMPLE_S,
    SP_SIZE,
    STALE_S,
    read_block,
    views,
    write_block,
)
from tracer_bt.robots.abb.realtime import try_realtime
from tracer_bt.robots.models import ARMS

from tracer_bt.errors import RobotError

__all__ = ["FEED_S", "HORIZON", "STALE_S", "EgmProcess"]


@dataclass
class _Link:
    """Where a channel listens and whom it trusts (what ``describe`` shows)."""

    address: tuple[str, int]
    controller: tuple[str, int]


class EgmProcess:
    """The EGM driver's face in the main process, its loop in a child (same interface as
    :class:`~tracer_bt.robots.abb.driver.EgmDriver` where the robot uses it).

    ``setpoint`` is sampled by the feeder thread, ``on_cycle`` called after each feed.
    """

    def __init__(
        self,
        ports: Mapping[str, int],
        setpoint: Callable[[str, float], tuple[np.ndarray, bool]],
        *,
        on_cycle: Callable[[float], None] = lambda t: None,
        on_fault: Callable[[str], None] = lambda reason: None,
        on_warning: Callable[[str], None] = lambda message: None,
        missing_cycles: int = 15,
        cycle_s: float = 0.004,
        rt_priority: int | None = None,
        controller: Mapping[str, tuple[str, int]] | None = None,
        bind_host: str | None = None,
        cpu: int | None = None,
        **_ignored: object,
    ):
        self._setpoint, self._on_cycle = setpoint, on_cycle
        self._on_fault, self._on_warning = on_fault, on_warning
        self.missing_cycles, self.cycle_s = missing_cycles, cycle_s
        self.scheduling = "own process"
        self.fault: str | None = None
        self.fault_at: float | None = None
        self._t0 = time.perf_counter()
        self._shm = shared_memory.SharedMemory(create=True, size=(SP_SIZE + 2 * FB_SIZE) * 8)
        self._sp, self._fb = views(self._shm.buf)
        self._sp[:] = 0.0
        self._fb[:] = 0.0
        self._fb_cache: list[np.ndarray | None] = [None, None]
        self._last_feed: tuple[int, dict[str, np.ndarray] | None] = (0, None)
        self._died = False
        args = {
            "ports": dict(ports),
            "missing_cycles": missing_cycles,
            "cycle_s": cycle_s,
            "rt_priority": rt_priority,
            "controller": {a: list(c) for a, c in controller.items()} if controller else None,
            "bind_host": bind_host,
            "cpu": cpu,
            "t0": self._t0,
        }
        self._args = args
        self._conn: Connection | None = None
        self._proc: subprocess.Popen[bytes] | None = None
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._stats: dict[str, Any] | None = None
        self._stats_ready = threading.Event()
        self.ports: dict[str, int] = {}
        self.channels: dict[str, _Link] = {}
        # The feeder runs one real-time priority below the EGM loop: under a loaded host its
        # normal-priority wake-ups came 12 ms apart at the median (8 ms asked) and up to 70 ms;
        # at SCHED_FIFO 8 ms and the buffer stays fresh. It needs the GIL all the same: a
        # C call holding it longer than PLAN_AHEAD_S still makes the next buffer jump.
        self._feeder_priority = rt_priority - 1 if rt_priority and rt_priority > 1 else None
        self.feeder_scheduling = "not started"
        self._feeder = threading.Thread(target=self._feed, name="egm-feeder", daemon=True)

    def now(self) -> float:
        """Driver time [s] (the same clock in both processes)."""
        return time.perf_counter() - self._t0

    def start(self) -> EgmProcess:
        """Start the EGM process and wait (10 s at most) until its sockets are bound."""
        mine, theirs = socket.socketpair()
        command = [sys.executable, "-m", "tracer_bt.robots.abb.egm_child", self._shm.name]
        command.append(str(theirs.fileno()))
        self._proc = subprocess.Popen(
            [*command, json.dumps(self._args)], pass_fds=[theirs.fileno()], close_fds=True
        )
        theirs.close()
        self._conn = Connection(mine.detach())
        if not self._conn.poll(10.0):
            self.close()
            raise RobotError("the EGM process did not start within 10 s")
        msg = self._conn.recv()
        if msg[0] == "fault":  # bind refused and the like
            self.close()
            raise RobotError(msg[1])
        _, self.ports, links = msg
        self.channels = {a: _Link(tuple(ad), tuple(c)) for a, (ad, c) in links.items()}
        self._feeder.start()
        return self

    @property
    def feedback(self) -> dict[str, ArmFeedback | None]:
        out: dict[str, ArmFeedback | None] = {}
        for k, a in enumerate(ARMS):
            v = self._fb_cache[k] = read_block(self._fb[k], self._fb_cache[k])
            if v is None:
                out[a] = None
                continue
            out[a] = None if v[15] == 0 else ArmFeedback(v[1:7], v[7:13], v[13], v[14], int(v[15]))
        return out

    def wait_connected(self, timeout_s: float = 2.0) -> dict[str, ArmFeedback]:
        """Block until both arms have sent feedback (as EgmDriver.wait_connected)."""
        return cast(dict[str, ArmFeedback], wait_for_feedback(self, timeout_s))

    # ------------------------------------------------------------------ feeding
    def plan_now(self) -> float:
        """The plan's clock: :data:`PLAN_AHEAD_S` ahead of what the EGM process plays."""
        return self.now() + float(PLAN_AHEAD_S)

    def _feed_once(self) -> None:
        """Write the setpoints from now (on a grid of SAMPLE_S) over the horizon.

        Samples before the plan's clock were written while they lay ahead of it and are kept
        as they were (the planner no longer knows them: a brake replaces the motion it leaves);
        the rest are sampled from the plan.
        """
        fb = self.feedback
        if any(fb[a] is None for a in ARMS):
            return  # connecting: the EGM process holds each arm where it reports
        first = int(self.now() / SAMPLE_S)  # grid index of the first sample
        ahead = self.plan_now()
        prev_first, prev = self._last_feed
        vals = np.empty(SP_SIZE - 1)
        vals[1] = first * SAMPLE_S
        feed = {}
        for k, a in enumerate(ARMS):
            qs = np.empty((HORIZON, 6))
            for i in range(HORIZON):
                j = first + i - prev_first
                if (first + i) * SAMPLE_S < ahead and prev is not None and 0 <= j < HORIZON:
                    qs[i] = prev[a][j]
                else:
                    qs[i] = self._setpoint(a, (first + i) * SAMPLE_S)[0]
            closed = self._setpoint(a, ahead)[1]
            feed[a] = qs
            vals[2 + k] = 1.0 if closed else 0.0
            vals[4 + k * HORIZON * 6 : 4 + (k + 1) * HORIZON * 6] = qs.ravel()
        self._last_feed = (first, feed)
        vals[0] = time.perf_counter()
        write_block(self._sp, vals)

    @property
    def _pipe(self) -> Connection[Any, Any]:
        """The socket pair to the EGM process (there once :meth:`start` has run)."""
        if self._conn is None:
            raise RobotError("the EGM process is not started")
        return self._conn

    @property
    def _child(self) -> subprocess.Popen[bytes]:
        if self._proc is None:
            raise RobotError("the EGM process is not started")
        return self._proc

    def _feed(self) -> None:
        self.feeder_scheduling = try_realtime(self._feeder_priority)
        while not self._stop.is_set():
            began = time.perf_counter()
            if self._child.poll() is not None:  # keep advancing the handles: they end braked
                if not self._died:
                    self._died = True
                    code = self._child.returncode
                    self._raise_fault(f"EGM process died (exit code {code})", always=True)
                self._on_cycle(self.now())
                self._stop.wait(FEED_S)
                continue
            try:
                self._feed_once()
                self._on_cycle(self.now())
                self._poll_child()
            except (EOFError, OSError):  # the pipe broke: the child is going; poll() says how
                time.sleep(0.01)
                continue
            except Exception as e:  # never leave the child without fresh setpoints silently
                self._raise_fault(f"EGM feeder error: {type(e).__name__}: {e}")
            self._stop.wait(max(FEED_S - (time.perf_counter() - began), 0.0))

    def _poll_child(self) -> None:
        while self._pipe.poll():
            msg = self._pipe.recv()
            if msg[0] == "fault":
                self._raise_fault(msg[1])
            elif msg[0] == "warning":
                self._on_warning(msg[1])
            elif msg[0] == "stats":
                self._stats = {"cycle": msg[1], "link": msg[2]}
                self._stats_ready.set()
            elif msg[0] == "note":  # what the EGM process got of the OS (locked memory)
                self.scheduling = "own process" + msg[1]
            elif msg[0] == "rows":
                self._stats = {"rows": msg[1]}
                self._stats_ready.set()

    def _raise_fault(self, reason: str, *, always: bool = False) -> None:
        """The first fault (later ones are consequences), or ``always`` (the process died:
        reported once even after another fault, since nothing streams any more).
        """
        with self._lock:
            if self.fault is not None and not always:
                return
            if self.fault is None:
                self.fault, self.fault_at = reason, time.perf_counter()
        self._on_fault(reason)

    # ------------------------------------------------------------------ control
    def resume(self) -> None:
        with self._lock:
            self.fault = self.fault_at = None
        self._pipe.send("resume")

    def _ask_stats(self) -> dict[str, Any]:
        self._stats_ready.clear()
        self._pipe.send("stats")
        self._stats_ready.wait(1.0)
        return self._stats or {"cycle": {}, "link": {}}

    def cycle_stats(self, arm: str = "left", skip: int = 10) -> dict[str, float]:
        """The child driver's feedback interval statistics of ``arm`` (see EgmDriver)."""
        return cast(dict[str, float], self._ask_stats()["cycle"].get(arm, {"n": 0.0}))

    def link_stats(self) -> dict[str, dict[str, float]]:
        return cast(dict[str, dict[str, float]], self._ask_stats()["link"])

    def cycle_rows(self, arm: str = "left") -> np.ndarray:
        """The child driver's message log of ``arm`` (see EgmDriver.cycle_rows)."""
        self._stats_ready.clear()
        self._pipe.send("rows")
        self._stats_ready.wait(2.0)
        rows = (self._stats or {}).get("rows", {}).get(arm)
        return rows if rows is not None else np.zeros((0, len(COLUMNS)))

    def close(self) -> None:
        self._stop.set()
        if self._feeder.is_alive():
            self._feeder.join(timeout=1.0)
        if self._proc is not None and self._proc.poll() is None:
            try:
                self._pipe.send("close")
            except (OSError, RobotError):  # a pipe gone, or never made: terminate below
                pass
            try:
                self._proc.wait(timeout=2.0)
            except subprocess.TimeoutExpired:
                self._proc.terminate()
                self._proc.wait(timeout=1.0)
        if self._conn is not None:
            self._conn.close()
        self._shm.close()
        self._shm.unlink()
