"""Timing of each EGM message on the driver's side, and the jitter figures drawn from it.

Per message the driver logs when it took it in (``time.perf_counter`` and the wall clock), the
controller's own time stamp of it (``feedBack.time``), and when the reply left. From these:

- **receive jitter** ``|interval - cycle|`` between messages as the driver takes them in (the
  figure the benchmarks have always given): the sender's timing, the link and the driver's
  wake-up together;
- **sender jitter**, the same over the controller's stamps: the sender's own timing alone;
- **delivery** (wall clock at intake minus the stamp): the link plus the driver's wake-up. Only
  meaningful when sender and driver share a clock (the stub on this host); a real controller's
  clock is its own, so there this figure is an offset, not a latency;
- **reply** (reply sent minus intake): what the driver adds before the controller hears back;
- **response** (delivery plus reply, per message): from the controller's send to the driver's
  reply, what a controller sees on top of its network (one host only, as delivery).

Preallocated ring buffers: logging a message allocates nothing (the loop runs at 250 Hz for
hours).
"""

from __future__ import annotations

import numpy as np

__all__ = ["CycleLog"]

_FIELDS = 4  # intake (perf_counter), intake (wall clock), sender's stamp, reply sent (perf)


class CycleLog:
    """The last ``capacity`` messages of one arm (65536: 4.4 min at 250 Hz)."""

    def __init__(self, cycle_s: float, capacity: int = 1 << 16):
        self.cycle_s = cycle_s
        self._rows = np.full((capacity, _FIELDS), np.nan)
        self._n = 0

    def intake(self, perf: float, wall: float, stamp: float | None) -> int:
        """Log a message taken in; returns its row (for :meth:`replied`)."""
        i = self._n % len(self._rows)
        row = self._rows[i]
        row[0], row[1] = perf, wall
        row[2] = np.nan if stamp is None else stamp
        row[3] = np.nan
        self._n += 1
        return i

    def replied(self, row: int, perf: float) -> None:
        """The reply to the message of ``row`` left at ``perf``."""
        self._rows[row, 3] = perf

    def __len__(self) -> int:
        return min(self._n, len(self._rows))

    def _ordered(self) -> np.ndarray:
        cap = len(self._rows)
        if self._n <= cap:
            return self._rows[: self._n]
        i = self._n % cap
        return np.concatenate([self._rows[i:], self._rows[:i]])

    def stats(self, skip: int = 10) -> dict[str, float]:
        """Rate [Hz]; p50/p99 of receive and sender jitter, delivery and reply [ms]; max gaps.

        ``skip``: leading messages left out (connection set-up).
        """
        rows = self._ordered()[skip:]
        if len(rows) < 3:
            return {"n": float(len(rows))}
        d = np.diff(rows[:, 0])
        out = {"n": float(len(d)), "rate_hz": float(1.0 / d.mean())}
        out.update(_spread("", np.abs(d - self.cycle_s) * 1000, "jitter_ms"))
        out["max_interval_ms"] = float(d.max() * 1000)
        stamps = rows[:, 2]
        if np.all(np.isfinite(stamps)):
            ds = np.diff(stamps)
            out.update(_spread("sender_", np.abs(ds - self.cycle_s) * 1000, "jitter_ms"))
            out["sender_max_interval_ms"] = float(ds.max() * 1000)
            out.update(_spread("delivery_", (rows[:, 1] - stamps) * 1000, "ms", with_max=True))
        reply = (rows[:, 3] - rows[:, 0]) * 1000
        answered = np.isfinite(reply)
        if answered.any():
            out.update(_spread("reply_", reply[answered], "ms", with_max=True))
            if np.all(np.isfinite(stamps)):
                response = (rows[:, 1] - stamps) * 1000 + reply
                out.update(_spread("response_", response[answered], "ms", with_max=True))
        return out


def _spread(prefix: str, x: np.ndarray, unit: str, with_max: bool = False) -> dict[str, float]:
    out = {
        f"{prefix}p50_{unit}": float(np.percentile(x, 50)),
        f"{prefix}p99_{unit}": float(np.percentile(x, 99)),
    }
    if with_max:
        out[f"{prefix}max_{unit}"] = float(x.max())
    return out
