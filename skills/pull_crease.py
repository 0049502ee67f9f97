"""``pull_crease``: draw a fold's crease outwards, low, so the folded bundle lies out flat.

Why: a half folded over by two grippers does not lie as a sharp fold. Its crease stands as a
loop a few cm tall (the sheet's bending stiffness), and the carry drags the layer below along
towards the hem, so the bundle's outline falls about a cm short of the fold's goal all round
(the hoodie's final fold: IoU 0.72-0.80 against a bound of 0.8, docs/skills.md). A robot
cannot press the crease flat here: the gripper's only surface that reaches the table top-down
is its finger tips (2 x 2.4 cm closed: a dab leaves the loop as it was), and its palm cannot be
laid flat (the wrist would go below the table). What it can do is what a person does: take the
fold's edge low, where both layers meet, and draw it a little outwards. That draws the loop's
slack out and the layer below back, against the layers' friction.

The skill looks at the cloth in depth (:func:`~tracer_bt.skills.flatness.cloth_view`), takes
the fold's carry from the plan the last ``pick_place`` left on the blackboard
(``/skills/last_plan``: its pick and place points), finds the crease as the cloth's edge behind
that carry (:func:`~tracer_bt.skills.crease.crease_grasps`), closes each gripper ``grasp_z``
above the table there (the simulator's gripper takes the three nearest cloth points within
3 cm: the crease's, of both layers), pulls ``distance`` outwards at ``lift_z``, lowers, lets go
and goes home. Like ``flatten`` it needs no affordance model. Journal: a ``pull_crease_plan``
(the grasps, the direction, the overlay), then ``motion_step`` per step.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
import py_trees
from tracer_bt.skills.crease import crease_grasps
from tracer_bt.skills.flatness import cloth_view
from tracer_bt.skills.motions import AllHandles, Step, Wait, holding_check
from tracer_bt.skills.pipeline import PipelineParams, PipelineSkill, home_joints
from tracer_bt.skills.targets import tcp_pose_above

from tracer_bt.errors import SkillError
from tracer_bt.failures import FailureKind
from tracer_bt.geometry import Pose
from tracer_bt.protocols import CameraFrame, MotionHandle
from tracer_bt.skill import register_skill

__all__ = ["PullCrease", "crease_carry", "last_carry"]

#: Where ``pick_place`` leaves its last plan (pixels, world points, regions).
LAST_PLAN = "/skills/last_plan"


def last_carry() -> np.ndarray | str:
    """The last ``pick_place``'s carry in the table plane (2,) [m]: the mean of its arms' place
    minus pick, less its part along the line between two picks (the edge carried, which a fold
    moves straight across: :func:`~tracer_bt.skills.motions.edge_places`); or why there is none
    (no fold made before, a plan that failed).
    """
    try:
        plan = py_trees.blackboard.Blackboard.get(LAST_PLAN)
    except KeyError:
        plan = None
    picks = (plan or {}).get("pick_world") or {}
    places = (plan or {}).get("place_world") or {}
    moves = [np.subtract(places[a], picks[a])[:2] for a in picks if a in places]
    if not moves:
        return f"no fold's carry to draw the crease against ({LAST_PLAN} holds no pick and place)"
    carry = np.mean(moves, axis=0)
    if len(moves) == 2:
        (a, pa), (b, pb) = list(picks.items())[:2]
        edge = np.subtract(pb, pa)[:2]
        if float(np.linalg.norm(edge)) > 0:
            edge = edge / np.linalg.norm(edge)
            carry = carry - float(carry @ edge) * edge
    if float(np.linalg.norm(carry)) < 0.02:
        return f"the last fold's carry is {float(np.linalg.norm(carry)):.3f} m: no crease side"
    return carry


def crease_carry(remembered: np.ndarray | None) -> tuple[np.ndarray | str, str]:
    """The carry to draw the crease against, and where it comes from.

    The last ``pick_place``'s (:func:`last_carry`) when it made a fold; else ``remembered``, the
    carry of the fold this node drew out before. A re-do of a fold that was judged short grips
    the bundle's top again and often only shifts it along the fold's edge (a carry of 2-13 mm
    across it): the crease is still the one the first fold made, on the same side. Without
    either, why there is none.
    """
    carry = last_carry()
    if isinstance(carry, str) and remembered is not None:
        return remembered, f"an earlier fold's ({carry})"
    return carry, "the last fold's"


@register_skill("pull_crease")
class PullCrease(PipelineSkill["PullCrease.Params"]):
    """Grasp a fold's crease low with one or both arms and draw it outwards a little."""

    #: The carry of the fold this node last drew out (per node, so per run): see crease_carry.
    _fold_carry: np.ndarray | None = None

    @dataclass
    class Params(PipelineParams):
        """Where the crease is, where it is grasped and how far it is drawn [m, world frame].

        Attributes:
            arm: ``both`` (two grasps ``spacing`` either side of the crease's middle), ``left``
                or ``right`` (one, at the middle).
            spacing: each arm's grasp this far from the crease's middle, along it; two palms
                side by side touch under ~13 cm apart.
            band: half width of the strip across the crease in which each grasp is sought.
            distance: how far each grasp is drawn outwards.
            grasp_z: TCP height above the table where the gripper closes: at the crease's
                foot, where both layers meet (fixture: from the crease's top the pull drew the
                upper layer only, IoU +0.011 against +0.026 from 0).
            lift_z: TCP height above the table while drawing.
            place_height: TCP height above the table when the gripper opens.
            max_z: depth points higher than this above the table are not cloth (a folded
                bundle stands up to ~6 cm).
            cloth_z: depth points higher than this above the table are cloth.
            threshold, approach_height, settle_s: as every pipeline skill
                (:class:`~tracer_bt.skills.pipeline.PipelineParams`; no heatmap is thresholded).
        """

        arm: Literal["left", "right", "both"] = "both"
        spacing: float = 0.10
        band: float = 0.015
        distance: float = 0.02
        grasp_z: float = 0.004
        lift_z: float = 0.02
        place_height: float = 0.01
        max_z: float = 0.08
        cloth_z: float = 0.003

        def __post_init__(self) -> None:
            if self.distance <= 0 or self.spacing < 0 or self.band <= 0:
                raise SkillError(
                    "pull_crease needs distance > 0, spacing >= 0 and band > 0, got "
                    f"{self.distance}, {self.spacing}, {self.band}"
                )
            if not 0 < self.grasp_z <= self.lift_z:
                raise SkillError(
                    f"pull_crease needs 0 < grasp_z <= lift_z, got {self.grasp_z}, {self.lift_z}"
                )

    providers = ()  # depth only: no affordance model, no VLM
    plan_event = "pull_crease_plan"

    def affordances(self) -> tuple[str, ...]:
        return ()

    def plan(self, frame: CameraFrame, heats: dict[str, np.ndarray]) -> None:
        """The crease's grasps from depth and the last fold's carry, journalled; the motions."""
        p = self.params
        record: dict[str, object] = {"node": self.name, "attempt": self.attempt}
        carry, record["carry_from"] = crease_carry(self._fold_carry)
        if not isinstance(carry, str):
            self._fold_carry = carry
            record["carry"] = [round(float(c), 4) for c in carry]
        view = cloth_view(frame, cloth_z=p.cloth_z, max_z=p.max_z)
        arms = ("left", "right") if p.arm == "both" else (p.arm,)
        found = (
            carry
            if isinstance(carry, str)
            else crease_grasps(
                view.points, view.cloth, -carry, arms, spacing=p.spacing, band=p.band
            )
        )
        if isinstance(found, str):
            self.record_plan({**record, "reason": found})
            self.fail(found, FailureKind.NO_TARGET)
            return
        record.update(found.to_dict())
        outward = np.array([*found.outward, 0.0])
        pulls = {a: g + p.distance * outward for a, g in found.grasps.items()}
        self._overlay(record, frame, view.raised, view.cloth, found.pixels, pulls)
        self.record_plan(record)
        self.move(self._steps(found.grasps, pulls))

    def _overlay(self, record, frame, raised, cloth, pixels, pulls) -> None:
        from tracer_bt.robots.camera import project

        ends = {}
        for arm, point in pulls.items():
            u, v = project(point, frame.intrinsics, frame.camera_in_world)[0]
            ends[arm] = (int(u), int(v))
        self.save_overlay(
            record,
            frame.rgb,
            raised.astype(np.float32),
            cloth.astype(np.float32),
            pixels,
            ends,
            titles=("raised cloth: the crease's grasps", "cloth: the crease drawn out"),
        )

    def _steps(self, grasps: dict[str, np.ndarray], pulls: dict[str, np.ndarray]) -> list[Step]:
        """Approach, descend to ``grasp_z``, close, rise to ``lift_z``, draw out, lower, open."""
        p = self.params
        robot = self.context.robot
        arms = tuple(grasps)

        def at(points: dict[str, np.ndarray], z: float) -> dict[str, Pose]:
            return {a: tcp_pose_above(points[a] * [1, 1, 0], z) for a in arms}

        poses = {
            "approach": at(grasps, p.approach_height),
            "grasp": at(grasps, p.grasp_z),
            "lift": at(grasps, p.lift_z),
            "pull": at(pulls, p.lift_z),
            "release": at(pulls, p.place_height),
            "retreat": at(pulls, p.approach_height),
        }
        home = home_joints(self.context)
        check = holding_check(robot, arms, "drawing the crease out")

        def line(key: str) -> Callable[[], MotionHandle]:
            return lambda: robot.move_poses(poses[key], linear=True)

        def grippers(close: bool) -> Callable[[], AllHandles]:
            return lambda: AllHandles([robot.set_gripper(a, close) for a in arms])

        return [
            Step("approach", lambda: robot.move_poses(poses["approach"])),
            Step("descend", line("grasp")),
            Step("close", grippers(True)),
            Step("lift", line("lift"), check),
            Step("pull", line("pull"), check),
            Step("lower", line("release")),
            Step("open", grippers(False)),
            Step("retreat", line("retreat")),
            Step("home", lambda: robot.move_joints({a: home[a] for a in arms})),
            Step("settle", lambda: Wait(robot, p.settle_s)),
        ]
