"""``--vlm oracle``: answers from the simulator's state instead of a vision-language model.

The tree asks "Are the cuffs at the hem?" with ``topic`` = the blackboard key
(``cuffs_at_hem``); the oracle answers with ``world.fact(topic)``, the simulated scene's own
measure of that state. The tree's routing, gates and feedback loops are then tested against the
truth, which is the upper bound that a real VLM's accuracy (the paper's 90.61 % for
InternVL2-4B) is measured against.
"""

from __future__ import annotations

from typing import ClassVar

from tracer_bt.errors import VLMError, did_you_mean
from tracer_bt.protocols import VLMAnswer, VLMQuery
from tracer_bt.vocabulary import ATTRIBUTE_TOPICS

__all__ = ["OracleVLM"]


class OracleVLM:
    """Answer each query by topic from ``session.world.fact``; ``factory(session)`` of the seam."""

    #: ``--set vlm_record=DIR`` keeps every frame asked about, with its truths (recorder.py)
    SETTINGS: ClassVar[dict[str, type]] = {"vlm_record": str}

    def __init__(self, session: object):
        world = getattr(session, "world", None)
        if world is None or not hasattr(world, "fact"):
            raise VLMError(
                "vlm 'oracle' needs a simulated world that states facts (world.fact(topic)); "
                "this session has none (use --backend mujoco, or another --vlm)"
            )
        self.world = world
        extra = getattr(getattr(session, "options", None), "extra", None) or {}
        self.recorder = None
        if extra.get("vlm_record"):
            from tracer_bt.perception.vlm.recorder import AskRecorder

            self.recorder = AskRecorder(extra["vlm_record"], session)
            self.needs_depth = True  # the ask node then sends the RGB-D frame

    def ask(self, query: VLMQuery) -> VLMAnswer:
        """The world's fact for ``query.topic``; it must be one of ``query.answers``.

        Raises:
            VLMError: the world knows no such topic, or its fact is not an allowed answer.
        """
        fact = self.world.fact(query.topic)
        if fact is None:
            known = self._topics()
            hint = did_you_mean(query.topic, known)
            raise VLMError(
                f"oracle VLM: the world states no fact {query.topic!r} about its "
                f"{self.world.object_name}{'; ' + hint if hint else ''}"
                f" (known: {', '.join(known)})"
            )
        answer = str(fact)
        if answer not in query.answers:
            raise VLMError(
                f"oracle VLM: the world says {query.topic} = {answer!r}, which is not among the "
                f"question's answers {list(query.answers)}"
            )
        if self.recorder is not None:
            self.recorder.record(query)
        return VLMAnswer(answer=answer, confidence=1.0, raw=f"oracle: {query.topic} = {answer}")

    def _topics(self) -> tuple[str, ...]:
        """Topics this world answers: the attributes and its measures."""
        return ATTRIBUTE_TOPICS + tuple(self.world.measures())
