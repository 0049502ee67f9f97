"""Test-double skills, registered on import: ``scripted`` (status script), ``fake_move`` and
``fake_misbehave`` (blocks the tick, raises on halt).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Literal

import py_trees

from tracer_bt.skill import Skill, register_skill

__all__ = ["Misbehave", "MoveJoints", "ScriptedSkill"]

Status = py_trees.common.Status


@register_skill("scripted")
class ScriptedSkill(Skill["ScriptedSkill.Params"]):
    """Stay RUNNING for ``ticks`` ticks, then succeed or fail with ``reason``.

    Counts its life cycle in ``starts``, ``polls`` and ``stops`` so tests can check that a halt
    reached it.
    """

    providers = ()

    @dataclass
    class Params:
        """The script.

        Attributes:
            ticks: ticks from start to the outcome (1: done on the first tick).
            outcome: how it ends.
            reason: the failure reason it reports when ``outcome`` is ``failure``.
        """

        ticks: int = 1
        outcome: Literal["success", "failure"] = "success"
        reason: str = "scripted failure"

    def __init__(self, name: str, params: Any = None):
        super().__init__(name, params)
        self.starts = self.polls = self.stops = 0
        self._left = 0

    def start(self) -> None:
        self.starts += 1
        self._left = self.params.ticks

    def poll(self) -> Status:
        self.polls += 1
        self._left -= 1
        if self._left > 0:
            self.feedback_message = f"{self._left} tick(s) left"
            return Status.RUNNING
        if self.params.outcome == "failure":
            return self.fail(self.params.reason)
        self.context.record("scripted_done", node=self.name, ticks=self.params.ticks)
        return Status.SUCCESS

    def halt(self) -> None:
        self.stops += 1
        self.context.record("scripted_halted", node=self.name)


@register_skill("fake_move")
class MoveJoints(Skill["MoveJoints.Params"]):
    """Move one arm's joints to ``q`` [rad] with the run's robot; cancel the motion on halt."""

    providers = ()

    @dataclass
    class Params:
        """The motion.

        Attributes:
            arm: which arm moves.
            q: the six joint targets [rad].
        """

        arm: Literal["left", "right"] = "left"
        q: list[float] = field(default_factory=lambda: [0.6, 0.0, 0.0, 0.0, 0.0, 0.0])

    handle: Any = None

    def start(self) -> None:
        if self.context.robot is None:
            self.fail("no robot in this run (start it with a backend)")
            return
        self.handle = self.context.robot.move_joints({self.params.arm: self.params.q})

    def poll(self) -> Status:
        if self.handle.error:  # the handle's failure keeps its kind (a handle without one: none)
            return self.fail(getattr(self.handle, "failure", None) or self.handle.error)
        if self.handle.done:
            return Status.SUCCESS
        self.feedback_message = f"{self.handle.progress:.0%}"
        return Status.RUNNING

    def halt(self) -> None:
        if self.handle is not None:
            self.handle.cancel()
            self.context.record("motion_cancelled", node=self.name, progress=self.handle.progress)


@register_skill("fake_misbehave")
class Misbehave(Skill["Misbehave.Params"]):
    """A leaf that breaks the rules, to test the stop path: ``start()`` blocks the tick for
    ``block_start_s`` and ``halt()`` raises when ``raise_on_halt``; otherwise it runs forever.
    """

    providers = ()

    @dataclass
    class Params:
        """How it misbehaves.

        Attributes:
            block_start_s: how long ``start()`` sleeps on the tick [s].
            raise_on_halt: ``halt()`` raises RuntimeError.
        """

        block_start_s: float = 0.0
        raise_on_halt: bool = False

    def __init__(self, name: str, params: Misbehave.Params | None = None):
        super().__init__(name, params)
        self.halts = 0  # how many times halt() was called

    def start(self) -> None:
        if self.params.block_start_s > 0:
            time.sleep(self.params.block_start_s)

    def poll(self) -> Status:
        return Status.RUNNING

    def halt(self) -> None:
        self.halts += 1
        if self.params.raise_on_halt:
            raise RuntimeError(f"{self.name} cannot halt")
