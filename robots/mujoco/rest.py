"""When the simulated cloth is at rest, and letting it sleep then.

Why: between two handlings most of a fold's simulated time passes with the cloth lying still,
yet folded layers in contact jitter above MuJoCo's sleep tolerance (1 mm/s for a few vertices),
so they never sleep and cost 3-8 ms a step (docs/performance.md, "Fold speed"). Two things
follow from knowing that the cloth is at rest:

- a settle can end (``skills.motions.Wait`` asks :meth:`MujocoRobot.cloth_at_rest`), and
- the cloth can sleep until the next grasp or contact wakes it: the sleep tolerance is raised
  while the cloth is at rest and no gripper is closed, and set back the step either changes.

"At rest" is the 90th percentile of the cloth vertices' speeds under ``REST_SPEED`` for
``REST_HOLD_S`` with every gripper open. A folded layer that still sinks moves at about
10 mm/s; layers at rest jitter at 1-2 mm/s, with a few vertices popping faster (hence a
percentile, not the maximum). Cloth that creeps is never put to sleep, unlike a tolerance
raised at a fixed time after a release (the former ``WorldOptions.rest_sleep_tolerance``,
removed, which froze creeping cloth where it stopped).
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["REST_HOLD_S", "REST_SPEED", "SLEEP_TOLERANCE", "ClothRest"]

REST_SPEED = 0.003  # [m/s] 90th percentile of the vertex speeds
REST_HOLD_S = 0.3  # [s] of simulated time under REST_SPEED
SLEEP_TOLERANCE = 0.02  # MuJoCo's sleep_tolerance while at rest (the cell's: 0.001)
_CHECK_EVERY = 5  # steps between looks at the speeds (20 ms at the cell's 4 ms)


class ClothRest:
    """Tracks whether the cloth of ``model`` / ``data`` rests; raises the sleep tolerance then.

    Args:
        model: the compiled model (``opt.sleep_tolerance`` is switched in place).
        data: its data.
        dofs: (n, 3) dof addresses of the cloth vertices (``qvel`` rows).
        sleep_tolerance: the tolerance while at rest; ``None`` keeps the cell's always (the
            rest is still tracked).
    """

    def __init__(self, model: Any, data: Any, dofs: np.ndarray, sleep_tolerance: float | None):
        self.model, self.data, self.dofs = model, data, dofs
        self.base = float(model.opt.sleep_tolerance)
        self.raised = None if sleep_tolerance is None else max(float(sleep_tolerance), self.base)
        self.quiet_since: float | None = None
        self.resting = False
        self._steps = 0

    def speeds(self) -> np.ndarray:
        """Speed [m/s] of every cloth vertex now (0 while asleep)."""
        return np.linalg.norm(self.data.qvel[self.dofs], axis=1)

    def update(self, gripping: bool) -> None:
        """After a step: ``gripping`` is True while any gripper is closed or closing."""
        if gripping or not len(self.dofs):
            self._set(False)
            self.quiet_since = None
            return
        self._steps += 1
        if self._steps % _CHECK_EVERY:
            return
        now = float(self.data.time)
        if float(np.percentile(self.speeds(), 90)) >= REST_SPEED:
            self.quiet_since = None
        elif self.quiet_since is None:
            self.quiet_since = now
        self._set(self.quiet_since is not None and now - self.quiet_since >= REST_HOLD_S - 1e-9)

    def _set(self, resting: bool) -> None:
        if resting != self.resting and self.raised is not None:
            self.model.opt.sleep_tolerance = self.raised if resting else self.base
        self.resting = resting
