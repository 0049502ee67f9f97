"""Where each late EGM message lost its time: the sender, the delivery or the driver.

The jitter of record is ``abs(interval - cycle)`` between the driver's intakes. With both sides'
logs on one host (the stub's :class:`~tracer_bt.robots.abb.cycle_log.SendLog`, the driver's
:class:`~tracer_bt.robots.abb.cycle_log.CycleLog`, joined by ``seqno``; ``perf_counter`` is one
clock for every process of a Linux host) each message's lateness ``intake - due`` splits into

- ``sender_wake``: the stub woke after its tick was due (its timer, its CPU);
- ``sender_work``: from that wake-up to its send (the stub's own code, the other arm's send);
- ``delivery``: from the send to the end of the driver's wait (the kernel's loopback and the
  driver's wake-up);
- ``driver``: from the end of the wait to the intake (decoding, the other arm's message first).

An interval off by more than the bound changes one of these (or the grid: a tick skipped) by
the most; that one is the event's cause. A late wake-up (sender's or driver's) during which
the kernel saw the thread runnable (``run_delay``) was held up by this kernel (another task,
a kernel section): ``guest``; otherwise its timer or its wake-up fired late, which on a
virtual machine means the host did not run the vCPU: ``host``. ``sender_work`` and
``driver`` are the project's code; ``guest`` is what placement on the machine can change;
``host`` is beyond the guest.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from tracer_bt.robots.abb.cycle_log import COLUMNS, SEND_COLUMNS

__all__ = ["CAUSES", "trace_late_messages"]

#: Causes of an interval off by more than the bound, in the order reported.
CAUSES = (
    "sender_wake_host",
    "sender_wake_guest",
    "sender_work",
    "delivery_host",
    "delivery_guest",
    "driver",
    "grid",
)
_D = {c: i for i, c in enumerate(COLUMNS)}
_S = {c: i for i, c in enumerate(SEND_COLUMNS)}


def trace_late_messages(
    driver_rows: np.ndarray,
    ticks: np.ndarray,
    arm_index: int,
    cycle_s: float = 0.004,
    bound_ms: float = 1.0,
    skip: int = 10,
) -> dict[str, Any]:
    """Count the intervals of one arm off by more than ``bound_ms``, by cause.

    Args:
        driver_rows: the driver's log of the arm (``cycle_rows``, :data:`COLUMNS`).
        ticks: the stub's log (``SendLog.rows()``, :data:`SEND_COLUMNS`).
        arm_index: 0 left, 1 right.
        cycle_s: nominal cycle [s].
        bound_ms: an interval this far from the cycle is an event.
        skip: leading messages left out (connection set-up).

    Returns:
        ``events`` (intervals off by more than the bound), ``matched`` (intervals with both
        sides logged), per cause the count (``n_<cause>``) and the summed change [ms]
        (``ms_<cause>``), and ``worst``: the 5 largest events with their components [ms].
    """
    rows = driver_rows[skip:]
    seq_col = ticks[:, _S["seq_left"] + arm_index]
    known = np.isfinite(seq_col)
    by_seq = dict(zip(seq_col[known].astype(np.int64).tolist(), np.flatnonzero(known).tolist()))
    idx = [by_seq.get(int(s), -1) if np.isfinite(s) else -1 for s in rows[:, _D["seqno"]]]
    ok = np.array(idx) >= 0
    t = ticks[np.where(ok, idx, 0)]
    due, woke_s = t[:, _S["due"]], t[:, _S["woke"]]
    sent = t[:, _S["sent_left"] + arm_index]
    woke_d, intake = rows[:, _D["woke"]], rows[:, _D["intake"]]
    parts = np.stack(
        [woke_s - due, sent - woke_s, woke_d - sent, intake - woke_d], axis=1
    )  # sender_wake, sender_work, delivery, driver [s] per message
    guest_s = t[:, _S["run_delay"]]
    guest_d = np.nan_to_num(rows[:, _D["run_delay"]])
    out: dict[str, Any] = {"matched": 0, "events": 0, "worst": []}
    out.update({f"n_{c}": 0 for c in CAUSES})
    out.update({f"ms_{c}": 0.0 for c in CAUSES})
    both = ok[1:] & ok[:-1] & np.all(np.isfinite(parts[1:]), axis=1)
    both &= np.all(np.isfinite(parts[:-1]), axis=1)
    out["matched"] = int(both.sum())
    dev = (np.diff(intake) - cycle_s) * 1000
    grid = (np.diff(due) - cycle_s) * 1000
    change = np.diff(parts, axis=0) * 1000
    events = []
    for k in np.flatnonzero(both & (np.abs(dev) > bound_ms)):
        size = np.abs(np.concatenate([change[k], [grid[k]]]))
        j = int(np.argmax(size))
        # the message whose part grew is the late one (k + 1 if it grew, k if it shrank)
        m = k + 1 if (j < 4 and change[k, j] > 0) else k
        if j == 0:
            cause = "sender_wake_guest" if guest_s[m] >= 0.5 * parts[m, 0] else "sender_wake_host"
        elif j == 1:
            cause = "sender_work"
        elif j == 2:
            cause = "delivery_guest" if guest_d[m] >= 0.5 * parts[m, 2] else "delivery_host"
        elif j == 3:
            cause = "driver"
        else:
            cause = "grid"
        out[f"n_{cause}"] += 1
        out[f"ms_{cause}"] += float(size[j])
        events.append((abs(float(dev[k])), cause, parts[m] * 1000, float(grid[k])))
    out["events"] = len(events)
    events.sort(key=lambda e: -e[0])
    out["worst"] = [
        {
            "interval_off_ms": round(e[0], 3),
            "cause": e[1],
            "sender_wake_ms": round(float(e[2][0]), 3),
            "sender_work_ms": round(float(e[2][1]), 3),
            "delivery_ms": round(float(e[2][2]), 3),
            "driver_ms": round(float(e[2][3]), 3),
            "grid_ms": round(e[3], 3),
        }
        for e in events[:5]
    ]
    return out
