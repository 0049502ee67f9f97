"""``--perception oracle``: ground-truth affordance heatmaps from the simulator.

The upper bound of the skill pipeline: the same seam as the learned model
(:class:`tracer_bt.protocols.AffordanceModel`), answered by the simulated world's own GT soft
heatmap for the frame (occlusion-aware, computed by ``World.affordance_map``). A fold that fails
with the oracle fails in the skills or the tree, not in perception.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from tracer_bt.errors import PerceptionError, did_you_mean
from tracer_bt.protocols import CameraFrame
from tracer_bt.vocabulary import AFFORDANCES

__all__ = ["OracleAffordance"]


class OracleAffordance:
    """GT heatmaps of a simulated session's world; ``factory(session)`` of the provider seam."""

    SETTINGS: ClassVar[dict[str, type]] = {}  # reads no --set (tracer_bt.run_settings)

    def __init__(self, session: object):
        world = getattr(session, "world", None)
        if world is None:
            raise PerceptionError(
                "perception 'oracle' needs a simulated world (GT heatmaps); this session has none "
                "(use --backend mujoco, or --perception learned on a real robot)"
            )
        self.world = world

    def predict(
        self, frame: CameraFrame, affordance: str, object_name: str | None = None
    ) -> np.ndarray:
        """GT heatmap (H, W) float32 in [0, 1] of ``affordance`` in ``frame``.

        ``object_name`` is ignored: the world knows what it holds.

        Raises:
            PerceptionError: ``affordance`` is not one of the 15 (with "did you mean").
        """
        if affordance not in AFFORDANCES:
            hint = did_you_mean(affordance, AFFORDANCES)
            raise PerceptionError(
                f"unknown affordance {affordance!r}{'; ' + hint if hint else ''} "
                f"(choose from: {', '.join(AFFORDANCES)})"
            )
        heat = np.asarray(self.world.affordance_map(frame, affordance), dtype=np.float32)
        expected = frame.depth.shape
        if heat.shape != expected:
            raise PerceptionError(
                f"oracle heatmap for {affordance!r} has shape {heat.shape}, frame is {expected}"
            )
        return np.clip(heat, 0.0, 1.0)
