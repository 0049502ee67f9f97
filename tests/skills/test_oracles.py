"""Oracle perception and VLM against a stand-in world (the simulated one is tested end to end)."""

from types import SimpleNamespace

import numpy as np
import pytest
from tracer_bt.perception.oracle import OracleAffordance
from tracer_bt.perception.vlm.oracle import OracleVLM

from tracer_bt.errors import PerceptionError, VLMError
from tracer_bt.protocols import VLMQuery


class StandInWorld:
    object_name = "towel"

    def __init__(self):
        self.state = {"category": "towel", "hood": "no", "final_fold": "no"}

    def fact(self, topic):
        return self.state.get(topic)

    def measures(self):
        return ("final_fold",)

    def affordance_map(self, frame, affordance):
        heat = np.zeros(frame.depth.shape, np.float32)
        heat[10:20, 30:40] = 1.5 if affordance == "pick" else 0.5
        return heat


def session():
    return SimpleNamespace(world=StandInWorld())


def test_vlm_answers_by_topic_and_follows_the_world_state():
    vlm = OracleVLM(session())
    q = VLMQuery("Is it folded?", ("yes", "no"), topic="final_fold")
    assert vlm.ask(q).answer == "no"
    vlm.world.state["final_fold"] = "yes"
    assert vlm.ask(q).answer == "yes" and vlm.ask(q).confidence == 1.0


def test_vlm_errors_name_the_topic_and_the_answers():
    vlm = OracleVLM(session())
    with pytest.raises(VLMError, match=r"no fact 'final_fol'.*did you mean 'final_fold'"):
        vlm.ask(VLMQuery("?", ("yes", "no"), topic="final_fol"))
    with pytest.raises(VLMError, match=r"category = 'towel'.*\['pants', 'shorts'\]"):
        vlm.ask(VLMQuery("?", ("pants", "shorts"), topic="category"))
    with pytest.raises(VLMError, match="needs a simulated world"):
        OracleVLM(SimpleNamespace(world=None))


def test_perception_returns_the_world_heatmap_clipped(down_frame):
    model = OracleAffordance(session())
    heat = model.predict(down_frame(), "pick")
    assert heat.shape == (120, 160) and heat.max() == 1.0 and heat[0, 0] == 0.0
    with pytest.raises(PerceptionError, match="did you mean 'put_hem'"):
        model.predict(down_frame(), "put_hme")
    with pytest.raises(PerceptionError, match="needs a simulated world"):
        OracleAffordance(SimpleNamespace(world=None))
