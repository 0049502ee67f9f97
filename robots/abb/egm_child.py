"""The EGM process itself (``python -m tracer_bt.robots.abb.egm_child SHM FD ARGS``): an
:class:`~tracer_bt.robots.abb.driver.EgmDriver` whose setpoints come from shared memory.

Started by :class:`tracer_bt.robots.abb.process.EgmProcess` (see there for the design): it
interpolates the setpoint of each controller message from the main process's buffer, brakes
(Ruckig, from what it streamed last) and holds when that buffer goes stale, writes each arm's
feedback back, and answers ``stats`` / ``resume`` / ``close`` over the socket pair.
"""

from __future__ import annotations

import gc
import json
import os
import select
import sys
import time
from collections.abc import Callable
from multiprocessing import resource_tracker, shared_memory
from multiprocessing.connection import Connection
from typing import Any

import numpy as np
from tracer_bt.robots.abb.egm_shared import (
    HORIZON,
    SAMPLE_S,
    STALE_S,
    read_block,
    views,
    write_block,
)
from tracer_bt.robots.models import ARMS

__all__ = ["serve"]

_GC_YOUNG = 700  # objects allocated since the last collection that start one (Python's default)


def serve(name: str, conn: Connection[Any, Any], args: dict[str, Any]) -> None:
    """The EGM process: a driver whose setpoints come from the shared buffer."""
    from tracer_bt.robots.abb.driver import EgmDriver
    from tracer_bt.robots.abb.realtime import lock_memory, try_realtime
    from tracer_bt.robots.limits import arm_limits
    from tracer_bt.robots.trajectory import plan_brake

    shm = shared_memory.SharedMemory(name=name)
    resource_tracker.unregister(shm._name, "shared_memory")  # type: ignore[attr-defined]  # the main process owns it
    sp, fb = views(shm.buf)
    braking: dict[str, tuple[float, Any] | None] = dict.fromkeys(ARMS)
    last: dict[str, tuple[float, np.ndarray, np.ndarray]] = {}
    state: dict[str, Any] = {"stale": False}
    cache: dict[str, np.ndarray | None] = {}
    parent = os.getppid()

    def fault(reason: str) -> None:
        conn.send(("fault", reason))

    def setpoint(arm: str, t: float) -> tuple[np.ndarray, bool]:
        k = ARMS.index(arm)
        snap = cache["sp"] = read_block(sp, cache.get("sp"))
        if snap is None or snap[1] == 0.0:  # no setpoints yet: hold where the arm is
            return driver.feedback[arm].q, False
        fresh = time.perf_counter() - snap[1] < STALE_S
        if not fresh and not state["stale"]:
            state["stale"] = True
            fault(f"main process stopped feeding setpoints for {STALE_S * 1000:.0f} ms; braked")
        if state["stale"] or braking[arm] is not None:
            if braking[arm] is None:  # brake from what was streamed last
                t_last, q_last, dq_last = last[arm]
                seg = plan_brake(q_last, dq_last, np.zeros(6), arm_limits(arm))
                braking[arm] = (t_last, seg)
            t_b, seg = braking[arm]  # type: ignore[misc]  # set just above
            q = seg.at(min(max(t - t_b, 0.0), seg.duration))[0]
            return q, bool(snap[3 + k])
        start = snap[2]
        qs = snap[5 + k * HORIZON * 6 : 5 + (k + 1) * HORIZON * 6].reshape(HORIZON, 6)
        x = min(max((t - start) / SAMPLE_S, 0.0), HORIZON - 1.0)
        i = min(int(x), HORIZON - 2)
        q = qs[i] + (x - i) * (qs[i + 1] - qs[i])
        if arm in last and t > last[arm][0]:
            dq = (q - last[arm][1]) / (t - last[arm][0])
        else:
            dq = np.zeros(6)
        last[arm] = (t, q.copy(), dq)
        return q, bool(snap[3 + k])

    def cycle_done(_t: float) -> None:
        # Collections run here, between messages, never while one waits (automatic ones start
        # in any allocation: decoding, the setpoint); at ten times the threshold regardless (a
        # link that never pauses), and every hundredth goes through all generations (after
        # gc.freeze: only what this loop made).
        young = gc.get_count()[0]
        if young > _GC_YOUNG and (young > 10 * _GC_YOUNG or not select.select(socks, [], [], 0)[0]):
            state["collections"] = state.get("collections", 0) + 1
            gc.collect(2 if state["collections"] % 100 == 0 else 1)
        if state["stale"] and os.getppid() != parent:  # orphaned: braked and held; now go
            if time.perf_counter() - state.setdefault("orphan", time.perf_counter()) > 2.0:
                driver._stop.set()
        for k, a in enumerate(ARMS):
            f = driver.feedback[a]
            if f is not None:
                vals = np.concatenate([f.q, f.planned, [f.opening, f.received_at, f.count]])
                write_block(fb[k], vals)
        if not conn.closed and conn.poll():
            what = conn.recv()
            if what == "stats":
                conn.send(("stats", {a: driver.cycle_stats(a) for a in ARMS}, driver.link_stats()))
            elif what == "rows":
                conn.send(("rows", {a: driver.cycle_rows(a) for a in ARMS}))
            elif what == "resume":
                state["stale"] = False
                braking.update(dict.fromkeys(ARMS))
                driver.resume()
            elif what == "close":
                driver._stop.set()

    try:
        driver = _driver(EgmDriver, args, setpoint, cycle_done, fault, conn)
    except Exception as e:  # a bind refused, no route: the main process raises it
        conn.send(("fault", str(e)))
        shm.close()
        return
    links = {a: (ch.address, ch.controller) for a, ch in driver.channels.items()}
    socks = [ch.sock for ch in driver.channels.values()]
    conn.send(("ready", driver.ports, links))
    driver._t0 = args["t0"]
    gc.freeze()  # all there is now lives as long as the process: collections skip it
    gc.disable()  # ... and the rest are collected between ticks (cycle_done)
    conn.send(("note", lock_memory()))
    driver.start()
    # The main thread only waits from here on, but it took the GIL a moment ago: real-time too,
    # so that no normal-priority slice of this process can hold the GIL the loop needs.
    try_realtime(args["rt_priority"])
    try:
        driver._thread.join()
    finally:
        driver.close()
        shm.close()


def _driver(
    cls: Any,
    args: dict[str, Any],
    setpoint: Callable[[str, float], tuple[np.ndarray, bool]],
    cycle_done: Callable[[float], None],
    fault: Callable[[str], None],
    conn: Connection[Any, Any],
) -> Any:
    return cls(
        args["ports"],
        setpoint,
        on_cycle=cycle_done,
        on_fault=fault,
        on_warning=lambda m: conn.send(("warning", m)),
        missing_cycles=args["missing_cycles"],
        cycle_s=args["cycle_s"],
        rt_priority=args["rt_priority"],
        controller=args["controller"],
        bind_host=args["bind_host"],
        cpu=args.get("cpu"),
    )


if __name__ == "__main__":  # the EGM process: python -m tracer_bt.robots.abb.egm_child SHM FD ARGS
    _args = json.loads(sys.argv[3])
    if _args["controller"]:
        _args["controller"] = {a: tuple(c) for a, c in _args["controller"].items()}
    serve(sys.argv[1], Connection(int(sys.argv[2])), _args)
