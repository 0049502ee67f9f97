"""``pick_place``: affordance-grounded pick-and-place with one or both arms.

The TRACER execution pipeline (:mod:`tracer_bt.skills.pipeline`, docs/skills.md): camera RGB-D
-> heatmap of the pick affordance and of the place affordance -> regions -> one pixel per arm ->
depth deprojection -> world frame via the hand-eye calibration -> top-down TCP poses -> IK and
Ruckig inside the robot's ``move_poses`` -> approach, descend, close, lift, carry, lower, open,
retreat. A grasp check after the lift and after the carry catches a slipped cloth (kind
``grasp_lost``); the skill then opens, backs off, looks again and retries (``attempts``), since
the cloth has moved. A two-arm motion the robot refuses because the arms would touch (kind
``collision`` between two arm parts) is redone one arm at a time.

Perceiving and planning run over the first ticks (a render and two heatmaps, tens of ms);
motions run on the robot's handles and are only polled, so no tick blocks. Every plan (pixels,
world points, poses, region summaries, the overlay PNG) is written to the journal and to the
blackboard key ``/skills/last_plan``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import py_trees
from tracer_bt.skills.motions import (
    AllHandles,
    Step,
    Wait,
    beyond,
    edge_places,
    holding_check,
    laying_points,
)
from tracer_bt.skills.pipeline import PipelineParams, PipelineSkill, check_affordance, home_joints
from tracer_bt.skills.planning import PickPlacePlan, across_places, arm_gap, plan_pick_place
from tracer_bt.skills.targets import tcp_pose_above

from tracer_bt.errors import SkillError
from tracer_bt.failures import TABLE_PART, Failure, FailureKind
from tracer_bt.geometry import Pose
from tracer_bt.protocols import CameraFrame
from tracer_bt.skill import register_skill
from tracer_bt.vocabulary import Affordance

__all__ = ["PickPlace"]

Status = py_trees.common.Status


@register_skill("pick_place")
class PickPlace(PipelineSkill["PickPlace.Params"]):
    """Pick at the ``pick`` affordance and release at the ``place`` affordance (one or two arms)."""

    @dataclass
    class Params(PipelineParams):
        """Affordances, arms and heights [m, world frame; the table top is z = 0].

        Attributes:
            pick: affordance of the grasp region (e.g. ``grasp_sleeve``).
            place: affordance of the release region (e.g. ``put_hem``).
            arm: ``left``, ``right``, ``both``, or ``auto`` (one arm, on the pick's side).
            lift_height: least carry height of the TCP above the table; on the laying arc,
                the least top of a carry longer than ``lift_height / lift_ratio`` (a shorter
                one, e.g. a re-do moving a nearly met fold a few cm, tops at ``lift_ratio``
                times its distance).
            lift_ratio: carry height as a fraction of the carry distance (a fold lifts the
                edge about half the distance it travels), when that is higher.
            place_height: TCP height above the place point when the gripper opens.
            overshoot: release this far [m] beyond the place point, along the carry: a long
                fold laid from a gripper slides back towards its fold line as it is let go
                (a hoodie's shoulders carried onto its hem land ~5 cm short of it); negative:
                short of it (a short sleeve's cuff laid before the centre line).
            lay: lift, carry and lower along the laying arc
                (:func:`~tracer_bt.skills.motions.laying_points`, its top ``lay_rise`` times
                the carry distance, at least ``lift_height``) instead of straight up, across
                at ``lift_ratio`` and straight down (which drags the layer below); two arms
                carrying one edge move it rigidly (``tracer_bt.skills.motions.edge_places``).
            attempts: grasp attempts (a lost grasp re-perceives and tries again).
            min_arm_gap: two arms whose TCPs would pass closer than this [m] while carrying
                (e.g. both cuffs to one centre line) act one after the other instead.
            yaw_deg: gripper yaw about world z [deg]; at 0 the palm (13 cm across, 5 cm along
                the fingers' closing line) lies across world y, so two arms closer than about
                13 cm touch; at 90 it lies along x and two grasps 10 cm apart fit.
            pick_at: ``centre`` (each pick region's execution pixel) or ``outer`` (two arms
                grasp their regions' outer ends: :func:`~tracer_bt.skills.planning.outer_pixels`).
            carry: ``edge`` (two arms laying one edge move it rigidly, above) or ``across``
                (each arm straight across the line through the two place points, onto it:
                :func:`~tracer_bt.skills.planning.across_places`).
            threshold, approach_height, grasp_height, settle_s: as every pipeline skill
                (:class:`~tracer_bt.skills.pipeline.PipelineParams`).
        """

        pick: Affordance = "pick"
        place: Affordance = "place"
        arm: Literal["left", "right", "both", "auto"] = "auto"
        lift_height: float = 0.08
        lift_ratio: float = 0.5
        place_height: float = 0.02
        overshoot: float = 0.0
        lay: bool = True
        lay_rise: float = 0.3
        attempts: int = 2
        min_arm_gap: float = 0.12
        yaw_deg: float = 0.0
        carry: Literal["edge", "across"] = "edge"
        pick_at: Literal["centre", "outer"] = "centre"

        def __post_init__(self) -> None:
            check_affordance("pick_place pick", self.pick)
            check_affordance("pick_place place", self.place)
            if self.attempts < 1:
                raise SkillError(f"pick_place attempts must be >= 1, got {self.attempts}")

    plan_event = "pick_place_plan"

    def __init__(self, name: str, params: Params | None = None):
        super().__init__(name, params)
        self.last_plan: PickPlacePlan | None = None
        self._sequential = False  # set when the robot refused a two-arm motion

    # -- the pipeline's hooks ----------------------------------------------------------------
    def start(self) -> None:
        self._sequential = False
        super().start()

    def affordances(self) -> tuple[str, ...]:
        return (self.params.pick, self.params.place)

    def describe(self, doing: str) -> str:
        return f"attempt {self.attempt}: {doing}"

    def on_success(self) -> None:
        self.context.record("pick_place_done", node=self.name, attempts=self.attempt)

    def on_failure(self, failure: Failure) -> Status:
        """A lost grasp is retried (``attempts``); a two-arm motion refused because the arms
        would touch is redone one arm at a time (not counted as an attempt); else fail.
        """
        if failure.kind is FailureKind.GRASP_LOST and self.attempt < self.params.attempts:
            return self.recover("grasp_retry", failure, self._recovery_steps())
        if self._arms_would_touch(failure):
            self._sequential = True
            self.attempt -= 1
            return self.recover("sequential_retry", failure, self._recovery_steps())
        return self.fail(failure.prefixed(f"attempt {self.attempt}"))

    def _arms_would_touch(self, failure: Failure) -> bool:
        """A two-arm motion the robot refused for arm-arm clearance (first time only)."""
        dual = self.last_plan is not None and len(self.last_plan.arms) == 2
        arm_arm = failure.kind is FailureKind.COLLISION and TABLE_PART not in failure.parts
        return dual and not self._sequential and arm_arm

    def plan(self, frame: CameraFrame, heats: dict[str, np.ndarray]) -> None:
        """Pixels and world points per arm, the journal record and overlay, then the motions."""
        p = self.params
        plan = plan_pick_place(
            frame, heats[p.pick], heats[p.place], p.arm, p.threshold, pick_at=p.pick_at
        )
        self.last_plan = plan
        record = {"node": self.name, "attempt": self.attempt, "pick": p.pick, "place": p.place}
        record.update(plan.to_dict())
        record["heat_peak"] = {a: round(float(h.max()), 3) for a, h in heats.items()}
        # heatmaps as uint8 (0..255): the journal stores big arrays as .npy beside itself
        record["heatmaps"] = {a: np.round(h * 255).astype(np.uint8) for a, h in heats.items()}
        self.save_overlay(
            record,
            frame.rgb,
            heats[p.pick],
            heats[p.place],
            plan.pick_px,
            plan.place_px,
            titles=(f"pick: {p.pick}", f"place: {p.place}"),
            threshold=p.threshold,
        )
        if plan.failure is not None:
            self.record_plan(record)
            self.fail(plan.failure)
            return
        # the gap of the carry as it is made: two arms laying one edge move it rigidly
        # (edge_places), however close the chosen place points lie (a hem's visible halves)
        gap = arm_gap(plan.pick_world, self._releases(plan))
        if len(plan.arms) == 2:
            record["arm_gap_m"] = round(gap, 4)
        if self._sequential or gap < p.min_arm_gap:  # one arm, then the other
            parts = [self._steps(plan, (arm,)) for arm in plan.arms]
            steps = [
                Step(f"{arm} {step.name}", step.begin, step.check)
                for arm, (part, _) in zip(plan.arms, parts)
                for step in part
            ]
            poses = {k: {a: v for _, ps in parts for a, v in ps[k].items()} for k in parts[0][1]}
            record["sequential"] = True
        else:
            steps, poses = self._steps(plan, plan.arms)
        record["poses"] = {k: {a: v.to_dict() for a, v in d.items()} for k, d in poses.items()}
        self.record_plan(record)
        py_trees.blackboard.Blackboard.set("/skills/last_plan", {**record, "heatmaps": heats})
        self.move(steps)

    # -- the motions -------------------------------------------------------------------------
    def _releases(self, plan: PickPlacePlan) -> dict[str, np.ndarray]:
        """Where each arm lets go: the place points, an edge laid rigidly, plus ``overshoot``."""
        p = self.params
        places = plan.place_world
        if p.carry == "across":
            places = across_places(plan.pick_world, plan.place_world)
        elif p.lay:
            places = edge_places(plan.pick_world, plan.place_world)
        if p.overshoot:
            places = {a: beyond(plan.pick_world[a], q, p.overshoot) for a, q in places.items()}
        return places

    def _steps(
        self, plan: PickPlacePlan, arms: tuple[str, ...]
    ) -> tuple[list[Step], dict[str, dict[str, Pose]]]:
        """The eight motions (plus home and settle) of ``arms`` and the poses they go to."""
        p = self.params
        robot = self.context.robot
        carry_z = max(p.lift_height, p.lift_ratio * plan.carry_distance_m)

        yaw = float(np.radians(p.yaw_deg))

        def above(points: dict[str, np.ndarray], height: float) -> dict[str, Pose]:
            return {a: tcp_pose_above(points[a], height, 0.004, yaw) for a in arms}

        def at_z(points: dict[str, np.ndarray], z: float) -> dict[str, Pose]:
            return {a: tcp_pose_above(points[a] * [1, 1, 0], z, yaw_rad=yaw) for a in arms}

        places = {a: q for a, q in self._releases(plan).items() if a in arms}
        poses = {
            "approach": above(plan.pick_world, p.approach_height),
            "grasp": above(plan.pick_world, p.grasp_height),
            "lift": at_z(plan.pick_world, carry_z),
            "carry": at_z(places, carry_z),
            "release": above(places, p.place_height),
            "retreat": above(places, p.approach_height),
        }
        if p.lay:
            # a fold lifts its edge about lift_ratio of the distance it travels: lift_height
            # floors a full fold's arc, not a re-do's few cm (an 8 cm lift for a 3 cm carry
            # peels a nearly met fold off and drops it; low, the top layer slides on)
            carried = max(float(np.linalg.norm((places[a] - plan.pick_world[a])[:2])) for a in arms)
            top = max(min(p.lift_height, p.lift_ratio * carried), p.lay_rise * carried)
            for a in arms:
                start = poses["grasp"][a].position
                points = laying_points(start, poses["release"][a].position, top)
                for key, point in zip(("lift", "carry", "release"), points, strict=True):
                    poses[key][a] = Pose(point, poses["grasp"][a].quaternion)
        home = home_joints(self.context)

        def grippers(close: bool):
            return lambda: AllHandles([robot.set_gripper(a, close) for a in arms])

        def line(key: str):
            return lambda: robot.move_poses(poses[key], linear=True)

        steps = [
            Step("approach", lambda: robot.move_poses(poses["approach"])),
            Step("descend", line("grasp")),
            Step("close", grippers(True)),
            Step("lift", line("lift"), holding_check(robot, arms, "after the lift")),
            Step("carry", line("carry"), holding_check(robot, arms, "during the carry")),
            Step("lower", line("release")),
            Step("open", grippers(False)),
            Step("retreat", line("retreat")),
            Step("home", lambda: robot.move_joints({a: home[a] for a in arms})),
            Step("settle", lambda: Wait(robot, p.settle_s)),
        ]
        return steps, poses

    def _recovery_steps(self) -> list[Step]:
        """Open, back off upwards, go home and let the cloth settle before looking again."""
        robot = self.context.robot
        arms = self.last_plan.arms if self.last_plan else robot.arms
        home = home_joints(self.context)
        tcp = {a: s.tcp for a, s in robot.state().arms.items()}
        rise = np.array([0.0, 0.0, self.params.approach_height])
        up = {a: Pose(tcp[a].position + rise, tcp[a].quaternion) for a in arms}
        return [
            Step("open", lambda: AllHandles([robot.set_gripper(a, False) for a in arms])),
            Step("back off", lambda: robot.move_poses(up, linear=True)),
            Step("home", lambda: robot.move_joints({a: home[a] for a in arms})),
            Step("settle", lambda: Wait(robot, self.params.settle_s)),
        ]
