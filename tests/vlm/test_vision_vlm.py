"""The vision backend's seam: answers only among the query's answers, clear errors, one pass."""

import dataclasses

import numpy as np
import pytest
from tracer_bt.perception.vlm.vision import VisionVLM
from tracer_bt.perception.vlm.vision_model import HEADS

from tracer_bt.errors import VLMError
from tracer_bt.protocols import VLMQuery

from .test_vision_features import frame_with


@pytest.fixture(scope="module")
def vlm():
    return VisionVLM()


FRAME = frame_with([(0.35, 0.65, -0.17, 0.17, 0.006)])  # a towel-sized sheet on the table


def ask(vlm, topic, answers, frame=FRAME):
    return vlm.ask(VLMQuery("?", tuple(answers), topic, frame.rgb, {}, frame))


def test_answer_is_the_most_probable_allowed_answer(vlm):
    full = vlm.probabilities(VLMQuery("?", HEADS["category"], "category", FRAME.rgb, {}, FRAME))
    p = full["category"]
    order = [HEADS["category"][i] for i in np.argsort(-p)]
    best = ask(vlm, "category", HEADS["category"])
    assert best.answer == order[0]
    # the top class not allowed: the next one wins, its confidence renormalised over the allowed
    got = ask(vlm, "category", order[1:4])
    assert got.answer == order[1]
    share = p[[HEADS["category"].index(a) for a in order[1:4]]]
    assert got.confidence == pytest.approx(share.max() / share.sum(), rel=1e-5)
    assert got.raw.startswith("vision: ") and got.latency_s >= 0


def test_a_yes_threshold_of_the_weights_decides_yes_no(vlm, monkeypatch):
    query = VLMQuery("?", ("yes", "no"), "final_fold", FRAME.rgb, {}, FRAME)
    p_yes = float(vlm.probabilities(query)["final_fold"][0])
    above, below = min(p_yes * 1.5, 0.999), p_yes / 2
    monkeypatch.setattr(vlm, "yes_thresholds", {"final_fold": above})
    got = ask(vlm, "final_fold", ("yes", "no"))
    assert got.answer == "no" and got.confidence == pytest.approx(1 - p_yes, abs=1e-5)
    assert got.raw.endswith(f"(yes from {above:.2f})")
    monkeypatch.setattr(vlm, "yes_thresholds", {"final_fold": below})
    got = ask(vlm, "final_fold", ("yes", "no"))
    assert got.answer == "yes" and got.confidence == pytest.approx(p_yes, abs=1e-5)


def test_one_pass_per_observation(vlm, monkeypatch):
    import tracer_bt.perception.vlm.vision_features as vf

    calls = []
    real = vf.features
    monkeypatch.setattr(vf, "features", lambda *a, **k: calls.append(1) or real(*a, **k))
    frame = dataclasses.replace(FRAME, depth=FRAME.depth.copy())
    frame.depth[0, 0] = 0.99  # a new observation
    for topic in ("category", "final_fold", "hood"):
        ask(vlm, topic, HEADS[topic], frame)
    assert len(calls) == 1


def test_errors_name_the_problem(vlm, tmp_path):
    with pytest.raises(VLMError, match=r"no answer for topic 'sleeves'; did you mean 'sleeve'"):
        ask(vlm, "sleeves", ("short", "long"))
    with pytest.raises(VLMError, match="none of the answers"):
        ask(vlm, "hood", ("maybe",))
    with pytest.raises(VLMError, match="needs an RGB-D frame"):
        ask(vlm, "hood", ("yes", "no"), dataclasses.replace(FRAME, depth=None))
    with pytest.raises(VLMError, match="weights .* are missing; make them with"):
        VisionVLM(weights=tmp_path / "none.pt")
