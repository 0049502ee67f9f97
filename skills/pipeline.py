"""The perceive -> plan -> record -> move pipeline that every affordance-driven skill shares.

``pick_place`` and the grasp-and-move primitives (``pull_out``, ``pull``, ``hang``) differ only in
what they plan; the rest is the same and lives here, once:

1. **perceive**: one camera frame, then one heatmap per affordance, one piece per tick (a
   render or a heatmap costs tens of milliseconds; a tick must stay short);
2. **plan**: the subclass turns frame and heatmaps into motion steps (:meth:`PipelineSkill.plan`);
3. **record**: the plan goes to the journal (the skill's ``plan_event``) with its overlay image;
4. **move**: a :class:`~tracer_bt.skills.motions.MotionSequence` runs the steps, polled per tick.

A failed motion ends with a :class:`~tracer_bt.failures.Failure`; the subclass decides from its
kind (never from its text) whether to recover (:meth:`PipelineSkill.recover`: open, back off, go
home, look again) or to fail. The stages follow py_trees' life cycle: ``initialise`` starts
perceiving (``start``), each ``update`` does one piece (``poll``), ``terminate`` on an
interruption cancels the motion (``halt``).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar

import numpy as np
import py_trees
from tracer_bt.skills.motions import MotionSequence, SequenceState, Step
from tracer_bt.skills.run_files import plan_image_path, run_relative

from tracer_bt.context import RunContext
from tracer_bt.errors import SkillError, did_you_mean
from tracer_bt.failures import Failure, FailureKind
from tracer_bt.protocols import CameraFrame, camera_frame
from tracer_bt.skill import Skill
from tracer_bt.vocabulary import AFFORDANCES

__all__ = [
    "PipelineParams",
    "PipelineSkill",
    "check_affordance",
    "home_joints",
    "missing_context",
    "perceive",
]

Status = py_trees.common.Status


@dataclass
class PipelineParams:
    """The parameters every pipeline skill has [m, world frame; the table top is z = 0].

    Attributes:
        threshold: heat threshold of a candidate region.
        approach_height: TCP height above the grasp point before descending.
        grasp_height: TCP height above the grasp point when the gripper closes.
        settle_s: simulated / robot time to let the object settle after the arms are home
            [s]. The arms go home at the free-space limits (``tracer_bt.robots.limits``), and
            1.1 s after it gives the cloth about the 2.5 s from the release to the next look
            that it had when they moved at the handling limits (0.4 s after a slower home):
            looked at sooner, a folded layer still sinks and the next grasp lands higher. In
            simulation it is a cap: the settle ends once the cloth rests (``motions.Wait``).
    """

    threshold: float = 0.5
    approach_height: float = 0.08
    grasp_height: float = 0.0
    settle_s: float = 1.1


def check_affordance(what: str, value: str) -> None:
    """Raise ``SkillError`` naming ``value`` and the 15 affordances unless it is one of them."""
    if value not in AFFORDANCES:
        hint = did_you_mean(value, AFFORDANCES)
        raise SkillError(
            f"{what}={value!r} is not an affordance{'; ' + hint if hint else ''} "
            f"(choose from: {', '.join(AFFORDANCES)})"
        )


def missing_context(context: RunContext) -> str:
    """Why the run context cannot serve a perception-driven skill ('' when it can)."""
    if context.robot is None:
        return "no robot in the run context"
    if context.perception is None:
        return "no perception provider in the run context"
    return ""


def home_joints(context: RunContext) -> dict[str, list[float]]:
    """The joints both arms had when the first skill of the run started (clear of the camera)."""
    if context.home_joints is None:
        state = context.robot.state()
        context.home_joints = {a: [float(x) for x in s.q] for a, s in state.arms.items()}
    return context.home_joints


def perceive(context: RunContext, affordances: Sequence[str], out: dict[str, Any]) -> Iterator[str]:
    """Generator: one camera frame, then one heatmap per affordance, one piece per ``next``.

    Fills ``out["frame"]`` and ``out["heats"][affordance]``; yields what it just did.
    """
    out["frame"] = frame = camera_frame(context.robot, segmentation=False)  # RGB-D is used
    out["heats"] = {}
    yield "camera"
    storage = py_trees.blackboard.Blackboard.storage
    object_name = storage.get("/category") or getattr(context.world, "object_name", None)
    for a in affordances:
        out["heats"][a] = np.asarray(context.perception.predict(frame, a, object_name))
        yield a


#: A pipeline skill's own ``Params``: :class:`PipelineParams` and what the skill adds.
PipelineP = TypeVar("PipelineP", bound=PipelineParams)


class PipelineSkill(Skill[PipelineP]):
    """Base of the perceive -> plan -> record -> move skills (not registered itself).

    Generic in its params like :class:`~tracer_bt.skill.Skill`: a subclass is
    ``PipelineSkill["MySkill.Params"]`` with ``MySkill.Params`` a :class:`PipelineParams`.

    A subclass names its affordances (:meth:`affordances`), plans (:meth:`plan`: steps via
    :meth:`move`, or :meth:`fail`), and may react to a failed motion (:meth:`on_failure`) and to
    success (:meth:`on_success`).
    """

    #: The journal event each plan is written as (``pick_place_plan``).
    plan_event: ClassVar[str] = ""

    def __init__(self, name: str, params: PipelineP | None = None):
        super().__init__(name, params)
        self.sequence: MotionSequence | None = None
        self.attempt = 0  # perceive -> plan -> move rounds started by this run of the skill
        self._planner: Iterator[str] | None = None
        self._recovering = False

    # -- what a subclass provides --------------------------------------------------------------
    def affordances(self) -> tuple[str, ...]:
        """The affordances to predict heatmaps of, in order."""
        raise NotImplementedError

    def plan(self, frame: CameraFrame, heats: dict[str, np.ndarray]) -> None:
        """Plan from the frame and the heatmaps: :meth:`record_plan`, then :meth:`move` the
        steps, or :meth:`fail` with the reason.
        """
        raise NotImplementedError

    def on_failure(self, failure: Failure) -> Status:
        """A motion failed: recover (:meth:`recover`, return RUNNING) or fail (the default)."""
        return self.fail(failure)

    def on_success(self) -> None:
        """The motions are done (journal a summary, say)."""

    def describe(self, doing: str) -> str:
        """The feedback message while ``doing`` (``"perceiving"`` or a step's name)."""
        return doing

    def on_step(self, step: str) -> None:
        """A motion step starts: journalled as ``motion_step``."""
        self.context.record("motion_step", node=self.name, attempt=self.attempt, step=step)

    # -- the life cycle ------------------------------------------------------------------------
    def start(self) -> None:
        self.attempt = 0
        self._recovering = False
        self.sequence = None
        self._planner = None
        reason = missing_context(self.context)
        if reason:
            self.fail(reason, FailureKind.UNAVAILABLE)
            return
        home_joints(self.context)
        self.begin_attempt()

    def poll(self) -> Status:
        if self._planner is not None:  # perceiving and planning, one piece per tick
            if next(self._planner, None) is not None:
                self.feedback_message = self.describe("perceiving")
                return Status.RUNNING
            self._planner = None
            if self.reason:
                return Status.FAILURE
            if self.sequence is not None and self.sequence.failure is not None:
                return self.on_failure(self.sequence.failure)  # the first step failed at once
            return Status.RUNNING
        seq = self.sequence
        if seq is None:
            return self.fail(self.reason or "no motion planned", FailureKind.ERROR)
        state = seq.poll()
        if state is SequenceState.RUNNING:
            self.feedback_message = self.describe(seq.step)
            return Status.RUNNING
        if self._recovering:
            if state is not SequenceState.DONE:
                failure = seq.failure or Failure(FailureKind.ERROR, "no reason")
                return self.fail(Failure(failure.kind, f"recovery failed: {seq.reason}"))
            self._recovering = False
            self.begin_attempt()
            return Status.RUNNING
        if state is SequenceState.DONE:
            self.on_success()
            return Status.SUCCESS
        assert seq.failure is not None
        return self.on_failure(seq.failure)

    def halt(self) -> None:
        self._planner = None
        if self.sequence is not None:
            self.sequence.cancel()

    # -- helpers for subclasses ----------------------------------------------------------------
    def begin_attempt(self) -> None:
        """Start perceiving for the next attempt (``poll`` runs one piece per tick)."""
        self.attempt += 1
        self.sequence = None
        self._planner = self._stages()

    def _stages(self) -> Iterator[str]:
        seen: dict[str, Any] = {}
        yield from perceive(self.context, self.affordances(), seen)
        self.plan(seen["frame"], seen["heats"])

    def move(self, steps: Sequence[Step]) -> None:
        """Run ``steps`` from the next tick on (each start journalled by :meth:`on_step`)."""
        self.sequence = MotionSequence(steps, on_step=self.on_step)

    def record_plan(self, record: dict[str, Any]) -> None:
        """Journal a plan as the skill's ``plan_event``."""
        self.context.record(self.plan_event, **record)

    def save_overlay(self, record: dict[str, Any], *args: Any, **kwargs: Any) -> None:
        """Draw the plan's overlay image off the tick; its run-relative path goes into
        ``record["overlay"]`` (nothing when the run keeps no files). Arguments as
        :func:`tracer_bt.skills.overlay.save_pick_place_overlay` after the path.
        """
        image = plan_image_path(self.context, self.name, self.attempt)
        if image is None:
            return
        from tracer_bt.skills.overlay import save_in_background

        save_in_background(image, *args, **kwargs)
        record["overlay"] = run_relative(self.context, image)

    def recover(self, event: str, failure: Failure, steps: Sequence[Step]) -> Status:
        """Journal ``event`` (with the failure's kind), run ``steps``, then begin a new attempt."""
        self.context.record(
            event,
            node=self.name,
            attempt=self.attempt,
            reason=failure.message,
            kind=failure.kind.value,
        )
        self._recovering = True
        self.move(steps)
        return Status.RUNNING
