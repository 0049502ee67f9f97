"""Kinematic folds: the state a pick-and-place fold leaves, without simulating the carry.

Carrying cloth with the mocap grippers costs seconds of physics per move; a dataset of many
scene states cannot afford that on a CPU. A fold that picks the cloth at ``p`` and lays it at
``p'`` ends, to first order, as a reflection of everything beyond the perpendicular bisector
of ``p p'`` onto the other side, one layer higher, which is isometric (edge lengths kept).
:func:`fold_over` writes that state into the simulation and lets it settle briefly, so the
world's measures (the labels) read a configuration the cloth's constraints accept.

Moves of several arms in about the same direction (towel corners, shoulders to hem) fold along
one line through their mean; moves in different directions (each cuff to the centre) fold one
after the other.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

__all__ = ["fold_over", "reflect"]

LAYER = 0.006  # [m] how much higher a folded-over layer lies


def reflect(positions: np.ndarray, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """Positions (n, 3) after folding the part beyond the bisector of start -> goal (xy) over."""
    out = positions.copy()
    p, q = np.asarray(start, float)[:2], np.asarray(goal, float)[:2]
    if np.linalg.norm(q - p) < 1e-4:
        return out
    normal = (p - q) / np.linalg.norm(p - q)
    d = (out[:, :2] - (p + q) / 2) @ normal
    over = d > 0
    if not over.any() or over.all():
        return out
    out[over, :2] -= 2 * d[over, None] * normal[None]
    top_rest, top_flap = out[~over, 2].max(), out[over, 2].max()
    out[over, 2] = top_rest + LAYER + (top_flap - positions[over, 2])  # flipped: order reversed
    return out


def fold_over(
    world, data, moves: Mapping[str, tuple[np.ndarray, np.ndarray]], settle_s: float = 0.1
) -> None:
    """Apply the folds of ``moves`` (arm -> (start, goal) world) to a bound world, then settle."""
    import mujoco

    positions = world.positions()
    pairs = [(np.asarray(s, float), np.asarray(g, float)) for s, g in moves.values()]
    directions = [(g - s)[:2] / max(np.linalg.norm((g - s)[:2]), 1e-9) for s, g in pairs]
    together = len(pairs) > 1 and all(float(d @ directions[0]) > 0.9 for d in directions)
    if together:
        pairs = [(np.mean([s for s, _ in pairs], 0), np.mean([g for _, g in pairs], 0))]
    for start, goal in pairs:
        positions = reflect(positions, start, goal)
    # the world keeps vertex positions as qpos offsets from their rest bodies (World.bind)
    data.qpos[world._qadr] = positions - world._rest
    data.qvel[:] = 0.0
    mujoco.mj_forward(world.model, data)
    world.settle(None, settle_s)
