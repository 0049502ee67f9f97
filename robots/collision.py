"""Arm-arm and arm-table clearance of planned motions, with capsules from the cell's MJCF.

MuJoCo does not stop the arms (they are kinematic; the ABB controllers would stop them only
with a collision fault), so the planner checks every motion before it runs: each arm's links
and gripper are capsules (the MJCF's capsule geoms, boxes as the capsule around them, fingers
at full opening), placed by Pinocchio FK; a motion is refused if, at any sample, a capsule of
one arm touches (or comes closer than ``clearance_m`` to) one of the other arm, or a capsule
dips below the table top (z = 0) over the table. Read with ElementTree: no MuJoCo import.
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tracer_bt.robots.kinematics import arm_kinematics
from tracer_bt.robots.models import ARMS, CELL_XML, check_arm

from tracer_bt.failures import TABLE_PART, Failure, FailureKind

__all__ = ["Capsule", "CollisionChecker", "arm_capsules", "segment_distances"]

_TABLE_X = (0.10, 1.00)  # table top extent [m] (docs/contracts.md)
_TABLE_Y = (-0.60, 0.60)
_CHECKED_BODIES = (
    "link_2",
    "link_3",
    "link_4",
    "link_5",
    "link_6",
    "gripper",
    "finger_a",
    "finger_b",
)


@dataclass(frozen=True)
class Capsule:
    """A segment p0-p1 [m] in the frame of body ``body``, swept by a sphere of ``radius`` [m]."""

    body: str
    p0: np.ndarray
    p1: np.ndarray
    radius: float
    name: str


def _floats(text: str | None, n: int) -> np.ndarray:
    return np.array([float(x) for x in (text or "").split()][:n] or [0.0] * n)


def _quat_matrix(text: str | None) -> np.ndarray:
    from tracer_bt.geometry import quat_to_matrix

    return quat_to_matrix(_floats(text, 4)) if text else np.eye(3)


@functools.cache
def arm_capsules(arm: str, model_xml: Path = CELL_XML) -> tuple[Capsule, ...]:
    """The capsules of ``arm`` (links 2-6, palm, both fingers at full opening)."""
    check_arm(arm)
    root = ET.parse(model_xml).getroot()
    out = []
    for body in root.iter("body"):
        name = body.get("name", "")
        if not any(name == f"{arm}_{b}" for b in _CHECKED_BODIES):
            continue
        offset = np.zeros(3)
        joint = body.find("joint")
        if joint is not None and joint.get("type") == "slide":  # a finger: fully open
            offset = _floats(joint.get("axis"), 3) * float(joint.get("range", "0 0").split()[1])
        for g in body.findall("geom"):
            if g.get("contype") == "0" and g.get("type") == "box":
                continue  # visual-only boxes (none on the arm today)
            kind = g.get("type", "sphere")
            if kind in ("capsule", "cylinder") and g.get("fromto"):
                ft = _floats(g.get("fromto"), 6)
                r = float(g.get("size", "0").split()[0])
                out.append(Capsule(name, ft[:3] + offset, ft[3:] + offset, r, g.get("name", "")))
            elif kind == "box":
                half = _floats(g.get("size"), 3)
                center = _floats(g.get("pos"), 3) + offset
                rot = _quat_matrix(g.get("quat"))
                k = int(np.argmax(half))
                r = float(np.linalg.norm(np.delete(half, k)))
                axis = rot[:, k] * max(half[k] - r, 0.0)
                out.append(Capsule(name, center - axis, center + axis, r, g.get("name", "")))
    return tuple(out)


def segment_distances(a0, a1, b0, b1) -> np.ndarray:
    """Closest distances (..., N, M) between segments a (..., N, 3) and b (..., M, 3) [m].

    Leading dimensions (e.g. time samples) broadcast, so a whole motion is one call.
    """
    a0, a1, b0, b1 = (np.asarray(x, dtype=float) for x in (a0, a1, b0, b1))
    d1 = (a1 - a0)[..., :, None, :]
    d2 = (b1 - b0)[..., None, :, :]
    r = a0[..., :, None, :] - b0[..., None, :, :]
    a = np.sum(d1 * d1, -1)
    e = np.sum(d2 * d2, -1)
    f = np.sum(d2 * r, -1)
    c = np.sum(d1 * r, -1)
    b = np.sum(d1 * d2, -1)
    eps = 1e-12
    safe_a, safe_e = np.maximum(a, eps), np.maximum(e, eps)
    denom = a * e - b * b
    # Ericson, Real-Time Collision Detection 5.1.9, vectorised; degenerate segments are points.
    s = np.where(denom > eps, np.clip((b * f - c * e) / np.maximum(denom, eps), 0, 1), 0.0)
    t = (b * s + f) / safe_e
    s = np.where(
        t < 0, np.clip(-c / safe_a, 0, 1), np.where(t > 1, np.clip((b - c) / safe_a, 0, 1), s)
    )
    t = np.clip(t, 0, 1)
    point_b = e <= eps
    s = np.where(point_b, np.clip(-c / safe_a, 0, 1), s)
    t = np.where(point_b, 0.0, t)
    point_a = a <= eps
    s = np.where(point_a, 0.0, s)
    t = np.where(point_a, np.clip(f / safe_e, 0, 1), t)
    t = np.where(point_a & point_b, 0.0, t)
    p = a0[..., :, None, :] + d1 * s[..., None]
    q = b0[..., None, :, :] + d2 * t[..., None]
    return np.linalg.norm(p - q, axis=-1)


class CollisionChecker:
    """Clearance of arm configurations and of whole motions."""

    def __init__(self, clearance_m: float = 0.0, table_clearance_m: float = 0.0):
        """Args: clearance_m: extra gap required between the arms' capsules [m] (the capsules
        already enclose the geoms: a box's capsule is up to 14 mm wider than the palm);
        table_clearance_m: height above the table top every capsule must keep [m].
        """
        self.clearance_m = clearance_m
        self.table_clearance_m = table_clearance_m
        self._caps = {a: arm_capsules(a) for a in ARMS}
        self._kin = {a: arm_kinematics(a) for a in ARMS}
        import pinocchio as pin

        body = pin.FrameType.BODY  # finger joints share their body's name
        self._frames: dict[str, list[int]] = {}
        self._which: dict[str, np.ndarray] = {}
        self._ends: dict[str, np.ndarray] = {}
        for a in ARMS:
            ids = [self._kin[a].model.getFrameId(c.body, body) for c in self._caps[a]]
            unique = sorted(set(ids))
            self._frames[a] = unique
            self._which[a] = np.array([unique.index(i) for i in ids])
            # (n, 2, 4) homogeneous end points in their body frames
            self._ends[a] = np.array([[[*c.p0, 1.0], [*c.p1, 1.0]] for c in self._caps[a]])
        self._radii = {a: np.array([c.radius for c in self._caps[a]]) for a in ARMS}

    def capsules_in_world(self, arm: str, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Segment end points (..., n, 3) twice in world for joints ``q`` (..., 6)."""
        import pinocchio as pin

        k = self._kin[arm]
        qs = np.atleast_2d(np.asarray(q, dtype=float))
        frames = np.empty((len(qs), len(self._frames[arm]), 4, 4))
        for i, qi in enumerate(qs):
            pin.framesForwardKinematics(k.model, k.data, qi)
            frames[i] = [k.data.oMf[f].homogeneous for f in self._frames[arm]]
        world = np.einsum("tnij,nkj->tnki", frames[:, self._which[arm]], self._ends[arm])
        p0, p1 = world[..., 0, :3], world[..., 1, :3]
        return (p0[0], p1[0]) if np.ndim(q) == 1 else (p0, p1)

    def problem(self, q: Mapping[str, np.ndarray]) -> Failure | None:
        """Why a configuration of the named arms collides (``None`` when clear)."""
        return self.problems({a: np.atleast_2d(v) for a, v in q.items()})[0]

    def problems(self, qs: Mapping[str, np.ndarray]) -> list[Failure | None]:
        """Per sample of joint trajectories {arm: (T, 6)}, why it collides (``None`` when clear).

        Each failure is of kind ``collision`` and names the two parts: two capsules, or a
        capsule and ``TABLE_PART``.
        """
        ends = {a: self.capsules_in_world(a, v) for a, v in qs.items()}
        count = len(next(iter(qs.values())))
        why: list[Failure | None] = [None] * count
        for a, (p0, p1) in ends.items():
            low = np.minimum(p0[..., 2], p1[..., 2]) - self._radii[a]  # (T, n)
            xy = np.where((p0[..., 2] <= p1[..., 2])[..., None], p0[..., :2], p1[..., :2])
            over = (xy[..., 0] >= _TABLE_X[0]) & (xy[..., 0] <= _TABLE_X[1])
            over &= (xy[..., 1] >= _TABLE_Y[0]) & (xy[..., 1] <= _TABLE_Y[1])
            hit = over & (low < self.table_clearance_m - 1e-9)
            for k in np.nonzero(hit.any(axis=1))[0]:
                i = int(np.argmax(hit[k]))
                part = self._caps[a][i].name
                why[k] = why[k] or Failure(
                    FailureKind.COLLISION,
                    f"{part} would go below the table top (z = {low[k, i]:.3f} m)",
                    (part, TABLE_PART),
                )
        if len(ends) == 2:
            (pl0, pl1), (pr0, pr1) = ends["left"], ends["right"]
            gap = segment_distances(pl0, pl1, pr0, pr1) - self._radii["left"][:, None]
            gap -= self._radii["right"][None, :]  # (T, n, m)
            closest = gap.reshape(count, -1).min(axis=1)
            for k in np.nonzero(closest < self.clearance_m)[0]:
                i, j = np.unravel_index(int(np.argmin(gap[k])), gap[k].shape)
                left, right = self._caps["left"][i].name, self._caps["right"][j].name
                why[k] = why[k] or Failure(
                    FailureKind.COLLISION,
                    f"{left} and {right} would come within "
                    f"{max(gap[k, i, j], 0.0) * 1000:.0f} mm (clearance "
                    f"{self.clearance_m * 1000:.0f} mm)",
                    (left, right),
                )
        return why

    def motion_problem(
        self, sample: Callable[[float], Mapping[str, np.ndarray]], duration: float, dt: float = 0.02
    ) -> Failure | None:
        """First collision along a motion given as ``t -> {arm: q}`` on [0, duration] [s].

        A motion that starts in collision may leave it: samples count only once clear.
        """
        times = np.append(np.arange(0.0, duration, dt), duration)
        rows = [sample(float(t)) for t in times]
        why = self.problems({a: np.array([r[a] for r in rows]) for a in rows[0]})
        clear = False
        for t, w in zip(times, why):
            if w is not None and clear:
                return Failure(w.kind, f"{w.message} at t = {t:.2f} s of the motion", w.parts)
            clear = clear or w is None
        if clear:
            return None
        first = why[0]
        assert first is not None
        return Failure(first.kind, f"{first.message} for the whole motion", first.parts)
