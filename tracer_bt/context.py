"""What a running tree can reach: the robot, the providers and the journal.

The runner builds one :class:`RunContext` and hands it to every behaviour through py_trees'
``setup(context=...)``; a skill reads ``self.context.robot`` and never imports a backend.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tracer_bt.protocols import VLM, AffordanceModel, Robot, World

__all__ = ["RunContext"]


@dataclass
class RunContext:
    """Handles shared by all leaves of one run (any may be ``None`` when a run needs none)."""

    robot: Robot | None = None
    vlm: VLM | None = None
    perception: AffordanceModel | None = None
    world: World | None = None
    journal: Any = None  # tracer_bt.journal.Journal; Any keeps this module import-light
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    settings: dict[str, Any] = field(default_factory=dict)

    def record(self, event: str, **data: Any) -> None:
        """Write an event to the journal when there is one (skills use this for their data)."""
        if self.journal is not None:
            self.journal.event(event, **data)
