"""``flatten``: lay a folded-over flap of the cloth back flat, until the cloth lies flat.

A garment that starts partly folded (a corner or a hem turned over) cannot be folded to its goal:
the fold's pick points lie on the flap, and the flap stays folded under the new fold. This skill
looks at the cloth in depth (:mod:`tracer_bt.skills.flatness`: cloth one layer thick is flat, two
layers up is a flap), grasps the biggest flap at its tip and lays it back across its crease along
the laying arc, one arm, then looks again: until the raised fraction of the cloth is at most
``target``, for at most ``max_moves`` moves, and never after a move that left more raised
than before it (a flap that will not lie back is not worth crumpling the rest for). It needs
no affordance model (the depth image says where the cloth is not flat), so it runs with any
``--perception``.

The grasp closes ``grasp_height`` above the flap's top: the simulator's gripper takes the cloth
points within 3 cm of the fingers, nearest first. The flap's points lie half a layer (3 mm)
below its top, the layer under it a layer lower: from 2.5 cm up the flap's tip is within reach
and the layer below is not (from its surface, or from 2 cm, the gripper also took a point of
the layer below, and laying that back folded the cloth under the flap).

Journal: a ``flatten_plan`` per look (the flatness figures, the move, the overlay: the raised
patch with the grasp | the cloth with the place), ``motion_step`` per step, ``flatten_done`` with
the figures before and after.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
import py_trees
from tracer_bt.skills.flatness import Flatness, UnfoldMove, cloth_view, unfold_move
from tracer_bt.skills.motions import (
    AllHandles,
    Step,
    Wait,
    holding_check,
    laying_points,
    linear_to,
)
from tracer_bt.skills.pipeline import PipelineParams, PipelineSkill, home_joints
from tracer_bt.skills.planning import choose_arm
from tracer_bt.skills.targets import tcp_pose_above

from tracer_bt.errors import SkillError
from tracer_bt.failures import FailureKind
from tracer_bt.geometry import Pose
from tracer_bt.protocols import CameraFrame, MotionHandle
from tracer_bt.skill import register_skill

__all__ = ["Flatten"]

Status = py_trees.common.Status


@register_skill("flatten")
class Flatten(PipelineSkill["Flatten.Params"]):
    """Lay folded-over flaps back flat (from depth) until the cloth lies flat."""

    @dataclass
    class Params(PipelineParams):
        """When the cloth counts as flat, and how a flap is laid back [m, world frame].

        Attributes:
            target: the cloth is flat when at most this fraction of its visible area is raised.
            max_moves: flaps laid back at most; still raised after them: the skill fails.
            arm: ``left``, ``right``, or ``auto`` (the arm on the grasp's side).
            layer: the cloth's thickness: cloth over half of it above the cloth's 20th-percentile
                height is raised (a flap over the garment lying flat).
            cloth_z: depth points higher than this above the table are cloth.
            grasp_height: the TCP closes this far above the flap's top (module doc).
            inset: the grasp lies this far inside the flap's tip.
            overshoot: the flap's tip is laid this far beyond its mirror image.
            lift_height: least height of the laying arc's top.
            lay_rise: the arc's top as a fraction of the carry distance, when higher.
            place_height: TCP height above the table when the gripper opens.
            threshold, approach_height, settle_s: as every pipeline skill
                (:class:`~tracer_bt.skills.pipeline.PipelineParams`; no heatmap is thresholded).
        """

        target: float = 0.03
        max_moves: int = 3
        arm: Literal["left", "right", "auto"] = "auto"
        layer: float = 0.006
        cloth_z: float = 0.003
        grasp_height: float = 0.025
        inset: float = 0.004
        overshoot: float = 0.01
        lift_height: float = 0.05
        lay_rise: float = 0.3
        place_height: float = 0.02

        def __post_init__(self) -> None:
            if not 0.0 <= self.target < 1.0:
                raise SkillError(f"flatten target must be in [0, 1), got {self.target}")
            if self.max_moves < 1:
                raise SkillError(f"flatten max_moves must be >= 1, got {self.max_moves}")
            if self.cloth_z <= 0 or self.layer <= 0:
                raise SkillError(
                    f"flatten needs cloth_z > 0 and layer > 0, got {self.cloth_z}, {self.layer}"
                )

    providers = ()  # depth only: no affordance model, no VLM
    plan_event = "flatten_plan"

    def __init__(self, name: str, params: Params | None = None):
        super().__init__(name, params)
        self.moves = 0
        self.first: Flatness | None = None
        self.last: Flatness | None = None
        self.previous: float | None = None
        self._moved = False

    # -- the life cycle: the pipeline's, less its perception check, looping over looks -------
    def start(self) -> None:
        self.moves, self.first, self.last, self._moved = 0, None, None, False
        self.previous: float | None = None  # the raised fraction the last look saw
        self.attempt, self.sequence, self._planner, self._recovering = 0, None, None, False
        if self.context.robot is None:
            self.fail("no robot in the run context", FailureKind.UNAVAILABLE)
            return
        home_joints(self.context)
        self.begin_attempt()

    def poll(self) -> Status:
        status = super().poll()
        if status is Status.SUCCESS and self._moved:  # a flap was laid back: look again
            self._moved = False
            self.begin_attempt()
            return Status.RUNNING
        return status

    def affordances(self) -> tuple[str, ...]:
        return ()

    def describe(self, doing: str) -> str:
        return f"move {self.moves}: {doing}"

    def on_success(self) -> None:
        if not self._moved:
            self.context.record(
                "flatten_done",
                node=self.name,
                moves=self.moves,
                before=self.first.to_dict() if self.first else None,
                after=self.last.to_dict() if self.last else None,
            )

    # -- planning ----------------------------------------------------------------------------
    def plan(self, frame: CameraFrame, heats: dict[str, np.ndarray]) -> None:
        """Flat enough: done; else the biggest flap's move, journalled, then its motions."""
        p = self.params
        view = cloth_view(frame, cloth_z=p.cloth_z, layer=p.layer)
        self.last = view.flatness
        self.first = self.first or view.flatness
        record: dict[str, object] = {"node": self.name, "look": self.attempt, "moves": self.moves}
        record.update(view.flatness.to_dict())
        if not view.cloth.any():
            self.record_plan({**record, "reason": "no cloth on the table"})
            reason = "no cloth seen on the table (no depth point above cloth_z)"
            self.fail(reason, FailureKind.NO_TARGET)
            return
        if view.flatness.raised_fraction <= p.target:
            self.record_plan({**record, "flat": True})
            self._moved = False
            self.move([Step("flat", lambda: None)])
            return
        before, self.previous = self.previous, view.flatness.raised_fraction
        move = unfold_move(view, inset=p.inset, overshoot=p.overshoot)
        worse = before is not None and view.flatness.raised_fraction >= before
        if move is None or worse or self.moves >= p.max_moves:
            why = (
                "no flap big enough to grasp"
                if move is None
                else f"the last move raised it from {before:.1%}"
                if worse
                else f"{self.moves} moves made"
            )
            reason = (
                f"still {view.flatness.raised_fraction:.1%} of the cloth raised "
                f"(target {p.target:.1%}): {why}"
            )
            self.record_plan({**record, "reason": reason})
            self.fail(reason, FailureKind.NO_TARGET)
            return
        arm = choose_arm(move.grasp) if p.arm == "auto" else p.arm
        record.update(arm=arm, move=move.to_dict())
        self._overlay(record, frame, view.raised, view.cloth, arm, move)
        self.record_plan(record)
        self.moves += 1
        self._moved = True
        self.move(self._steps(arm, move))

    def _overlay(self, record, frame, raised, cloth, arm: str, move: UnfoldMove) -> None:
        from tracer_bt.robots.camera import project

        place_px = project(move.place, frame.intrinsics, frame.camera_in_world)[0]
        self.save_overlay(
            record,
            frame.rgb,
            raised.astype(np.float32),
            cloth.astype(np.float32),
            {arm: move.grasp_px},
            {arm: (int(place_px[0]), int(place_px[1]))},
            titles=("raised cloth: the flap", "cloth: where it is laid"),
        )

    # -- the motions -------------------------------------------------------------------------
    def _steps(self, arm: str, move: UnfoldMove) -> list[Step]:
        """Approach, descend, close, lay along the arc (grasp checked), open, retreat, home."""
        p = self.params
        robot = self.context.robot
        grasp = tcp_pose_above(move.grasp, p.grasp_height, min_z_m=0.004)
        release = tcp_pose_above(move.place, p.place_height)
        carry = float(np.linalg.norm((move.place - move.grasp)[:2]))
        top = max(p.lift_height, p.lay_rise * carry)
        lift, over, lower = laying_points(grasp.position, release.position, top)
        poses = {
            "approach": tcp_pose_above(move.grasp, p.approach_height),
            "grasp": grasp,
            "lift": Pose(lift, grasp.quaternion),
            "carry": Pose(over, grasp.quaternion),
            "release": Pose(lower, grasp.quaternion),
            "retreat": tcp_pose_above(move.place, p.approach_height),
        }
        home = home_joints(self.context)

        held = holding_check(robot, arm, "laying the flap")

        def line(key: str) -> Callable[[], MotionHandle]:
            return linear_to(robot, arm, poses[key])

        return [
            Step("approach", lambda: robot.move_poses({arm: poses["approach"]})),
            Step("descend", line("grasp")),
            Step("close", lambda: AllHandles([robot.set_gripper(arm, True)])),
            Step("lift", line("lift"), held),
            Step("carry", line("carry"), held),
            Step("lower", line("release")),
            Step("open", lambda: AllHandles([robot.set_gripper(arm, False)])),
            Step("retreat", line("retreat")),
            Step("home", lambda: robot.move_joints({arm: home[arm]})),
            Step("settle", lambda: Wait(robot, p.settle_s)),
        ]
