"""``--vlm vision``, the offline default: every question of the universal tree from RGB-D alone.

No GPU, no server, no simulator state: the frame's depth, intrinsics and hand-eye pose become a
top-down height map of the object (vision_features.py, the mask from
:mod:`tracer_bt.perception.mask`), and a small CNN trained on the world's renders
(vision_model.py, vision_train.py) answers every topic in one forward pass. Colour is never
read, so a texture the network never saw cannot mislead it.

The frame's features and the network's answers are kept for the last observation: the
questions a tree asks about one frame cost one pass. The answer is the most probable of the
*query's* answers (a head's other classes are ignored; a yes / no topic the weights give a
threshold says "yes" only from that P(yes), :func:`~.vision_model.choose`), its confidence
that answer's share of their probability.
"""

from __future__ import annotations

import os
import threading
import time
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from tracer_bt.errors import VLMError, did_you_mean
from tracer_bt.protocols import VLMAnswer, VLMQuery
from tracer_bt.tacot.asking import observation_digest

__all__ = ["VisionVLM", "robot_capsules"]


def robot_capsules(robot: Any) -> list:
    """The arms' capsules from the robot's joint state, so the mask leaves them out."""
    if robot is None or not hasattr(robot, "state"):
        return []
    try:
        from tracer_bt.perception.mask import arm_capsules_world

        arms = robot.state().arms
        return arm_capsules_world({a: s.q for a, s in arms.items()})
    except Exception:  # noqa: BLE001 - a backend without link models: no arms to remove
        return []


class VisionVLM:
    """The VLM seam answered by the vision network; ``factory(session)`` of ``--vlm``."""

    needs_depth = True  # the ask node sends the RGB-D frame (never segmentation)
    cache_answers = True
    SETTINGS: ClassVar[dict[str, type]] = {"vision_weights": str}  # --set vision_weights=FILE

    #: Imported before a backend opens (tracer_bt.launch): torch's import would stall a live
    #: EGM link for seconds.
    PRELOAD = ("torch",)

    def __init__(self, session: Any = None, *, weights: Path | str | None = None):
        import torch
        from tracer_bt.perception.vlm.vision_model import WEIGHTS, load_net

        # one thread, as the perception provider (TRACER_TORCH_THREADS): for a 122 k-parameter
        # network a second thread only spins; on 2 busy cores it made a question 9x dearer
        torch.set_num_threads(int(os.environ.get("TRACER_TORCH_THREADS", "1")))
        extra = getattr(getattr(session, "options", None), "extra", None) or {}
        weights = weights or extra.get("vision_weights") or WEIGHTS  # --set vision_weights=FILE
        try:
            self.net, self.heads, self.meta = load_net(weights)
        except FileNotFoundError as exc:
            raise VLMError(str(exc)) from None
        #: topic -> the P(yes) a "yes" needs (the weights' choice; others: the likelier answer)
        self.yes_thresholds: dict[str, float] = dict(self.meta.get("yes_thresholds") or {})
        self.robot = getattr(session, "robot", None)
        self._last: tuple[str, dict[str, np.ndarray]] | None = None
        self._lock = threading.Lock()

    def describe(self) -> dict[str, Any]:
        """What the network was trained on (for the journal)."""
        return {"vlm": "vision", **{k: v for k, v in self.meta.items() if k != "report"}}

    def probabilities(self, query: VLMQuery) -> dict[str, np.ndarray]:
        """Topic -> class probabilities for the query's frame (one pass per observation)."""
        from tracer_bt.perception.vlm.vision_features import features
        from tracer_bt.perception.vlm.vision_model import probabilities

        frame = query.frame
        if frame is None or frame.depth is None:
            raise VLMError(
                "vlm 'vision' needs an RGB-D frame (depth, intrinsics, camera pose); "
                "this query has none (a backend without a depth camera: use --vlm openai)"
            )
        digest = observation_digest(query)
        with self._lock:
            if self._last is not None and self._last[0] == digest:
                return self._last[1]
            try:
                f = features(frame, robot_capsules(self.robot))
            except ValueError as exc:
                raise VLMError(f"vlm 'vision': {exc}") from None
            batch = probabilities(self.net, f.grid[None], f.scalars[None])
            probs = {t: p[0] for t, p in batch.items()}
            self._last = (digest, probs)
            return probs

    def ask(self, query: VLMQuery) -> VLMAnswer:
        """The most probable of ``query.answers`` for ``query.topic``.

        Raises:
            VLMError: an unknown topic, no answer the head knows, or a frame without depth.
        """
        start = time.perf_counter()
        if query.topic not in self.heads:
            hint = did_you_mean(query.topic, self.heads)
            raise VLMError(
                f"vlm 'vision' has no answer for topic {query.topic!r}"
                f"{'; ' + hint if hint else ''} (topics: {', '.join(self.heads)})"
            )
        classes = self.heads[query.topic]
        allowed = [a for a in query.answers if a in classes]
        if not allowed:
            raise VLMError(
                f"vlm 'vision': none of the answers {list(query.answers)} is one it knows for "
                f"{query.topic!r} ({', '.join(classes)})"
            )
        from tracer_bt.perception.vlm.vision_model import choose, yes_threshold

        p = dict(zip(classes, map(float, self.probabilities(query)[query.topic])))
        concluded = query.context.get("concluded") or {}
        category = concluded.get("category") if isinstance(concluded, dict) else None
        answer = choose(query.topic, p, allowed, self.yes_thresholds, category)
        confidence = p[answer] / max(sum(p[a] for a in allowed), 1e-12)
        ranked = ", ".join(f"{a} {p[a]:.2f}" for a in allowed)
        threshold = yes_threshold(query.topic, allowed, self.yes_thresholds, category)
        if threshold is not None:
            ranked += f" (yes from {threshold:.2f})"
        return VLMAnswer(answer, confidence, f"vision: {ranked}", time.perf_counter() - start)
