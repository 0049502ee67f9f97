"""Why a command or a skill failed, as a kind a program branches on and a message a person reads.

A motion handle, a refused plan, a collision check and a grasp check all end the same way: a
:class:`Failure` with a :class:`FailureKind` and a message. Skills decide what to do next from
the kind (a lost grasp is retried, a two-arm motion refused for clearance is redone one arm at a
time) and never from the text, which stays free to change. The kind reaches the journal beside
the message (``skill_failure`` and the recovery events carry ``kind``).

Pure data in the core: backends (``tracer_bt.robots``), skills and the runner all import it.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

__all__ = ["TABLE_PART", "Failure", "FailureKind"]

#: The name of the table top among a collision failure's ``parts`` (the other part is a body).
TABLE_PART = "table"


class FailureKind(StrEnum):
    """What kind of failure ended a command, a check or a skill.

    The value is the word written to the journal (``"grasp_lost"``); the enum is a ``str``, so a
    journal read back compares equal to it.
    """

    #: No joints put the TCP at the pose (too far, or no solution with that orientation).
    UNREACHABLE = "unreachable"
    #: A joint limit: a pose reachable only outside the joint ranges, a blend that would pass
    #: one, a speed or acceleration limit.
    LIMIT = "limit"
    #: The pose is at a kinematic singularity.
    SINGULAR = "singular"
    #: The planned motion would make the arms touch each other or the table (``parts`` names
    #: the two bodies; ``TABLE_PART`` for the table top).
    COLLISION = "collision"
    #: The command was refused before it was planned (no arms named, arms moving for a line).
    REFUSED = "refused"
    #: A gripper that held the cloth holds nothing any more (slipped, pulled free).
    GRASP_LOST = "grasp_lost"
    #: A gripper closed on nothing.
    GRASP_MISSED = "grasp_missed"
    #: The robot is in fault (lost feedback, an unstable simulation, a driver fault).
    FAULT = "fault"
    #: A command or a wait took longer than allowed.
    TIMEOUT = "timeout"
    #: The command was cancelled (a halt, a stop).
    CANCELLED = "cancelled"
    #: A newer command for the same arms or gripper replaced it.
    SUPERSEDED = "superseded"
    #: Perception found nothing to act on (no region above the threshold, no depth there).
    NO_TARGET = "no_target"
    #: The run context lacks what the skill needs (no robot, no perception provider).
    UNAVAILABLE = "unavailable"
    #: An unexpected exception (a bug): the message names its type.
    ERROR = "error"


@dataclass(frozen=True)
class Failure:
    """One failure: its ``kind``, the ``message`` for people, and the ``parts`` involved.

    Attributes:
        kind: what to branch on.
        message: what happened, in words (journal, terminal, status tree).
        parts: the bodies or arms concerned, e.g. ``("left_link_5", "right_gripper")`` for a
            collision, ``("left",)`` for a lost grasp; empty when none apply.
    """

    kind: FailureKind
    message: str
    parts: tuple[str, ...] = ()

    def __str__(self) -> str:
        return self.message

    def prefixed(self, where: str) -> Failure:
        """The same failure with ``where: `` before the message (a step or an attempt)."""
        return Failure(self.kind, f"{where}: {self.message}", self.parts)

    def to_dict(self) -> dict[str, object]:
        """JSON-friendly form for the journal."""
        out: dict[str, object] = {"kind": self.kind.value, "reason": self.message}
        if self.parts:
            out["parts"] = list(self.parts)
        return out
