"""Single-step primitives of the type layer: grasp one affordance region and move it.

``pull_out`` (a tissue from its box: up), ``pull`` (a curtain along its rod: sideways) and
``hang`` (a mask by its strap: up and held) are one motion pattern with different directions:
perceive the affordance, grasp its region top-down with the arm on its side, move the TCP by a
displacement in the world frame while checking the grasp, then release and go home, or keep
holding (``hang``: the object hangs from the gripper).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
import py_trees
from tracer_bt.skills.grasp_points import left_arm_image_side, pixels_per_arm
from tracer_bt.skills.motions import AllHandles, Step, Wait, holding_check, linear_to
from tracer_bt.skills.pipeline import PipelineParams, PipelineSkill, check_affordance, home_joints
from tracer_bt.skills.planning import choose_arm
from tracer_bt.skills.targets import highest_point, pixel_to_world, tcp_pose_above

from tracer_bt.errors import PerceptionError
from tracer_bt.failures import FailureKind
from tracer_bt.protocols import CameraFrame, MotionHandle
from tracer_bt.skill import register_skill
from tracer_bt.vocabulary import Affordance

__all__ = ["GraspMove", "Hang", "Pull", "PullOut"]

Status = py_trees.common.Status


class GraspMove(PipelineSkill["GraspMove.Params"]):
    """Grasp the ``affordance`` region, move it by ``(dx, dy, dz)`` [m, world], maybe release."""

    @dataclass
    class Params(PipelineParams):
        """What to grasp and where to move it.

        Attributes:
            affordance: the grasp region's affordance.
            arm: ``left``, ``right`` or ``auto`` (the arm on the region's side).
            grasp_at: ``centre`` (the region's execution pixel) or ``top`` (its highest
                point: the top edge of a standing sheet).
            yaw_deg: gripper yaw about world z [deg]; the fingers close along world y at 0 and
                along world x at 90 (across a sheet standing in the y-z plane).
            dx / dy / dz: TCP displacement while holding [m, world frame].
            release: open the gripper at the end (``False``: keep holding).
            threshold, approach_height, grasp_height, settle_s: as every pipeline skill
                (:class:`~tracer_bt.skills.pipeline.PipelineParams`).
        """

        affordance: Affordance = "pick"
        arm: Literal["left", "right", "auto"] = "auto"
        grasp_at: Literal["centre", "top"] = "centre"
        yaw_deg: float = 0.0
        dx: float = 0.0
        dy: float = 0.0
        dz: float = 0.15
        release: bool = True

        def __post_init__(self) -> None:
            check_affordance("affordance", self.affordance)

    plan_event = "grasp_move_plan"

    def affordances(self) -> tuple[str, ...]:
        return (self.params.affordance,)

    def on_step(self, step: str) -> None:
        self.context.record("motion_step", node=self.name, step=step)

    def plan(self, frame: CameraFrame, heats: dict[str, np.ndarray]) -> None:
        """The region's grasp point, the journal record and overlay, then the motions."""
        p = self.params
        heat = heats[p.affordance]
        side = left_arm_image_side(frame.camera_in_world)
        probe = pixels_per_arm(heat, ("left",), left_side=side, threshold=p.threshold)
        record = {"node": self.name, "affordance": p.affordance, "heat_peak": float(heat.max())}
        self.save_overlay(record, frame.rgb, heat, heat, probe.pixels, {}, (p.affordance, ""))
        if not probe.ok:
            self.record_plan({"reason": probe.reason, **record})
            self.fail(probe.reason, FailureKind.NO_TARGET)
            return
        try:
            if p.grasp_at == "top":
                point = highest_point(frame, probe.regions[0].pixels)
            else:
                point = pixel_to_world(frame, probe.pixels["left"])
        except PerceptionError as exc:
            self.fail(str(exc), FailureKind.NO_TARGET)
            return
        arm = choose_arm(point) if p.arm == "auto" else p.arm
        steps, poses = self._steps(arm, point, home_joints(self.context))
        record.update(
            arm=arm,
            pixel=list(probe.pixels["left"]),
            point=[round(float(x), 4) for x in point],
            poses={k: v.to_dict() for k, v in poses.items()},
        )
        self.record_plan(record)
        self.move(steps)

    def _steps(self, arm: str, point: np.ndarray, home: dict) -> tuple[list[Step], dict]:
        """Approach, descend, close, move (grasp checked), then release and home if asked."""
        p = self.params
        robot = self.context.robot
        move = np.array([p.dx, p.dy, p.dz])
        yaw = float(np.radians(p.yaw_deg))
        poses = {
            "approach": tcp_pose_above(point, p.approach_height, 0.004, yaw),
            "grasp": tcp_pose_above(point, p.grasp_height, 0.004, yaw),
            "moved": tcp_pose_above(point + move, p.grasp_height, 0.004, yaw),
            "rise": tcp_pose_above(point + move, p.approach_height, 0.004, yaw),
        }

        held = holding_check(robot, arm, "while moving")

        def line(key: str) -> Callable[[], MotionHandle]:
            return linear_to(robot, arm, poses[key])

        steps = [
            Step("approach", lambda: robot.move_poses({arm: poses["approach"]})),
            Step("descend", line("grasp")),
            Step("close", lambda: AllHandles([robot.set_gripper(arm, True)])),
            Step("move", line("moved"), held),
        ]
        if p.release:
            steps += [
                Step("open", lambda: AllHandles([robot.set_gripper(arm, False)])),
                Step("retreat", line("rise")),
                Step("home", lambda: robot.move_joints({arm: home[arm]})),
                Step("settle", lambda: Wait(robot, p.settle_s)),
            ]
        return steps, poses


@register_skill("pull_out")
class PullOut(GraspMove):
    """Pull a sheet out of its holder (a tissue from its box): grasp ``pull_out``, lift 0.15 m."""

    @dataclass
    class Params(GraspMove.Params):
        """``GraspMove.Params`` with the tissue's defaults."""

        affordance: Affordance = "pull_out"
        grasp_at: Literal["centre", "top"] = "top"
        yaw_deg: float = 90.0
        grasp_height: float = -0.012
        dz: float = 0.15


@register_skill("pull")
class Pull(GraspMove):
    """Pull an edge sideways (a curtain along its rod): grasp ``pull``, move 0.25 m along -y."""

    @dataclass
    class Params(GraspMove.Params):
        """``GraspMove.Params`` with the curtain's defaults."""

        affordance: Affordance = "pull"
        dy: float = -0.25
        dz: float = 0.0


@register_skill("hang")
class Hang(GraspMove):
    """Lift an object by its ``hang`` region and keep holding it, hanging from the gripper."""

    @dataclass
    class Params(GraspMove.Params):
        """``GraspMove.Params`` with the hanging defaults."""

        affordance: Affordance = "hang"
        dz: float = 0.20
        release: bool = False
