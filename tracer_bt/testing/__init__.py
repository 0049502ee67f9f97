"""Deterministic test doubles shipped with the library (as py_trees ships ``StatusQueue``).

They let a tree, the runner, the journal and the CLI run without a simulator, a network or a
model, and still do real work: :class:`FakeRobot` integrates joint motion at a speed limit and
brakes on ``stop()``; :class:`ScriptedVLM` answers from a script and records every query;
:class:`ScriptedSkill` runs for a set number of ticks and then succeeds or fails with a reason;
:class:`MoveJoints` drives the robot and cancels the motion when interrupted.

``--backend fake`` (``open_fake``) gives the CLI a session made of these parts.
"""

from tracer_bt.testing.robot import FakeMotion, FakeRobot
from tracer_bt.testing.session import FakeSession, FakeWorld, open_fake, write_png
from tracer_bt.testing.skills import Misbehave, MoveJoints, ScriptedSkill
from tracer_bt.testing.vlm import ScriptedVLM

__all__ = [
    "FakeMotion",
    "FakeRobot",
    "FakeSession",
    "FakeWorld",
    "Misbehave",
    "MoveJoints",
    "ScriptedSkill",
    "ScriptedVLM",
    "open_fake",
    "write_png",
]
