"""``wave_arm``: swing one arm's first joint out and back ``times`` times.

Importing this module registers the skill; the package's entry point names the module, so
tracer-bt imports it when it looks for skills.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import py_trees

from tracer_bt import Skill, register_skill
from tracer_bt.protocols import MotionHandle, Robot

__all__ = ["WaveArm"]

Status = py_trees.common.Status


@register_skill("wave_arm")
class WaveArm(Skill["WaveArm.Params"]):
    """Swing one arm's first joint by ``amplitude`` [rad] and back, ``times`` times."""

    @dataclass
    class Params:
        """Which arm, how often, how far (``tracer-bt skills wave_arm`` shows these lines).

        Attributes:
            arm: the arm that waves.
            times: out-and-back swings.
            amplitude: swing of the first joint from where it started [rad].
        """

        arm: Literal["left", "right"] = "left"
        times: int = 2
        amplitude: float = 0.3

    # Skill["WaveArm.Params"] above types self.params: self.params.arm is "left" | "right".
    handle: MotionHandle | None = None

    def start(self) -> None:
        robot = self.context.robot
        if robot is None:
            self.fail("wave_arm needs a robot (run with a backend)")
            return
        self._robot: Robot = robot
        self._home = list(robot.state().arms[self.params.arm].q)
        self._moves_left = 2 * self.params.times
        self._next_move()

    def _next_move(self) -> None:
        outward = self._moves_left % 2 == 0
        target = list(self._home)
        target[0] += self.params.amplitude if outward else 0.0
        self.handle = self._robot.move_joints({self.params.arm: target})
        self._moves_left -= 1

    def poll(self) -> Status:
        assert self.handle is not None  # poll() runs only after start() began a move
        failure = self.handle.failure
        if failure is not None:  # a kind to branch on (tracer_bt.failures) and the message
            return self.fail(failure.prefixed("wave interrupted"))
        if not self.handle.done:
            return Status.RUNNING
        if self._moves_left == 0:
            self.context.record("waved", arm=self.params.arm, times=self.params.times)
            return Status.SUCCESS
        self._next_move()
        self.feedback_message = f"{self._moves_left} swing(s) left"
        return Status.RUNNING

    def halt(self) -> None:
        if self.handle is not None:
            self.handle.cancel()
