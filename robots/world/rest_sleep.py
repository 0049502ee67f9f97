"""Let cloth that nothing holds fall asleep sooner: a raised sleep tolerance between handlings.

Why: MuJoCo's sleep makes a body at rest cost nothing until a contact, a grasp or a command
wakes it, but folded layers in contact keep jittering above the default tolerance (1 mm/s), so
after the first fold the cloth stays awake for the rest of a run (4-5 ms a step against 0.1 ms
asleep, docs/performance.md). Between two handlings (no gripper holds cloth and the last release
is ``delay_s`` old, so the laid cloth has settled) a raised tolerance lets it fall asleep; the
next grasp or contact wakes it as before. While cloth is held, and for ``delay_s`` after every
release (and after the scene starts), the cell's own tolerance applies, so carrying and laying
are simulated exactly as without it.

It is off by default (``WorldOptions.rest_sleep_tolerance = 0``): a raised tolerance freezes
cloth that still creeps below it, which changes outcomes seed by seed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import mujoco

__all__ = ["RestSleep"]


class RestSleep:
    """Switches ``model.opt.sleep_tolerance`` between the cell's value and ``tolerance``.

    Args:
        model: the compiled model (its option is changed in place, step by step).
        data: its data (for the time).
        tolerance: the raised tolerance between handlings (MuJoCo's units: velocity).
        delay_s: how long after a release (or the start) the cell's own tolerance still
            applies [s of simulated time].
    """

    def __init__(
        self, model: mujoco.MjModel, data: mujoco.MjData, tolerance: float, delay_s: float
    ):
        if tolerance <= 0.0 or delay_s < 0.0:
            raise ValueError(
                f"rest sleep needs tolerance > 0 and delay_s >= 0, got {tolerance}, {delay_s}"
            )
        self.model, self.data = model, data
        self.base = float(model.opt.sleep_tolerance)
        self.tolerance = max(float(tolerance), self.base)
        self.delay_s = float(delay_s)
        self.last_handled = float(data.time)  # the start counts as a handling: let it settle

    def update(self, holding: bool) -> float:
        """Set the tolerance for the next step; returns it. ``holding``: a gripper holds cloth."""
        now = float(self.data.time)
        if holding:
            self.last_handled = now
        resting = not holding and now - self.last_handled >= self.delay_s
        tol = self.tolerance if resting else self.base
        self.model.opt.sleep_tolerance = tol
        return tol
