"""States the robot itself makes, for the vision backend's training: the frames a run asks about.

Rendered scenes (scenes.py) fold cloth kinematically or with mocap grippers; the folds the
dual-arm cell's grippers make look otherwise (a fold that passes the measure is rarely what a
carried fold in the test cell gives). ``tracer-bt run TREE --vlm oracle --set
vlm_record=DIR`` keeps every frame the tree asks about (one state per distinct observation,
subsampled to the working width as the backend sees it), with the truth of every topic at
that moment (what the oracle answers) and the arms' capsules from the joint state (the
backend paints them out the same way), in ``DIR/<object>-<seed>.npz``, the format of
``vision_data`` folders: ``vision_train --data DIR`` reads it as it is.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

from tracer_bt.protocols import VLMQuery
from tracer_bt.tacot.asking import observation_digest

__all__ = ["AskRecorder"]


class AskRecorder:
    """Saves the frame of each new observation a run asks about, with its truths."""

    def __init__(self, folder: Path | str, session: Any):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.session = session
        self.world = session.world
        seed = int(getattr(session, "seed", 0))
        self.path = self.folder / f"{self.world.object_name}-{seed:04d}.npz"
        self.seed = seed
        self.states: list = []
        self._digests: set[str] = set()
        self._lock = threading.Lock()

    def record(self, query: VLMQuery) -> bool:
        """Keep ``query``'s frame if it is a new observation (True); the file is rewritten, so
        a run stopped half-way keeps what it asked about so far.
        """
        from tracer_bt.perception.vlm.scenes import SceneState, truths
        from tracer_bt.perception.vlm.vision import robot_capsules
        from tracer_bt.perception.vlm.vision_data import save_states
        from tracer_bt.perception.vlm.vision_features import subsample

        if query.frame is None or query.frame.depth is None:
            return False
        digest = observation_digest(query)
        with self._lock:
            if digest in self._digests:
                return False
            self._digests.add(digest)
            state = SceneState(
                self.world.object_name,
                self.seed,
                str(getattr(self.session, "texture", "")),
                f"ask {query.topic} {len(self.states)}",
                subsample(query.frame),
                truths(self.world),
                {},
                tuple(robot_capsules(getattr(self.session, "robot", None))),
            )
            self.states.append(state)
            save_states(self.states, self.path, halve=False)
        return True
