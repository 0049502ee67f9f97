"""Is an EGM link healthy? Loss, clamping, following error and the controller's own state.

A link can look alive (feedback arrives every cycle) and still not do what it is told: packets
lost both ways make the controller hold stale commands and then clamp the jump to the next one,
an arm blocked by an obstacle stops following, a controller whose motors went off (an
emergency stop) keeps reporting. :class:`LinkHealth` watches one arm's feedback against what
was sent and turns each of these into a warning or a fault, with its reason and counts.

Thresholds (per arm; why these values):

- **Loss** of feedback, from gaps in the controller's sequence numbers over the last
  :data:`LOSS_WINDOW` messages (0.4 s at 250 Hz): a warning at :data:`LOSS_WARN` (5 %), a fault at
  :data:`LOSS_FAULT` (25 %). The stub's 10 % loss moves the arms within 0.05 deg and clamps at
  most one command per motion; at 30 % it clamps 8 and at 50 % 41 (measured), so 25 % is where
  the controller stops following the plan. Over 100 messages the measured loss of a 10 % link
  has a standard deviation of 3 points: 25 % is 5 of them away, no false fault; a 40 % link is
  caught within 0.4 s, before most motions end.
- **Clamping** reported by the controller (the stub's cumulative count in RAPID ``dnum[1]``):
  a warning at the first, a fault at :data:`CLAMP_FAULT` (25, a tenth of the cycles) within one
  loss window. A few clamps are normal on a loaded host (a late cycle brings a bigger step: 5
  in 1 s were seen with 8 test processes on 2 cores); a link that clamps every tenth command
  does not move the arm along the plan.
- **Following error**: the measured joints must lie within :data:`FOLLOW_BOUND_RAD` (3 deg) of
  some setpoint sent in the last :data:`FOLLOW_WINDOW_S` (100 ms, which covers the transport
  delay, the controller's lag and 40 ms of feedback latency); :data:`FOLLOW_PACKETS` (10, 40 ms)
  messages in a row beyond it is a fault. A healthy stub link follows within 1.1 deg.
- **Controller state**: motors off, motion control (MCI) in error or stopped, the RAPID program
  stopped, or its collision detection triggered: a fault at the first message saying so.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
from tracer_bt.robots.abb.channel import EgmFeedback

__all__ = [
    "CLAMP_FAULT",
    "FOLLOW_BOUND_RAD",
    "FOLLOW_PACKETS",
    "FOLLOW_WINDOW_S",
    "LOSS_FAULT",
    "LOSS_WARN",
    "LOSS_WINDOW",
    "LinkHealth",
]

LOSS_WINDOW = 100
LOSS_WARN = 0.05
LOSS_FAULT = 0.25
CLAMP_FAULT = 25
FOLLOW_BOUND_RAD = math.radians(3.0)
FOLLOW_WINDOW_S = 0.1
FOLLOW_PACKETS = 10


class LinkHealth:
    """Warnings and faults of one arm's link (call from the EGM loop only).

    Args:
        arm: the arm's name (in messages).
        follow_bound: following-error bound [rad] (None: not checked).
    """

    def __init__(self, arm: str, follow_bound: float | None = FOLLOW_BOUND_RAD):
        self.arm = arm
        self.follow_bound = follow_bound
        self.received = 0
        self.lost = 0  # by sequence gaps, whole run
        self.clamps = 0  # reported by the controller, whole run
        self.worst_follow = 0.0  # [rad]
        self._seqs: deque[int] = deque(maxlen=LOSS_WINDOW)
        self._last_seq: int | None = None
        self._clamp_times: deque[float] = deque()
        self._clamp_base: float | None = None
        self._sent: deque[tuple[float, np.ndarray]] = deque()
        self._beyond = 0
        self._warned: set[str] = set()
        self.warnings: list[str] = []  # new warnings, taken by the driver

    # ------------------------------------------------------------------ inputs
    def on_sent(self, t: float, q: np.ndarray) -> None:
        """A setpoint [rad] left for the controller at driver time ``t`` [s]."""
        self._sent.append((t, q))
        while len(self._sent) > 1 and self._sent[1][0] < t - FOLLOW_WINDOW_S:
            self._sent.popleft()

    def on_feedback(self, fb: EgmFeedback, q: np.ndarray, t: float) -> str | None:
        """Account one message (measured joints ``q`` [rad]); returns a fault reason or None."""
        self.received += 1
        return (
            self._state(fb)
            or self._loss(fb.seqno)
            or self._clamping(fb.rapid, t)
            or self._following(q, t)
        )

    # ------------------------------------------------------------------ checks
    def _state(self, fb: EgmFeedback) -> str | None:
        if fb.motors_on is False:
            return f"{self.arm} controller reports motors off (emergency stop or guard open?)"
        if fb.mci_state in ("MCI_ERROR", "MCI_STOPPED"):
            return f"{self.arm} controller's motion control is {fb.mci_state[4:].lower()}"
        if fb.rapid_running is False:
            return f"{self.arm} controller's RAPID program stopped"
        if fb.collision:
            return f"{self.arm} controller's collision detection triggered"
        return None

    def _loss(self, seq: int) -> str | None:
        if self._last_seq is not None and seq <= self._last_seq:
            self._seqs.clear()  # the controller restarted its counter
        elif self._last_seq is not None:
            self.lost += seq - self._last_seq - 1
        self._last_seq = seq
        self._seqs.append(seq)
        span = self._seqs[-1] - self._seqs[0] + 1
        if span < LOSS_WINDOW:
            return None
        loss = 1.0 - len(self._seqs) / span
        counts = f"{span - len(self._seqs)} of the last {span} messages"
        if loss >= LOSS_FAULT:
            return (
                f"EGM link of {self.arm} loses {loss:.0%} of its feedback ({counts}; "
                f"fault at {LOSS_FAULT:.0%})"
            )
        if loss >= LOSS_WARN:
            self._warn(
                "loss", f"EGM link of {self.arm} loses {loss:.0%} of its feedback ({counts})"
            )
        return None

    def _clamping(self, rapid: tuple[float, ...], t: float) -> str | None:
        if len(rapid) < 2:
            return None
        total = rapid[1]
        if self._clamp_base is None or total < self._clamp_base:
            self._clamp_base = total
            return None
        new = int(total - self._clamp_base)
        self._clamp_base = total
        if new <= 0:
            return None
        self.clamps += new
        self._clamp_times.extend([t] * new)
        window = 1.0  # [s] clamps are counted over 1 s
        while self._clamp_times and self._clamp_times[0] < t - window:
            self._clamp_times.popleft()
        if len(self._clamp_times) >= CLAMP_FAULT:
            return (
                f"{self.arm} controller clamped {len(self._clamp_times)} commands in "
                f"{window:g} s ({self.clamps} in all; fault at {CLAMP_FAULT})"
            )
        self._warn("clamp", f"{self.arm} controller clamped a command ({self.clamps} so far)")
        return None

    def _following(self, q: np.ndarray, t: float) -> str | None:
        if self.follow_bound is None or not self._sent:
            return None
        recent = [s for when, s in self._sent if when >= t - FOLLOW_WINDOW_S] or [self._sent[-1][1]]
        errors = np.abs(np.asarray(recent) - q)  # (n, 6)
        best = errors[int(np.argmin(errors.max(axis=1)))]
        error = float(best.max())
        self.worst_follow = max(self.worst_follow, error)
        if error <= self.follow_bound:
            self._beyond = 0
            return None
        self._beyond += 1
        if self._beyond < FOLLOW_PACKETS:
            return None
        j = int(np.argmax(best))
        return (
            f"{self.arm} arm does not follow its commands: joint {j + 1} is "
            f"{math.degrees(error):.1f} deg off (bound {math.degrees(self.follow_bound):g} deg, "
            f"{FOLLOW_PACKETS} messages in a row)"
        )

    def _warn(self, key: str, message: str) -> None:
        if key not in self._warned:
            self._warned.add(key)
            self.warnings.append(message)

    def stats(self) -> dict[str, float]:
        """Counts for ``describe`` and the journal."""
        return {
            "received": self.received,
            "lost": self.lost,
            "clamps": self.clamps,
            "worst_follow_deg": round(math.degrees(self.worst_follow), 3),
        }
