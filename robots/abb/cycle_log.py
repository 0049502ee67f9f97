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

Each row also keeps the message's ``seqno``, when the driver's wait for it ended (``woke``:
``select`` returned) and how long the driver's thread had waited runnable but not running
since its previous wake-up (``run_delay``), and :class:`SendLog` keeps the sender's side (the
stub: each tick's due time, wake-up and sends), so that each late message can be traced to
the sender, the delivery or the driver (robots.abb.lateness).

Preallocated ring buffers: logging a message allocates nothing (the loop runs at 250 Hz for
hours).
"""

from __future__ import annotations

import numpy as np

__all__ = ["COLUMNS", "SEND_COLUMNS", "CycleLog", "SendLog"]

#: One row per message taken in: times [s] (perf_counter unless "wall"), run delay [s].
COLUMNS = ("intake", "intake_wall", "stamp", "reply", "seqno", "woke", "run_delay")
#: One row per tick of the sender: due, woke, each arm's send [s, perf_counter], each arm's
#: seqno (nan: nothing sent), run delay of the sender's thread over its wait [s].
SEND_COLUMNS = ("due", "woke", "sent_left", "sent_right", "seq_left", "seq_right", "run_delay")


class _Ring:
    """The last ``capacity`` rows of ``width`` floats, preallocated (nan where not set)."""

    def __init__(self, width: int, capacity: int):
        self._rows = np.full((capacity, width), np.nan)
        self._n = 0

    def _next(self) -> int:
        i = self._n % len(self._rows)
        self._rows[i] = np.nan
        self._n += 1
        return i

    def __len__(self) -> int:
        return min(self._n, len(self._rows))

    def rows(self) -> np.ndarray:
        """A copy of the rows kept, oldest first."""
        cap = len(self._rows)
        if self._n <= cap:
            return self._rows[: self._n].copy()
        i = self._n % cap
        return np.concatenate([self._rows[i:], self._rows[:i]])


class CycleLog(_Ring):
    """The last ``capacity`` messages of one arm (65536: 4.4 min at 250 Hz); :data:`COLUMNS`."""

    def __init__(self, cycle_s: float, capacity: int = 1 << 16):
        super().__init__(len(COLUMNS), capacity)
        self.cycle_s = cycle_s

    def intake(
        self,
        perf: float,
        wall: float,
        stamp: float | None,
        seqno: int | None = None,
        woke: float | None = None,
        run_delay: float | None = None,
    ) -> int:
        """Log a message taken in; returns its row (for :meth:`replied`)."""
        i = self._next()
        row = self._rows[i]
        row[0], row[1] = perf, wall
        if stamp is not None:
            row[2] = stamp
        if seqno is not None:
            row[4] = seqno
        if woke is not None:
            row[5] = woke
        if run_delay is not None:
            row[6] = run_delay
        return i

    def replied(self, row: int, perf: float) -> None:
        """The reply to the message of ``row`` left at ``perf``."""
        self._rows[row, 3] = perf

    def _ordered(self) -> np.ndarray:
        return self.rows()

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


class SendLog(_Ring):
    """The sender's side, one row per tick (:data:`SEND_COLUMNS`): the stub's own timing."""

    def __init__(self, capacity: int = 1 << 16):
        super().__init__(len(SEND_COLUMNS), capacity)
        self._row: np.ndarray | None = None

    def tick(self, due: float, woke: float, run_delay: float) -> None:
        """A tick due at ``due`` began at ``woke``; the thread waited ``run_delay`` runnable."""
        self._row = self._rows[self._next()]
        self._row[0], self._row[1], self._row[6] = due, woke, run_delay

    def sent(self, arm_index: int, perf: float, seqno: int) -> None:
        """Arm ``arm_index`` (0 left, 1 right) sent message ``seqno`` at ``perf`` this tick."""
        if self._row is not None:
            self._row[2 + arm_index], self._row[4 + arm_index] = perf, seqno
