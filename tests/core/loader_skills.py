"""Tiny skills the loader tests register (names start with ``t_`` to stay out of the way)."""

import enum
from dataclasses import dataclass
from typing import Literal

import py_trees

from tracer_bt.skill import Skill, register_skill, registered_skills


class Side(enum.Enum):
    LEFT = "left"
    RIGHT = "right"


@register_skill("t_wave")
class Wave(Skill):
    """Succeeds after ``times`` ticks."""

    @dataclass
    class Params:
        arm: Literal["left", "right"] = "left"
        times: int = 2

    def start(self):
        self.ticks = 0

    def poll(self):
        self.ticks += 1
        return (
            py_trees.common.Status.SUCCESS
            if self.ticks >= self.params.times
            else py_trees.common.Status.RUNNING
        )


@register_skill("t_grasp")
class Grasp(Skill):
    """Takes every kind of annotation the loader checks."""

    @dataclass
    class Params:
        affordance: str
        speed: float = 0.1
        side: Side = Side.LEFT
        point: tuple[float, float] | None = None
        lift: bool = True
        names: list[str] | None = None


SKILLS = {name: cls for name, cls in registered_skills().items() if name.startswith("t_")}
