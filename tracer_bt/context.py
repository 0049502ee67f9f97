"""What a running tree can reach: the robot, the providers and the journal.

The runner builds one :class:`RunContext` and hands it to every behaviour through py_trees'
``setup(context=...)``; a skill reads ``self.context.robot`` and never imports a backend.
What skills share over one run (the arms' home joints, the run folder, how many images were
written) are typed fields here, not keys of a dictionary.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tracer_bt.protocols import VLM, AffordanceModel, Robot, World

__all__ = ["RunContext"]


@dataclass
class RunContext:
    """Handles shared by all leaves of one run (any may be ``None`` when a run needs none).

    Attributes:
        robot / vlm / perception / world: the run's providers.
        journal: the run's journal (``None``: nothing is recorded).
        rng: the run's random generator (seeded from ``--seed``).
        extra: the backend settings the run was given (``--set key=value``), read-only.
        run_dir: the run folder, where skills put their images (``None``: the journal's
            folder, or no images when there is no journal either).
        home_joints: arm -> joints (6,) [rad] the arms had when the first skill that moves
            them started; skills go back there, clear of the camera (``None`` until then).
        images_written: images skills wrote to the run folder so far (their names count up).
    """

    robot: Robot | None = None
    vlm: VLM | None = None
    perception: AffordanceModel | None = None
    world: World | None = None
    journal: Any = None  # tracer_bt.journal.Journal; Any keeps this module import-light
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    extra: Mapping[str, Any] = field(default_factory=dict)
    run_dir: Path | None = None
    home_joints: dict[str, list[float]] | None = None
    images_written: int = 0

    def record(self, event: str, **data: Any) -> None:
        """Write an event to the journal when there is one (skills use this for their data)."""
        if self.journal is not None:
            self.journal.event(event, **data)
