"""Single-step primitives of the type layer: grasp one affordance region and move it.

``pull_out`` (a tissue from its box: up), ``pull`` (a curtain along its rod: sideways) and
``hang`` (a mask by its strap: up and held) are one motion pattern with different directions:
perceive the affordance, grasp its region top-down with the arm on its side, move the TCP by a
displacement in the world frame while checking the grasp, then release and go home, or keep
holding (``hang``: the object hangs from the gripper).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import py_trees
from tracer_bt.skills.grasp_points import left_arm_image_side, pixels_per_arm
from tracer_bt.skills.motions import AllHandles, MotionSequence, SequenceState, Step, Wait
from tracer_bt.skills.pick_place import check_affordance, home_joints, missing_context, perceive
from tracer_bt.skills.planning import choose_arm
from tracer_bt.skills.run_files import plan_image_path, run_relative
from tracer_bt.skills.targets import highest_point, pixel_to_world, tcp_pose_above

from tracer_bt.errors import PerceptionError
from tracer_bt.skill import Skill, register_skill
from tracer_bt.vocabulary import Affordance

__all__ = ["GraspMove", "Hang", "Pull", "PullOut"]

Status = py_trees.common.Status


class GraspMove(Skill):
    """Grasp the ``affordance`` region, move it by ``(dx, dy, dz)`` [m, world], maybe release."""

    @dataclass
    class Params:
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
            threshold: heat threshold of a candidate region.
            approach_height: TCP height above the grasp point before descending [m].
            grasp_height: TCP height above the grasp point when closing [m].
            settle_s: time to let the object settle after the release [s].
        """

        affordance: Affordance = "pick"
        arm: Literal["left", "right", "auto"] = "auto"
        grasp_at: Literal["centre", "top"] = "centre"
        yaw_deg: float = 0.0
        dx: float = 0.0
        dy: float = 0.0
        dz: float = 0.15
        release: bool = True
        threshold: float = 0.5
        approach_height: float = 0.08
        grasp_height: float = 0.0
        settle_s: float = 0.4

        def __post_init__(self) -> None:
            check_affordance("affordance", self.affordance)

    def __init__(self, name: str, params: Params | None = None):
        super().__init__(name, params)
        self.sequence: MotionSequence | None = None
        self._planner: Iterator[str] | None = None

    def start(self) -> None:
        self.sequence = None
        self._planner = None
        reason = missing_context(self)
        if reason:
            self.fail(reason)
            return
        self._planner = self._planning()  # poll() runs it, one piece per tick

    def _planning(self) -> Iterator[str]:
        """Generator: camera, heatmap (one per tick), then the target and the motions."""
        p = self.params
        home = home_joints(self)
        seen: dict[str, Any] = {}
        yield from perceive(self, (p.affordance,), seen)
        frame, heat = seen["frame"], seen["heats"][p.affordance]
        side = left_arm_image_side(frame.camera_in_world)
        probe = pixels_per_arm(heat, ("left",), left_side=side, threshold=p.threshold)
        record = {"node": self.name, "affordance": p.affordance, "heat_peak": float(heat.max())}
        image = plan_image_path(self.context, self.name, 1)
        if image is not None:
            from tracer_bt.skills.overlay import save_in_background

            save_in_background(image, frame.rgb, heat, heat, probe.pixels, {}, (p.affordance, ""))
            record["overlay"] = run_relative(self.context, image)
        if not probe.ok:
            self.context.record("grasp_move_plan", reason=probe.reason, **record)
            self.fail(probe.reason)
            return
        try:
            if p.grasp_at == "top":
                point = highest_point(frame, probe.regions[0].pixels)
            else:
                point = pixel_to_world(frame, probe.pixels["left"])
        except PerceptionError as exc:
            self.fail(str(exc))
            return
        arm = choose_arm(point) if p.arm == "auto" else p.arm
        steps, poses = self._steps(arm, point, home)
        record.update(
            arm=arm,
            pixel=list(probe.pixels["left"]),
            point=[round(float(x), 4) for x in point],
            poses={k: v.to_dict() for k, v in poses.items()},
        )
        self.context.record("grasp_move_plan", **record)
        self.sequence = MotionSequence(steps, on_step=self._on_step)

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

        def held() -> str:
            return "" if robot.state().arms[arm].holding else f"grasp lost ({arm}) while moving"

        def line(key: str):
            return lambda: robot.move_poses({arm: poses[key]}, linear=True)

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

    def _on_step(self, step: str) -> None:
        self.context.record("motion_step", node=self.name, step=step)

    def poll(self) -> Status:
        if self._planner is not None:  # perceiving, one piece per tick
            if next(self._planner, None) is not None:
                return Status.RUNNING
            self._planner = None
            return Status.FAILURE if self.reason else Status.RUNNING
        seq = self.sequence
        if seq is None:
            return self.fail(self.reason or "no motion planned")
        state = seq.poll()
        if state is SequenceState.RUNNING:
            self.feedback_message = seq.step
            return Status.RUNNING
        if state is SequenceState.DONE:
            return Status.SUCCESS
        return self.fail(seq.reason)

    def halt(self) -> None:
        self._planner = None
        if self.sequence is not None:
            self.sequence.cancel()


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
