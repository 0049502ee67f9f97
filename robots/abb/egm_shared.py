"""What the two sides of the EGM process share: the memory layout and its lock-free access.

One block of float64 in ``multiprocessing.shared_memory``: the setpoints the main process writes
(``[seq, written_at, t0, closed_l, closed_r, q_l (HORIZON*6), q_r (HORIZON*6)]``), then per arm
the feedback the EGM process writes (``[seq, q (6), planned (6), opening, received_at, count]``).
Each part is seqlocked (``seq`` odd while written); a reader never waits for the writer.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "FB_SIZE",
    "FEED_S",
    "HORIZON",
    "PLAN_AHEAD_S",
    "SAMPLE_S",
    "SP_SIZE",
    "STALE_S",
    "read_block",
    "views",
    "write_block",
]

HORIZON = 64  # setpoint samples ahead in the buffer (512 ms at SAMPLE_S)
SAMPLE_S = 0.008  # [s] between samples; the EGM process interpolates (error < 0.1 mrad)
FEED_S = 0.008  # [s] how often the main process refreshes the buffer
STALE_S = 0.4  # [s] a buffer this old means the main process is gone or stalled
#: [s] the plan's clock runs this far ahead of what the EGM process plays: a motion planned to
#: start "now" is due that much later, so it reaches the EGM process in time even when the
#: feeder is held up (a late buffer would make the stream jump: the driver refuses that).
PLAN_AHEAD_S = 0.1
SP_SIZE = 5 + 2 * HORIZON * 6
FB_SIZE = 16


def views(buf: memoryview) -> tuple[np.ndarray, np.ndarray]:
    arr = np.ndarray((SP_SIZE + 2 * FB_SIZE,), dtype=np.float64, buffer=buf)
    return arr[:SP_SIZE], arr[SP_SIZE:].reshape(2, FB_SIZE)


def read_block(block: np.ndarray, last: np.ndarray | None) -> np.ndarray | None:
    """A consistent copy of a seqlocked block, or ``last`` while the writer is inside.

    Never waits: the writer may be a normal-priority thread preempted mid-write, and the EGM
    loop (SCHED_FIFO) must not spin on it; the previous copy is at most one feed older.
    """
    seq = block[0]
    copy = block.copy()
    if seq == block[0] and int(seq) % 2 == 0:
        return copy
    return last


def write_block(block: np.ndarray, values: np.ndarray) -> None:
    block[0] += 1
    block[1:] = values
    block[0] += 1
