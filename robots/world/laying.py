"""The laying path of a fold: the grasped edge travels on an arc over the fold line.

Lifting the edge straight up, carrying it over and lowering it straight down drags the layer
below along (the hanging cloth slides over it) and drops the edge in a heap. A folded sheet's
edge moves on a half circle about the fold line; the path below follows that arc: it lifts
while moving forward, passes over the fold line at the top and lowers while still moving
forward, so the cloth is laid down from the fold line outwards. Shared by the pick-and-place
skill (``tracer_bt.skills.motions``) and the scripted folds (``robots.world.scripted``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["lay_path"]


def lay_path(
    start: np.ndarray,
    goal: np.ndarray,
    height: float | None = None,
    points: int = 12,
    rise: float = 0.3,
) -> np.ndarray:
    """Waypoints (points + 1, 3) [m] from ``start`` to ``goal`` along a half ellipse.

    Args:
        start: where the edge is grasped (3,) [m].
        goal: where it is laid (3,) [m].
        height: the arc's top above the straight line [m]; default ``rise`` times the
            horizontal distance.
        points: segments of the arc.
        rise: the default height / reach. 0.5 is the half circle of a stiff sheet's edge; a
            limp cloth hangs below its edge, and a lower arc (0.3, tuned on scripted towel and
            T-shirt folds) lays it without lifting the layer below.

    Returns:
        The waypoints, ``start`` first and ``goal`` last.
    """
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    reach = float(np.linalg.norm((goal - start)[:2]))
    top = rise * reach if height is None else height
    theta = np.linspace(0.0, np.pi, points + 1)
    along = (0.5 - 0.5 * np.cos(theta))[:, None]
    path = start + along * (goal - start)
    path[:, 2] += top * np.sin(theta)
    return path
