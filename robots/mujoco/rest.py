"""When the simulated cloth is at rest, and letting it sleep then.

Why: between two handlings most of a fold's simulated time passes with the cloth lying still,
yet folded layers in contact jitter above MuJoCo's sleep tolerance (1 mm/s for a few vertices),
so they never sleep and cost 3-8 ms a step (docs/performance.md, "Fold speed"). Two things
follow from knowing that the cloth is at rest:

- a settle can end (``skills.motions.Wait`` asks :meth:`MujocoRobot.cloth_at_rest`), and
- the cloth can sleep until the next grasp or contact wakes it: the sleep tolerance is raised
  while the cloth is at rest and no gripper is closed, and set back the step either changes.

"At rest" is every piece of the cloth staying within ``REST_SPEED * REST_HOLD_S`` (0.9 mm)
of where it was ``REST_HOLD_S`` ago with every gripper open: a mean speed under ``REST_SPEED``
over the window. A piece is a vertex with its mesh neighbours, its displacement their median.
Cloth that slides or creeps moves as a piece, so even a strap of six vertices counts; a vertex
popping on its own (layers in contact jitter, a few vertices faster than the rest) does not,
since its neighbours are still, and jitter moves nothing on average. A percentile of the
instantaneous speeds over the whole cloth hid a small piece: the 90th percentile let a dress's
strap (3 % of its vertices) slide on at 20 mm/s, called the cloth at rest and put it to sleep
mid-slide (docs/performance.md, "The rest rule and the dress").
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

__all__ = [
    "REST_HOLD_S",
    "REST_SPEED",
    "SLEEP_TOLERANCE",
    "ClothRest",
    "ClothVertices",
    "cloth_vertices",
]

REST_SPEED = 0.003  # [m/s] mean speed over REST_HOLD_S of every piece of the cloth
REST_HOLD_S = 0.3  # [s] of simulated time
SLEEP_TOLERANCE = 0.02  # MuJoCo's sleep_tolerance while at rest (the cell's: 0.001)
_CHECK_EVERY = 5  # steps between looks at the speeds (20 ms at the cell's 4 ms)


class ClothVertices(NamedTuple):
    """Where a model keeps its cloth vertices' state, and which vertices neighbour which.

    ``qpos`` / ``dofs`` (n, 3): ``qpos`` / ``qvel`` addresses of each vertex's x, y, z slide
    joints; ``rings`` (n, k): per vertex, the rows of itself and of its mesh neighbours, padded
    with ``n``.
    """

    qpos: np.ndarray
    dofs: np.ndarray
    rings: np.ndarray


def cloth_vertices(model: Any) -> ClothVertices:
    """The cloth vertices that move on their own 3 slide joints, and their neighbourhoods."""
    qpos, dofs, rows = [], [], {}
    for flex in range(model.nflex):
        adr, n = model.flex_vertadr[flex], model.flex_vertnum[flex]
        for local, body in enumerate(model.flex_vertbodyid[adr : adr + n]):
            if model.body_dofnum[body] == 3:
                rows[(flex, local)] = len(dofs)
                dofs.append(model.body_dofadr[body] + np.arange(3))
                jnt = model.body_jntadr[body] + np.arange(3)
                qpos.append(model.jnt_qposadr[jnt])
    rings: list[set[int]] = [{i} for i in range(len(dofs))]
    for flex in range(model.nflex):
        adr, n = model.flex_edgeadr[flex], model.flex_edgenum[flex]
        for a, b in model.flex_edge[adr : adr + n]:
            ra, rb = rows.get((flex, int(a))), rows.get((flex, int(b)))
            if ra is not None and rb is not None:
                rings[ra].add(rb)
                rings[rb].add(ra)
    width = max((len(r) for r in rings), default=1)
    padded = np.full((len(rings), width), len(rings), dtype=int)
    for i, ring in enumerate(rings):
        padded[i, : len(ring)] = sorted(ring)
    return ClothVertices(
        np.array(qpos, dtype=int).reshape(-1, 3), np.array(dofs, dtype=int).reshape(-1, 3), padded
    )


class ClothRest:
    """Tracks whether the cloth of ``model`` / ``data`` rests; raises the sleep tolerance then.

    Args:
        model: the compiled model (``opt.sleep_tolerance`` is switched in place).
        data: its data.
        vertices: the cloth's vertices (:func:`cloth_vertices`).
        sleep_tolerance: the tolerance while at rest; ``None`` keeps the cell's always (the
            rest is still tracked).
    """

    def __init__(
        self, model: Any, data: Any, vertices: ClothVertices, sleep_tolerance: float | None
    ):
        n = len(vertices.dofs)
        rings = np.asarray(vertices.rings)
        if vertices.qpos.shape != (n, 3) or rings.shape[0] != n or (n and rings.max() > n):
            raise ValueError(
                f"cloth vertices need (n, 3) qpos and dofs and one ring per vertex with rows "
                f"<= n (the padding); got qpos {vertices.qpos.shape}, dofs "
                f"{vertices.dofs.shape}, rings {rings.shape}"
            )
        self.model, self.data, self.vertices, self.rings = model, data, vertices, rings
        # piece_medians: each ring's size and its middle columns once its values are sorted
        size = (rings < n).sum(axis=1)
        self._middle = (np.arange(n), (size - 1) // 2, size // 2)
        self.base = float(model.opt.sleep_tolerance)
        self.raised = None if sleep_tolerance is None else max(float(sleep_tolerance), self.base)
        self.anchor: tuple[float, np.ndarray] | None = None  # (time, positions) of the window
        self.resting = False
        self._steps = 0

    def speeds(self) -> np.ndarray:
        """Speed [m/s] of every cloth vertex now (0 while asleep)."""
        return np.linalg.norm(self.data.qvel[self.vertices.dofs], axis=1)

    def positions(self) -> np.ndarray:
        """(n, 3) slide joint values of the cloth vertices: positions less their rest offsets."""
        return np.array(self.data.qpos[self.vertices.qpos], dtype=float)

    def piece_medians(self, values: np.ndarray) -> np.ndarray:
        """Per vertex, the median of ``values`` (n,) over it and its mesh neighbours."""
        padded = np.append(values, np.inf)[self.rings]  # the padding sorts last
        padded.sort(axis=1)  # np.nanmedian gives the same values, 10x slower (every 20 ms)
        rows, low, high = self._middle
        return 0.5 * (padded[rows, low] + padded[rows, high])

    def update(self, gripping: bool) -> None:
        """After a step: ``gripping`` is True while any gripper is closed or closing."""
        if gripping or not len(self.vertices.dofs):
            self._set(False)
            self.anchor = None
            return
        self._steps += 1
        if self._steps % _CHECK_EVERY:
            return
        now, here = float(self.data.time), self.positions()
        if self.anchor is None:
            self.anchor = (now, here)
            return
        since, there = self.anchor
        moved = self.piece_medians(np.linalg.norm(here - there, axis=1))
        if float(moved.max()) >= REST_SPEED * REST_HOLD_S:
            self.anchor = (now, here)  # moving: the window starts again
            self._set(False)
        elif now - since >= REST_HOLD_S - 1e-9:
            self.anchor = (now, here)  # a window passed still: at rest, the next one starts
            self._set(True)

    def _set(self, resting: bool) -> None:
        if resting != self.resting and self.raised is not None:
            self.model.opt.sleep_tolerance = self.raised if resting else self.base
        self.resting = resting
