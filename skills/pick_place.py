"""``pick_place``: affordance-grounded pick-and-place with one or both arms.

The TRACER execution pipeline (design.md, "The skill pipeline"): camera RGB-D -> heatmap of the
pick affordance and of the place affordance -> regions -> one pixel per arm -> depth
deprojection -> world frame via the hand-eye calibration -> top-down TCP poses -> IK and Ruckig
inside the robot's ``move_poses`` -> approach, descend, close, lift, carry, lower, open, retreat.
A grasp check after the lift and after the carry catches a slipped cloth; the skill then opens,
backs off, looks again and retries (``attempts``), since the cloth has moved.

Planning runs in ``start`` (a render and two heatmaps, tens of ms); motions run on the robot's
handles and are only polled, so no tick blocks. Every plan (pixels, world points, poses, region
summaries, the overlay PNG) is written to the journal and to the blackboard key
``/skills/last_plan``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import py_trees
from tracer_bt.skills.motions import AllHandles, MotionSequence, SequenceState, Step, Wait
from tracer_bt.skills.planning import PickPlacePlan, plan_pick_place
from tracer_bt.skills.run_files import plan_image_path, run_relative
from tracer_bt.skills.targets import tcp_pose_above

from tracer_bt.errors import SkillError, did_you_mean
from tracer_bt.geometry import Pose
from tracer_bt.protocols import camera_frame
from tracer_bt.skill import Skill, register_skill
from tracer_bt.vocabulary import AFFORDANCES, Affordance

__all__ = [
    "AFFORDANCES",
    "PickPlace",
    "check_affordance",
    "home_joints",
    "missing_context",
    "perceive",
]

Status = py_trees.common.Status


def home_joints(skill: Skill) -> dict[str, list[float]]:
    """The joints both arms had when the first skill of the run started (clear of the camera)."""
    settings = skill.context.settings
    if "home_q" not in settings:
        state = skill.context.robot.state()
        settings["home_q"] = {a: [float(x) for x in s.q] for a, s in state.arms.items()}
    return settings["home_q"]


def perceive(skill: Skill, affordances: tuple[str, ...], out: dict[str, Any]) -> Iterator[str]:
    """Generator: one camera frame, then one heatmap per affordance, one piece per ``next``.

    A render or a heatmap costs tens of milliseconds; doing one per tick keeps every tick
    short. Fills ``out["frame"]`` and ``out["heats"][affordance]``; yields what it just did.
    """
    ctx = skill.context
    out["frame"] = frame = camera_frame(ctx.robot, segmentation=False)  # RGB-D is used
    out["heats"] = {}
    yield "camera"
    storage = py_trees.blackboard.Blackboard.storage
    object_name = storage.get("/category") or getattr(ctx.world, "object_name", None)
    for a in affordances:
        out["heats"][a] = np.asarray(ctx.perception.predict(frame, a, object_name))
        yield a


def check_affordance(what: str, value: str) -> None:
    """Raise ``SkillError`` naming ``value`` and the 15 affordances unless it is one of them."""
    if value not in AFFORDANCES:
        hint = did_you_mean(value, AFFORDANCES)
        raise SkillError(
            f"{what}={value!r} is not an affordance{'; ' + hint if hint else ''} "
            f"(choose from: {', '.join(AFFORDANCES)})"
        )


def missing_context(skill: Skill) -> str:
    """Why the run context cannot serve a perception-driven skill ('' when it can)."""
    if skill.context.robot is None:
        return "no robot in the run context"
    if skill.context.perception is None:
        return "no perception provider in the run context"
    return ""


@register_skill("pick_place")
class PickPlace(Skill):
    """Pick at the ``pick`` affordance and release at the ``place`` affordance (one or two arms)."""

    @dataclass
    class Params:
        """Affordances, arms and heights [m, world frame; the table top is z = 0].

        Attributes:
            pick: affordance of the grasp region (e.g. ``grasp_sleeve``).
            place: affordance of the release region (e.g. ``put_hem``).
            arm: ``left``, ``right``, ``both``, or ``auto`` (one arm, on the pick's side).
            threshold: heat threshold of a candidate region.
            approach_height: TCP height above the pick / place point before descending.
            grasp_height: TCP height above the cloth point when the gripper closes.
            lift_height: least carry height of the TCP above the table.
            lift_ratio: carry height as a fraction of the carry distance (a fold lifts the
                edge about half the distance it travels), when that is higher.
            place_height: TCP height above the place point when the gripper opens.
            settle_s: simulated / robot time to let the cloth settle after the release.
            attempts: grasp attempts (a lost grasp re-perceives and tries again).
            min_arm_gap: two arms whose TCPs would pass closer than this [m] while carrying
                (e.g. both cuffs to one centre line) act one after the other instead.
        """

        pick: Affordance = "pick"
        place: Affordance = "place"
        arm: Literal["left", "right", "both", "auto"] = "auto"
        threshold: float = 0.5
        approach_height: float = 0.08
        grasp_height: float = 0.0
        lift_height: float = 0.08
        lift_ratio: float = 0.5
        place_height: float = 0.02
        settle_s: float = 0.4
        attempts: int = 2
        min_arm_gap: float = 0.12

        def __post_init__(self) -> None:
            check_affordance("pick_place pick", self.pick)
            check_affordance("pick_place place", self.place)
            if self.attempts < 1:
                raise SkillError(f"pick_place attempts must be >= 1, got {self.attempts}")

    def __init__(self, name: str, params: Params | None = None):
        super().__init__(name, params)
        self.sequence: MotionSequence | None = None
        self.plan: PickPlacePlan | None = None
        self.attempt = 0
        self._recovering = False
        self._sequential = False  # set when the robot refused a two-arm motion
        self._planner: Iterator[str] | None = None

    # -- contract ----------------------------------------------------------------------------
    def start(self) -> None:
        self.attempt = 0
        self._recovering = False
        self._sequential = False
        self.sequence = None
        reason = missing_context(self)
        if reason:
            self.fail(reason)
            return
        home_joints(self)
        self._begin_attempt()

    def poll(self) -> Status:
        if self._planner is not None:  # perceiving and planning, one piece per tick
            if next(self._planner, None) is not None:
                self.feedback_message = f"attempt {self.attempt}: perceiving"
                return Status.RUNNING
            self._planner = None
            if self.reason:
                return Status.FAILURE
            return Status.RUNNING
        seq = self.sequence
        if seq is None:
            return self.fail(self.reason or "no motion planned")
        state = seq.poll()
        if state is SequenceState.RUNNING:
            self.feedback_message = f"attempt {self.attempt}: {seq.step}"
            return Status.RUNNING
        if self._recovering:
            if state is not SequenceState.DONE:
                return self.fail(f"recovery failed: {seq.reason}")
            self._recovering = False
            self._begin_attempt()
            return Status.RUNNING
        if state is SequenceState.DONE:
            self.context.record("pick_place_done", node=self.name, attempts=self.attempt)
            return Status.SUCCESS
        if "grasp lost" in seq.reason and self.attempt < self.params.attempts:
            return self._recover("grasp_retry", seq.reason)
        if self._dual_refused(seq.reason):
            # the robot refused a two-arm motion (the arms would touch): redo it one arm at a
            # time; this switch is not a grasp attempt, so it does not use one up
            self._sequential = True
            self.attempt -= 1
            return self._recover("sequential_retry", seq.reason)
        return self.fail(f"attempt {self.attempt}: {seq.reason}")

    def _dual_refused(self, reason: str) -> bool:
        """A two-arm motion the robot refused for clearance (first time only)."""
        dual = self.plan is not None and len(self.plan.arms) == 2
        return dual and not self._sequential and "refused" in reason and "would come" in reason

    def _recover(self, event: str, reason: str) -> Status:
        """Journal ``event``, then open, back off, go home and settle before planning again."""
        self.context.record(event, node=self.name, attempt=self.attempt, reason=reason)
        self._recovering = True
        self.sequence = MotionSequence(self._recovery_steps(), on_step=self._on_step)
        return Status.RUNNING

    def halt(self) -> None:
        self._planner = None
        if self.sequence is not None:
            self.sequence.cancel()

    # -- pipeline ----------------------------------------------------------------------------
    def _begin_attempt(self) -> None:
        """Start perceiving for the next attempt (``poll`` runs one piece per tick)."""
        self.attempt += 1
        self.sequence = None
        self._planner = self._planning()  # poll() runs it, one piece per tick

    def _planning(self) -> Iterator[str]:
        """Generator: camera, pick heatmap, place heatmap, then the plan and its motions."""
        p = self.params
        seen: dict[str, Any] = {}
        yield from perceive(self, (p.pick, p.place), seen)
        frame, heats = seen["frame"], seen["heats"]
        plan = plan_pick_place(frame, heats[p.pick], heats[p.place], p.arm, p.threshold)
        self.plan = plan
        record = {"node": self.name, "attempt": self.attempt, "pick": p.pick, "place": p.place}
        record.update(plan.to_dict())
        record["heat_peak"] = {a: round(float(h.max()), 3) for a, h in heats.items()}
        # heatmaps as uint8 (0..255): the journal stores big arrays as .npy beside itself
        record["heatmaps"] = {a: np.round(h * 255).astype(np.uint8) for a, h in heats.items()}
        image = plan_image_path(self.context, self.name, self.attempt)
        if image is not None:
            from tracer_bt.skills.overlay import save_in_background

            save_in_background(
                image,
                frame.rgb,
                heats[p.pick],
                heats[p.place],
                plan.pick_px,
                plan.place_px,
                titles=(f"pick: {p.pick}", f"place: {p.place}"),
                threshold=p.threshold,
            )
            record["overlay"] = run_relative(self.context, image)
        if not plan.ok:
            self.context.record("pick_place_plan", **record)
            self.fail(plan.reason)
            return
        if self._sequential or plan.arm_gap_m < p.min_arm_gap:  # one arm, then the other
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
        self.context.record("pick_place_plan", **record)
        py_trees.blackboard.Blackboard.set("/skills/last_plan", {**record, "heatmaps": heats})
        self.sequence = MotionSequence(steps, on_step=self._on_step)
        if self.sequence.state is SequenceState.FAILED:
            self.fail(f"attempt {self.attempt}: {self.sequence.reason}")

    def _on_step(self, step: str) -> None:
        self.context.record("motion_step", node=self.name, attempt=self.attempt, step=step)

    def _holding(self, arms: tuple[str, ...], when: str):
        def check() -> str:
            arms_state = self.context.robot.state().arms
            lost = [a for a in arms if not arms_state[a].holding]
            return f"grasp lost ({', '.join(lost)}) {when}" if lost else ""

        return check

    def _steps(
        self, plan: PickPlacePlan, arms: tuple[str, ...]
    ) -> tuple[list[Step], dict[str, dict[str, Pose]]]:
        """The eight motions (plus home and settle) of ``arms`` and the poses they go to."""
        p = self.params
        robot = self.context.robot
        carry_z = max(p.lift_height, p.lift_ratio * plan.carry_distance_m)

        def above(points: dict[str, np.ndarray], height: float) -> dict[str, Pose]:
            return {a: tcp_pose_above(points[a], height, min_z_m=0.004) for a in arms}

        def at_z(points: dict[str, np.ndarray], z: float) -> dict[str, Pose]:
            return {a: tcp_pose_above(points[a] * [1, 1, 0], z) for a in arms}

        poses = {
            "approach": above(plan.pick_world, p.approach_height),
            "grasp": above(plan.pick_world, p.grasp_height),
            "lift": at_z(plan.pick_world, carry_z),
            "carry": at_z(plan.place_world, carry_z),
            "release": above(plan.place_world, p.place_height),
            "retreat": above(plan.place_world, p.approach_height),
        }
        home = home_joints(self)

        def grippers(close: bool):
            return lambda: AllHandles([robot.set_gripper(a, close) for a in arms])

        def line(key: str):
            return lambda: robot.move_poses(poses[key], linear=True)

        steps = [
            Step("approach", lambda: robot.move_poses(poses["approach"])),
            Step("descend", line("grasp")),
            Step("close", grippers(True)),
            Step("lift", line("lift"), self._holding(arms, "after the lift")),
            Step("carry", line("carry"), self._holding(arms, "during the carry")),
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
        arms = self.plan.arms if self.plan else robot.arms
        home = home_joints(self)
        tcp = {a: s.tcp for a, s in robot.state().arms.items()}
        rise = np.array([0.0, 0.0, self.params.approach_height])
        up = {a: Pose(tcp[a].position + rise, tcp[a].quaternion) for a in arms}
        return [
            Step("open", lambda: AllHandles([robot.set_gripper(a, False) for a in arms])),
            Step("back off", lambda: robot.move_poses(up, linear=True)),
            Step("home", lambda: robot.move_joints({a: home[a] for a in arms})),
            Step("settle", lambda: Wait(robot, self.params.settle_s)),
        ]
