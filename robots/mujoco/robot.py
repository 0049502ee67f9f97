"""MuJoCo backend of ``tracer_bt.protocols.Robot``: the arms follow Ruckig streams, grippers act.

Why the arms are driven kinematically: an industrial arm under its own position controller
tracks its setpoints stiffly, and garments weigh grams, so the useful model is "the joints are
where the stream says". Each physics step writes the stream's joint positions and velocities
[rad, rad/s] into ``qpos``/``qvel`` before ``mj_step`` (arm bodies have gravity compensation,
so nothing drifts within a step). Contacts with cloth still see the arm's true velocity. The
ABB backend streams the very same samples, so a skill behaves the same on both. The grippers
are dynamic: a position actuator per gripper closes the two coupled fingers.

Time is simulated: ``spin(dt)`` steps physics by ``dt`` (rounded to whole timesteps), so runs
are deterministic; ``realtime=True`` paces ``spin`` to the wall clock. Moves are planned on the
streamer's planning thread; ``spin`` waits for them unless ``realtime``.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from tracer_bt.robots.camera import HAND_EYE_YAML, load_hand_eye
from tracer_bt.robots.collision import CollisionChecker
from tracer_bt.robots.handles import Handle, failed
from tracer_bt.robots.kinematics import arm_kinematics
from tracer_bt.robots.models import (
    ARMS,
    GRIPPER_MAX_OPENING,
    arm_joint_names,
    finger_joint_names,
    gripper_actuator,
    tcp_site,
)
from tracer_bt.robots.motion import MotionStreamer
from tracer_bt.robots.mujoco.camera import MujocoCamera, camera_in_world
from tracer_bt.robots.mujoco.hooks import StepHook
from tracer_bt.robots.mujoco.rest import SLEEP_TOLERANCE, ClothRest, cloth_vertices

from tracer_bt.failures import FailureKind
from tracer_bt.geometry import Pose
from tracer_bt.protocols import ArmState, CameraFrame, RobotState

if TYPE_CHECKING:
    from tracer_bt.robots.mujoco.recorder import Recorder
    from tracer_bt.robots.mujoco.viewer import Viewer

__all__ = ["MujocoRobot"]

_REALTIME_PLAN_LEAD_S = 0.1  # [s] a command for moving arms blends in this far ahead
_GRIPPER_TIMEOUT_S = 1.0  # a gripper that has not settled by then is blocked by something
_GRIPPER_SETTLE_SPEED = 2e-3  # [m/s] finger opening speed under which it counts as stopped
# MuJoCo warnings on which it resets mjData: the run cannot go on.
_INSTABILITY = {
    "mjWARN_BADQACC": "bad qacc",
    "mjWARN_BADQPOS": "bad qpos",
    "mjWARN_BADQVEL": "bad qvel",
}


@dataclass
class _GripperCommand:
    arm: str
    close: bool
    start: float
    handle: Handle
    still_since: float | None = None


class MujocoRobot:
    """Both GoFa arms of a compiled cell model (``tracer_bt.robots.models.cell_spec()`` plus a
    world).

    Args:
        model: compiled ``mujoco.MjModel`` holding the cell.
        hooks: :class:`StepHook` s to bind (the world: grasp attach, slip and release;
            ``holding(arm)`` feeds ``ArmState.holding``); :meth:`add_hook` adds more later.
        realtime: pace ``spin`` to the wall clock.
        camera_size: (width, height) of camera frames [px].
        hand_eye: hand-eye YAML giving ``camera_in_world`` of frames; ``None`` uses the
            simulator's ground truth.
        keyframe: keyframe to start from (``home``), or None to keep the model's qpos0.
        check_collisions: refuse motions in which the arms' capsules touch each other or go
            below the table top (robots.collision).
        sleep_at_rest: let cloth at rest sleep until the next grasp or contact
            (``robots.mujoco.rest``); False keeps the cell's sleep tolerance throughout.
        settle_at_rest: let a settle (``skills.motions.Wait``) end once the cloth rests; False
            makes every settle wait its full time.
    """

    arms: tuple[str, ...] = ARMS

    def __init__(
        self,
        model,
        hooks: Sequence[StepHook] = (),
        *,
        realtime: bool = False,
        camera_size: tuple[int, int] = (640, 480),
        hand_eye: Path | str | None = HAND_EYE_YAML,
        keyframe: str | None = "home",
        check_collisions: bool = True,
        sleep_at_rest: bool = True,
        settle_at_rest: bool = True,
    ):
        import mujoco

        self._mj = mujoco
        self.model = model
        self.data = mujoco.MjData(model)
        if keyframe is not None and model.nkey:
            mujoco.mj_resetDataKeyframe(model, self.data, model.key(keyframe).id)
        mujoco.mj_forward(model, self.data)
        self.realtime = realtime
        self.dt = float(model.opt.timestep)
        self._qadr = {
            a: np.array([model.joint(j).qposadr[0] for j in arm_joint_names(a)]) for a in ARMS
        }
        self._dadr = {
            a: np.array([model.joint(j).dofadr[0] for j in arm_joint_names(a)]) for a in ARMS
        }
        self._fadr = {
            a: np.array([model.joint(j).qposadr[0] for j in finger_joint_names(a)]) for a in ARMS
        }
        self._fdof = {
            a: np.array([model.joint(j).dofadr[0] for j in finger_joint_names(a)]) for a in ARMS
        }
        self._act = {a: model.actuator(gripper_actuator(a)).id for a in ARMS}
        self._site = {a: model.site(tcp_site(a)).id for a in ARMS}
        self._rest = ClothRest(
            model, self.data, cloth_vertices(model), SLEEP_TOLERANCE if sleep_at_rest else None
        )
        self.settle_at_rest = settle_at_rest
        hold = {a: self.data.qpos[self._qadr[a]].copy() for a in ARMS}
        self.motion = MotionStreamer(
            hold,
            self.dt,
            clock=lambda: float(self.data.time),
            collisions=CollisionChecker() if check_collisions else None,
            plan_lead_s=_REALTIME_PLAN_LEAD_S if realtime else 0.0,
            carrying=self._gripper_closing,
        )
        self._grippers: dict[str, _GripperCommand] = {}
        self._closed = {
            a: bool(self.data.ctrl[self._act[a]] < GRIPPER_MAX_OPENING / 2) for a in ARMS
        }
        self._faults: list[str] = []
        # MuJoCo's warning counters (a view: it follows the data) and the instability kinds
        self._warnings = self.data.warning.number
        self._unstable = np.array([int(getattr(mujoco.mjtWarning, k)) for k in _INSTABILITY])
        self._warned = np.zeros(len(_INSTABILITY), dtype=self._warnings.dtype)
        self._hooks: list[StepHook] = []
        self._camera_size = camera_size
        self._camera: MujocoCamera | None = None
        self._hand_eye = hand_eye
        self._camera_pose: Pose | None = None
        self._wall_anchor: tuple[float, float] | None = None
        for h in hooks:
            self.add_hook(h)

    def add_hook(self, hook: StepHook) -> StepHook:
        """Bind ``hook`` to this robot's model and data and call it from now on; returns it."""
        hook.bind(self.model, self.data)
        self._hooks.append(hook)
        return hook

    # ------------------------------------------------------------------ state
    @property
    def time(self) -> float:
        return float(self.data.time)

    def state(self) -> RobotState:
        # Joints as the stream commands them now (what the simulated controller reports);
        # the TCP by Pinocchio FK of those joints, since after mj_step MuJoCo's site poses
        # still hold the pre-step kinematics.
        arms = {}
        for a in ARMS:
            q, dq, _ = self.motion.sample(a)
            tcp = arm_kinematics(a).fk(q)
            arms[a] = ArmState(q, dq, tcp, self.gripper_opening(a), self._holding(a))
        return RobotState(self.time, arms, tuple(self._faults))

    def gripper_opening(self, arm: str) -> float:
        """Distance between the fingers [m]."""
        return float(self.data.qpos[self._fadr[arm]].sum())

    def cloth_speeds(self) -> np.ndarray:
        """Speed [m/s] of every cloth (flex) vertex now, shape (n,); empty without cloth.

        A sleeping vertex reads 0.
        """
        return self._rest.speeds()

    def cloth_at_rest(self) -> bool:
        """Whether the cloth has lain still with every gripper open (``robots.mujoco.rest``);
        ``skills.motions.Wait`` ends a settle on it.
        """
        return self._rest.resting

    def faults(self) -> tuple[str, ...]:
        return tuple(self._faults)

    def _gripper_closing(self, arm: str) -> bool:
        """Closed or closing: the arm may hold cloth, so it moves at the handling limits."""
        cmd = self._grippers.get(arm)
        return self._closed[arm] or (cmd is not None and cmd.close)

    def _holding(self, arm: str) -> bool:
        for h in self._hooks:
            held = h.holding(arm)
            if held is not None:
                return bool(held)
        return self._closed[arm] and self.gripper_opening(arm) > 0.002

    # ------------------------------------------------------------------ commands
    def move_joints(self, targets: Mapping[str, Sequence[float]]) -> Handle:
        """Time-synchronised Ruckig motion of the named arms to joint targets [rad]."""
        return self.motion.move_joints(targets)

    def move_poses(self, targets: Mapping[str, Pose], *, linear: bool = False) -> Handle:
        """Move the named arms' TCPs to world poses: IK seeded from the current joints, then
        a joint-space Ruckig motion, or a straight TCP line when ``linear`` (arms at rest).
        """
        return self.motion.move_poses(targets, linear=linear)

    def set_gripper(self, arm: str, close: bool) -> Handle:
        """Close (opening 0) or open (0.08 m) a gripper; done once the fingers stop."""
        why = self.motion.refusal_for(arm)
        if why:
            return failed("set_gripper", why)
        old = self._grippers.pop(arm, None)
        if old is not None:
            old.handle.finish("superseded by a new gripper command", FailureKind.SUPERSEDED)
        self.data.ctrl[self._act[arm]] = 0.0 if close else GRIPPER_MAX_OPENING
        handle = Handle(f"set_gripper({arm}, close={close})", 0.3)
        self._grippers[arm] = _GripperCommand(arm, close, self.time, handle)
        if not close and self._closed[arm]:
            self._closed[arm] = False
            for h in self._hooks:
                h.on_gripper(arm, False)
        return handle

    def stop(self) -> Handle:
        """Brake every moving arm to rest (jerk-limited); done when all stand still."""
        return self.motion.stop()

    # ------------------------------------------------------------------ time
    def spin(self, dt: float) -> None:
        """Step physics by ``dt`` [s] (whole timesteps, at least one)."""
        steps = max(1, int(round(dt / self.dt)))
        if self.realtime and self._wall_anchor is None:
            self._wall_anchor = (time.perf_counter(), self.time)
        for _ in range(steps):
            self.step()
        if self.realtime and self._wall_anchor is not None:
            wall0, sim0 = self._wall_anchor
            ahead = (self.time - sim0) - (time.perf_counter() - wall0)
            if ahead > 0:
                time.sleep(ahead)

    def step(self) -> None:
        """One physics step: write the arms' samples, ``mj_step``, advance commands, hooks.

        Simulated time waits for commands still being planned (unless ``realtime``), so a
        motion starts at the simulated time it was commanded and a seeded run repeats exactly.
        In realtime mode time runs on and the arms hold still until the plan is ready.
        """
        mj, d = self._mj, self.data
        if not self.realtime and self.motion.planning():
            self.motion.wait_planned()
        for a in ARMS:
            q, dq, _ = self.motion.sample(a)
            d.qpos[self._qadr[a]] = q
            d.qvel[self._dadr[a]] = dq
        mj.mj_step(self.model, d)
        self.motion.advance(self.dt)
        self._advance_grippers()
        self._check_physics()
        for h in self._hooks:
            h.after_step()
        self._rest.update(any(self._gripper_closing(a) for a in ARMS))

    def _advance_grippers(self) -> None:
        for arm, cmd in list(self._grippers.items()):
            cmd.handle.elapsed = self.time - cmd.start
            speed = float(np.abs(self.data.qvel[self._fdof[arm]]).sum())
            target = 0.0 if cmd.close else GRIPPER_MAX_OPENING
            near = abs(self.gripper_opening(arm) - target) < 1e-3
            if speed < _GRIPPER_SETTLE_SPEED:
                cmd.still_since = cmd.still_since if cmd.still_since is not None else self.time
            else:
                cmd.still_since = None
            settled = cmd.still_since is not None and self.time - cmd.still_since > 0.03
            elapsed = self.time - cmd.start
            if (near and settled) or (settled and elapsed > 0.1) or elapsed > _GRIPPER_TIMEOUT_S:
                del self._grippers[arm]
                cmd.handle.finish()
                if cmd.close and not self._closed[arm]:
                    self._closed[arm] = True
                    for h in self._hooks:
                        h.on_gripper(arm, True)

    def _check_physics(self) -> None:
        """Turn MuJoCo's instability warnings into faults (it resets the state on them)."""
        counts = self._warnings[self._unstable]
        if not (counts > self._warned).any():  # every step: the one check that must be cheap
            return
        for k, what in enumerate(_INSTABILITY.values()):
            if counts[k] > self._warned[k]:
                self._warned[k] = counts[k]
                fault = f"physics unstable at t={self.time:.3f} s: {what} (MuJoCo reset the state)"
                self._faults.append(fault)
                self.motion.refusal = fault
                self.motion.abort(fault)

    # ------------------------------------------------------------------ camera
    def camera(self, *, depth: bool = True, segmentation: bool = True) -> CameraFrame:
        """RGB-D (+ segmentation) from ``ego_camera``; the pose is the hand-eye calibration's.

        ``depth`` / ``segmentation`` False skip those renders (None in the frame): at 640x480
        RGB alone takes ~9 ms of the ~33 ms of a full frame.
        """
        if self._camera is None:
            self._camera = MujocoCamera(
                self.model, width=self._camera_size[0], height=self._camera_size[1]
            )
            if self._hand_eye is None:
                self._camera_pose = camera_in_world(self.model, self.data)
            else:
                self._camera_pose = load_hand_eye(self._hand_eye)
        rgb, z, seg = self._camera.render(self.data, depth=depth, segmentation=segmentation)
        return CameraFrame(rgb, z, self._camera.intrinsics, self._camera_pose, self.time, seg)

    # ------------------------------------------------------------------ recording
    def record(
        self, path: Path | str, *, fps: float = 25.0, size: tuple[int, int] | None = None
    ) -> Recorder:
        """Start recording ``ego_camera`` to an MP4 (H.264) or GIF; returns the recorder.

        ``size`` defaults to the camera frames' (and so the snapshots') resolution.
        """
        from tracer_bt.robots.mujoco.recorder import Recorder

        rec = Recorder(self.model, path, fps=fps, size=size or self._camera_size)
        self.add_hook(rec)
        return rec

    def show(self, fps: float = 30.0) -> Viewer:
        """Open MuJoCo's viewer on this robot (needs a display; RobotError otherwise)."""
        from tracer_bt.robots.mujoco.viewer import Viewer

        viewer = Viewer(self.model, self.data, fps=fps)
        self.add_hook(viewer)
        return viewer

    def close(self) -> None:
        self.motion.close()
        hooks, self._hooks = self._hooks, []
        for h in hooks:
            h.close()
        if self._camera is not None:
            self._camera.close()
            self._camera = None
