"""Grasping cloth: a closing gripper attaches the nearest vertices, opening releases them.

Each gripper owns ``GRASP_SLOTS`` pre-declared ``connect`` equalities (MuJoCo cannot add
equalities after compile). On close, the up-to-``vertices`` cloth vertices within ``radius`` of
the TCP are attached: the slot is retargeted to the vertex body (``eq_obj2id``) with anchors that
keep the current offset (no jump), and activated. Nothing within reach means a missed grasp.
A grasp can slip, so the trees' feedback loops are exercised: with ``slip_probability`` (drawn
per grasp from the scene's generator) it lets go after a random hold time, and it always lets
go when the pull on the cloth exceeds ``slip_force`` [N]. A missed grasp and a slip are failures
(:attr:`GraspEvent.failure`: kinds ``grasp_missed`` and ``grasp_lost``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import TYPE_CHECKING

import numpy as np
from tracer_bt.robots.world.build import ARMS, BuiltObject

from tracer_bt.failures import Failure, FailureKind

if TYPE_CHECKING:
    import mujoco

__all__ = ["GraspEvent", "GraspEventKind", "GraspOptions", "Grasper"]


@dataclass(frozen=True)
class GraspOptions:
    """Grasp model: reach radius [m], vertices held, slip chance per grasp and pull limit [N]."""

    radius: float = 0.03
    vertices: int = 3
    slip_probability: float = 0.0
    slip_delay: tuple[float, float] = (0.3, 2.0)  # [s] hold time before a drawn slip
    slip_force: float | None = 25.0


class GraspEventKind(StrEnum):
    """What happened to a gripper."""

    GRASPED = "grasped"
    MISSED = "missed"
    RELEASED = "released"
    SLIPPED = "slipped"


#: The failure each event kind is (the others are none).
_FAILURES = {
    GraspEventKind.MISSED: FailureKind.GRASP_MISSED,
    GraspEventKind.SLIPPED: FailureKind.GRASP_LOST,
}


@dataclass(frozen=True)
class GraspEvent:
    """What happened to a gripper (``kind``), when [s], which vertices, and why (``detail``)."""

    arm: str
    kind: GraspEventKind
    time: float
    vertices: tuple[int, ...] = ()
    detail: str = ""

    @property
    def failure(self) -> Failure | None:
        """A miss (``grasp_missed``) or a slip (``grasp_lost``) as a failure of the arm."""
        kind = _FAILURES.get(self.kind)
        if kind is None:
            return None
        return Failure(kind, f"{self.arm} grasp {self.kind}: {self.detail}", (self.arm,))


@dataclass
class _Hold:
    vertices: list[int] = field(default_factory=list)
    slip_at: float | None = None


class Grasper:
    """Attach / release / slip of cloth vertices to the two grippers of a bound model."""

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        built: BuiltObject,
        vertex_bodies: np.ndarray,
        positions,
        options: GraspOptions,
        rng: np.random.Generator,
    ):
        import mujoco

        self.model, self.data, self.options, self.rng = model, data, options, rng
        self._positions = positions  # callable -> (n, 3) current vertex positions [m]
        self._vertex_bodies = vertex_bodies
        self._eq = {
            arm: [
                mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, n)
                for n in built.grasp_equalities[arm]
            ]
            for arm in ARMS
        }
        self._eq_mask = {arm: np.zeros(model.neq, dtype=bool) for arm in ARMS}  # pull_force
        for arm in ARMS:
            self._eq_mask[arm][self._eq[arm]] = True
        self._body = {
            arm: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"{arm}_gripper")
            for arm in ARMS
        }
        self._site = {
            arm: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{arm}_tcp") for arm in ARMS
        }
        self._holds = {arm: _Hold() for arm in ARMS}
        self.events: list[GraspEvent] = []

    def holding(self, arm: str) -> tuple[int, ...]:
        """Vertex indices the arm holds now (empty when it holds nothing)."""
        return tuple(self._holds[arm].vertices)

    def tcp_position(self, arm: str) -> np.ndarray:
        """World position (3,) [m] of the arm's TCP site (the gripper body if it has none)."""
        import mujoco

        mujoco.mj_kinematics(self.model, self.data)
        if self._site[arm] >= 0:
            return self.data.site_xpos[self._site[arm]].copy()
        return self.data.xpos[self._body[arm]].copy()

    def close(self, arm: str) -> GraspEvent:
        """Attach the nearest vertices within reach of the TCP; a miss attaches nothing."""
        if self._holds[arm].vertices:
            return GraspEvent(
                arm, GraspEventKind.GRASPED, float(self.data.time), self.holding(arm), "already"
            )
        tcp = self.tcp_position(arm)
        pos = self._positions()
        dist = np.linalg.norm(pos - tcp, axis=1)
        held = {v for other in ARMS for v in self._holds[other].vertices}
        order = [
            int(i)
            for i in np.argsort(dist)
            if dist[i] <= self.options.radius and int(i) not in held
        ]
        chosen = order[: min(self.options.vertices, len(self._eq[arm]))]
        if not chosen:
            event = GraspEvent(
                arm,
                GraspEventKind.MISSED,
                float(self.data.time),
                detail=f"nearest vertex {dist.min():.3f} m > {self.options.radius} m",
            )
            self.events.append(event)
            return event
        body = self._body[arm]
        rot, origin = self.data.xmat[body].reshape(3, 3), self.data.xpos[body]
        for eq, v in zip(self._eq[arm], chosen):
            self.model.eq_obj2id[eq] = int(self._vertex_bodies[v])
            self.model.eq_data[eq, :] = 0.0
            self.model.eq_data[eq, 0:3] = rot.T @ (pos[v] - origin)  # anchor in the gripper
            self.data.eq_active[eq] = 1
        hold = self._holds[arm]
        hold.vertices = chosen
        if self.rng.random() < self.options.slip_probability:
            hold.slip_at = float(self.data.time + self.rng.uniform(*self.options.slip_delay))
        event = GraspEvent(arm, GraspEventKind.GRASPED, float(self.data.time), tuple(chosen))
        self.events.append(event)
        return event

    def open(
        self, arm: str, kind: GraspEventKind = GraspEventKind.RELEASED, detail: str = ""
    ) -> GraspEvent | None:
        """Release whatever the arm holds."""
        hold = self._holds[arm]
        if not hold.vertices:
            return None
        for eq in self._eq[arm]:
            self.data.eq_active[eq] = 0
        event = GraspEvent(arm, kind, float(self.data.time), tuple(hold.vertices), detail)
        self._holds[arm] = _Hold()
        self.events.append(event)
        return event

    def pull_force(self, arm: str) -> float:
        """Magnitude [N] of the equality constraint force holding the cloth to the arm."""
        d = self.data
        ne = int(d.ne)  # equality rows come first in MuJoCo's constraint ordering
        rows = self._eq_mask[arm][d.efc_id[:ne]]  # every step while holding: no np.isin
        if not rows.any():
            return 0.0
        return float(np.linalg.norm(d.efc_force[:ne][rows]))

    def after_step(self) -> None:
        """Apply drawn slips and the pull limit."""
        for arm in ARMS:
            hold = self._holds[arm]
            if not hold.vertices:
                continue
            if hold.slip_at is not None and self.data.time >= hold.slip_at:
                self.open(arm, GraspEventKind.SLIPPED, "drawn slip")
            elif self.options.slip_force is not None:
                force = self.pull_force(arm)
                if force > self.options.slip_force:
                    why = f"pull {force:.1f} N > {self.options.slip_force} N"
                    self.open(arm, GraspEventKind.SLIPPED, why)
