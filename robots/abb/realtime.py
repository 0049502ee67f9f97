"""What a 250 Hz loop asks of the OS: real-time priority, a CPU, locked memory, exact waits.

Shared by the EGM driver (in its own process or on a thread), the controller stub and the
benchmarks. Each call returns a short note of what it got ("SCHED_FIFO 10", ", CPU 1", ...),
never raises for a refusal: without the rights a loop still runs, only with more jitter, and
the note tells the user why.
"""

from __future__ import annotations

import ctypes
import os
import resource
import sys
import time
from typing import BinaryIO

__all__ = ["RunDelay", "lock_memory", "pace_until", "pin_cpu", "try_realtime"]

_MCL_CURRENT, _MCL_FUTURE = 1, 2


def pace_until(deadline: float, spin_s: float = 0.0) -> None:
    """Sleep until ``deadline`` (time.perf_counter), the last ``spin_s`` of it spinning.

    On an idle machine ``time.sleep`` wakes within ~0.1 ms; on a loaded one the scheduler
    decides (measured here: p99 2.4 ms at load 5 on 2 cores), which ``rt_priority`` fixes.
    Spinning absorbs a wake-up up to ``spin_s`` late.
    """
    left = deadline - spin_s - time.perf_counter()
    if left > 0:
        time.sleep(left)
    while time.perf_counter() < deadline:
        pass


def pin_cpu(cpu: int | None) -> str:
    """Run the calling thread on ``cpu`` only (None: leave it); returns what happened."""
    if cpu is None:
        return ""
    try:
        os.sched_setaffinity(0, {int(cpu)})
    except (AttributeError, OSError, ValueError) as e:
        return f", CPU {cpu} refused ({e})"
    return f", CPU {cpu}"


def try_realtime(priority: int | None) -> str:
    """Give the calling thread SCHED_FIFO ``priority`` (Linux); returns what happened."""
    if not priority:
        return "normal scheduling"
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(int(priority)))
    except (AttributeError, OSError) as e:
        return f"SCHED_FIFO {priority} refused ({e}); normal scheduling"
    # A thread waiting for the GIL gets it within the switch interval (default 5 ms, and the
    # EGM thread re-acquires it after every socket call): 0.5 ms bounds what planning on the
    # tick thread can cost the cycle. Process-wide, so only on request.
    sys.setswitchinterval(5e-4)
    return f"SCHED_FIFO {priority}"


def lock_memory() -> str:
    """Lock the process's pages in RAM, now and later (``mlockall``); returns what happened.

    For a process that runs a real-time loop and nothing else (the EGM process, the stub CLI):
    no page of it is ever swapped out or lazily faulted in while a message waits. Refused
    without the rights (``RLIMIT_MEMLOCK``) or off Linux: the note says so, nothing else changes.
    """
    # Pages mapped later are locked too only where no limit can make that mapping fail (root,
    # or no RLIMIT_MEMLOCK): a MemoryError in the loop would be worse than a page fault.
    unlimited = os.geteuid() == 0 or resource.getrlimit(resource.RLIMIT_MEMLOCK)[0] < 0
    flags = _MCL_CURRENT | (_MCL_FUTURE if unlimited else 0)
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.mlockall(flags) != 0:
            return f", mlockall refused ({os.strerror(ctypes.get_errno())})"
    except (AttributeError, OSError) as e:
        return f", mlockall refused ({e})"
    return ", memory locked" if unlimited else ", memory locked (pages mapped so far)"


class RunDelay:
    """How long the calling thread waited runnable but not running, step by step (Linux).

    Made on the thread it measures (``/proc/thread-self/schedstat``). A late wake-up with no
    such wait was not held up by this kernel: its timer or its wake-up came late, which on a
    virtual machine means the host did not run the vCPU. Off Linux every step is 0.
    """

    def __init__(self) -> None:
        try:
            self._file: BinaryIO | None = open("/proc/thread-self/schedstat", "rb", buffering=0)  # noqa: SIM115
        except OSError:
            self._file = None
        self._last = self._read()

    def _read(self) -> int:
        if self._file is None:
            return 0
        self._file.seek(0)
        return int(self._file.read().split()[1])

    def step(self) -> float:
        """Seconds waited runnable since the previous step (or since made)."""
        now = self._read()
        waited, self._last = now - self._last, now
        return waited * 1e-9

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
