"""Forward and inverse kinematics of each arm with Pinocchio, from the cell's MJCF.

Each arm gets a reduced Pinocchio model (its six joints; the other arm and the fingers locked),
so FK and Jacobians are 6-DoF and in the world frame. IK is damped least squares on the SE(3)
error, clamped to the joint limits, seeded from the current joints and then from a few fixed
seeds; it either returns joints whose TCP pose is within tolerance or raises ``IKError`` with
the reason (``unreachable``, ``limits``, ``singular``) - never a wrong pose.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from tracer_bt.robots.limits import JointLimits, arm_limits
from tracer_bt.robots.models import ARMS, CELL_XML, arm_joint_names, check_arm, tcp_site

from tracer_bt.errors import RobotError
from tracer_bt.failures import FailureKind
from tracer_bt.geometry import Pose

__all__ = [
    "IK_KINDS",
    "ArmKinematics",
    "IKError",
    "IKResult",
    "arm_kinematics",
    "top_down_pose",
]

REACH_M = 0.444 + float(np.hypot(0.110, 0.470)) + float(np.hypot(0.101 + 0.14, 0.080))
_SHOULDER_HEIGHT_M = 0.265


#: IK reasons and the failure kind each one is.
IK_KINDS = {
    "unreachable": FailureKind.UNREACHABLE,
    "limits": FailureKind.LIMIT,
    "singular": FailureKind.SINGULAR,
}


class IKError(RobotError):
    """IK found no joints for a pose; ``reason`` is ``unreachable``, ``limits`` or ``singular``
    and ``kind`` the matching :class:`~tracer_bt.failures.FailureKind`.
    """

    def __init__(self, message: str, reason: str, result: IKResult | None = None):
        super().__init__(message, IK_KINDS[reason])
        self.reason = reason
        self.result = result


@dataclass(frozen=True)
class IKResult:
    """Joints (6,) [rad] and the remaining TCP error: position [m], rotation [rad]."""

    q: np.ndarray
    position_error: float
    rotation_error: float
    iterations: int


def top_down_pose(point_in_world: np.ndarray, yaw_rad: float) -> Pose:
    """TCP pose for a top-down grasp at a world point.

    The TCP z axis points down (-z world); its x axis is at ``yaw_rad`` about world z from
    world x, so the fingers (which close along TCP y) close across that direction.
    """
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    rotation = np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])
    from tracer_bt.geometry import matrix_to_quat

    return Pose(np.asarray(point_in_world, dtype=float), matrix_to_quat(rotation))


class ArmKinematics:
    """FK/IK of one arm; every pose is the TCP site in the world frame."""

    def __init__(self, arm: str, model_xml: str = str(CELL_XML)):
        import pinocchio as pin

        self._pin = pin
        self.arm = check_arm(arm)
        full = pin.buildModelFromMJCF(model_xml)
        keep = set(arm_joint_names(arm))
        lock = [full.getJointId(n) for n in full.names[1:] if n not in keep]
        self.model = pin.buildReducedModel(full, lock, pin.neutral(full))
        names = tuple(self.model.names[1:])
        if names != arm_joint_names(arm):
            raise RobotError(f"{model_xml}: arm {arm} joints are {names}")
        self.data = self.model.createData()
        self.frame_id = self.model.getFrameId(tcp_site(arm))
        self.limits: JointLimits = arm_limits(arm)
        self.base_in_world = np.array([0.0, 0.33 if arm == "left" else -0.33, 0.0])
        self._seeds = _seeds(arm)

    # ------------------------------------------------------------------ FK
    def fk(self, q: np.ndarray) -> Pose:
        """TCP pose in world for joints ``q`` (6,) [rad]."""
        pin = self._pin
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        m = self.data.oMf[self.frame_id]
        return Pose.from_matrix(m.homogeneous)

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """TCP Jacobian (6, 6) in the world-aligned frame at the TCP: rows (v [m/s], w [rad/s])."""
        pin = self._pin
        return pin.computeFrameJacobian(
            self.model,
            self.data,
            np.asarray(q, dtype=float),
            self.frame_id,
            pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
        )

    # ------------------------------------------------------------------ IK
    def solve(
        self,
        target: Pose,
        seed: np.ndarray | None = None,
        *,
        position_tol: float = 1e-5,
        rotation_tol: float = 1e-4,
        max_iterations: int = 100,
    ) -> IKResult:
        """Joints (6,) reaching ``target`` (TCP in world), the nearest found to ``seed``.

        Raises:
            IKError: with ``reason`` unreachable (too far or no solution found), limits
                (a solution exists only outside the joint limits) or singular.
        """
        pin = self._pin
        goal = pin.SE3(target.rotation, target.position)
        far = self._too_far(target.position)
        if far:
            raise IKError(far, "unreachable")
        seeds = ([np.asarray(seed, dtype=float)] if seed is not None else []) + self._seeds
        best: IKResult | None = None
        for s in seeds:
            r = self._dls(goal, s, max_iterations, position_tol, rotation_tol, clamp=True)
            if r.position_error <= position_tol and r.rotation_error <= rotation_tol:
                return IKResult(_nearest_equivalent(r.q, seed, self.limits), *_rest(r))
            if (
                best is None
                or r.position_error + r.rotation_error < best.position_error + best.rotation_error
            ):
                best = r
        assert best is not None
        where = f"{self.arm} TCP to {np.round(target.position, 4).tolist()}"
        free = self._dls(goal, seeds[0], max_iterations, position_tol, rotation_tol, clamp=False)
        if free.position_error <= position_tol and free.rotation_error <= rotation_tol:
            raise IKError(
                f"IK: {where} needs joints outside the limits "
                f"({np.round(np.degrees(free.q), 1).tolist()} deg)",
                "limits",
                best,
            )
        sigma = np.linalg.svd(self.jacobian(best.q), compute_uv=False)[-1]
        if sigma < 1e-3:
            raise IKError(
                f"IK: {where} ends at a singularity (min singular value {sigma:.1e})",
                "singular",
                best,
            )
        raise IKError(
            f"IK: {where} unreachable with this orientation (best error "
            f"{best.position_error * 1e3:.1f} mm, {np.degrees(best.rotation_error):.1f} deg)",
            "unreachable",
            best,
        )

    def _too_far(self, p: np.ndarray) -> str:
        shoulder = self.base_in_world + np.array([0.0, 0.0, _SHOULDER_HEIGHT_M])
        d = float(np.linalg.norm(np.asarray(p) - shoulder))
        if d > REACH_M:
            return (
                f"IK: {self.arm} TCP target {np.round(p, 3).tolist()} is {d:.3f} m from the "
                f"shoulder; the arm reaches {REACH_M:.3f} m"
            )
        return ""

    def _dls(self, goal, q0: np.ndarray, iters: int, ptol: float, rtol: float, *, clamp: bool):
        pin, model, data, fid = self._pin, self.model, self.data, self.frame_id
        lo, hi = self.limits.lower, self.limits.upper
        q = np.clip(q0, lo, hi) if clamp else q0.copy()
        history: list[float] = []
        for it in range(1, iters + 1):
            pin.framesForwardKinematics(model, data, q)
            current = data.oMf[fid]
            err_local = pin.log6(current.actInv(goal)).vector  # (v, w) in the TCP frame
            perr, rerr = _norm(err_local[:3]), _norm(err_local[3:])
            if perr <= ptol and rerr <= rtol:
                return IKResult(q, perr, rerr, it)
            # Stalled (stuck on a limit or in a local minimum): give the next seed a chance.
            history.append(perr + 0.1 * rerr)
            if it > 20 and history[-1] > 0.9 * history[-11]:
                return IKResult(q, perr, rerr, it)
            jac = pin.computeFrameJacobian(model, data, q, fid, pin.ReferenceFrame.LOCAL)
            jac = pin.Jlog6(current.actInv(goal).inverse()) @ jac
            dq = jac.T @ np.linalg.solve(jac @ jac.T + _DAMPING, err_local)
            n = _norm(dq)
            if n > 0.5:
                dq *= 0.5 / n
            q = q + dq
            q = _wrap(q)
            if clamp:
                q = np.clip(q, lo, hi)
        pin.framesForwardKinematics(model, data, q)
        err_local = pin.log6(data.oMf[fid].actInv(goal)).vector
        return IKResult(
            q, float(np.linalg.norm(err_local[:3])), float(np.linalg.norm(err_local[3:])), iters
        )


_DAMPING = 1e-4 * np.eye(6)  # the damped least squares' damping


def _norm(v: np.ndarray) -> float:
    """``np.linalg.norm`` of a real vector with the same arithmetic (its ``sqrt(v.dot(v))``)
    but without its dispatch: a linear move solves IK at every 4 ms sample, ~100k norms a fold.
    """
    return math.sqrt(v.dot(v))


def _rest(r: IKResult) -> tuple[float, float, int]:
    return r.position_error, r.rotation_error, r.iterations


def _wrap(q: np.ndarray) -> np.ndarray:
    """Angles into (-pi, pi] except joint 3 (range -225..85 deg), kept as is."""
    w = (q + np.pi) % (2 * np.pi) - np.pi
    w[2] = q[2]
    return w


_TURNS = np.array([[-1], [0], [1]]) * 2 * np.pi


def _nearest_equivalent(q: np.ndarray, seed: np.ndarray | None, limits: JointLimits) -> np.ndarray:
    """Per joint, the value q + 2*pi*k inside the limits that is nearest to the seed."""
    if seed is None:
        return q
    options = q + _TURNS  # (3, n): q - 2 pi, q, q + 2 pi per joint
    inside = (limits.lower - 1e-9 <= options) & (options <= limits.upper + 1e-9)
    gap = np.where(inside, np.abs(options - seed), np.inf)
    return options[np.argmin(gap, axis=0), np.arange(len(q))]  # ties: the first, as min()


def _seeds(arm: str) -> list[np.ndarray]:
    """Fixed restart seeds: wrist-down postures fanned over the base angle (both elbows)."""
    sign = -1.0 if arm == "left" else 1.0
    seeds = []
    for j1 in (0.0, sign * 0.6, -sign * 0.5, sign * 1.2):
        for j2, j3 in ((0.35, -0.55), (0.9, -0.3), (-0.2, -1.0)):
            seeds.append(np.array([j1, j2, j3, 0.0, np.pi / 2 - j2 - j3, 0.0]))
    return seeds


@functools.cache
def arm_kinematics(arm: str) -> ArmKinematics:
    """The shared kinematics of ``arm`` (built once per process)."""
    return ArmKinematics(arm)


__all__ += ["REACH_M", "ARMS"]
