"""--vlm vision from pixels: no simulator state, accuracy on a fixed rendered set, routing."""

import dataclasses

import py_trees
import pytest

from tracer_bt.errors import VLMError
from tracer_bt.protocols import VLMQuery

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def vlm():
    from tracer_bt.perception.vlm.vision import VisionVLM

    return VisionVLM()  # no session: no world, no facts, no robot


@pytest.fixture(scope="module")
def rendered():
    """A fixed set: each object in its initial state and after its first move, held-out textures.

    Frames carry RGB and depth only (scene_states drops the segmentation).
    """
    from tracer_bt.perception.vlm.scenes import PLANS, scene_states

    out = []
    for i, name in enumerate(PLANS):
        texture = ("plaid", "print")[i % 2]
        out += list(
            scene_states([name], [9000 + i], textures=[texture], size=(640, 480), max_steps=1)
        )
    return out


def test_frames_reach_the_backend_without_segmentation_or_world(rendered, vlm):
    assert all(s.frame.segmentation is None for s in rendered)
    state = rendered[0]
    q = VLMQuery(
        "Which object?", ("towel", "cloth_hat"), "category", state.frame.rgb, {}, state.frame
    )
    assert vlm.ask(q).answer in ("towel", "cloth_hat")
    with pytest.raises(VLMError, match="needs an RGB-D frame"):
        vlm.ask(dataclasses.replace(q, frame=None))
    with pytest.raises(VLMError, match="did you mean 'hood_folded'"):
        vlm.ask(dataclasses.replace(q, topic="hood_fold"))


def test_accuracy_on_a_fixed_rendered_set(rendered, vlm):
    from tracer_bt.perception.vlm.cot_eval import path_topics, score, tree_questions

    questions = tree_questions()
    items = []
    for s in rendered:
        answers = {}
        for topic in path_topics(s.truth):
            q = questions[topic]
            query = VLMQuery(q.question, q.answers, topic, s.frame.rgb, {}, s.frame)
            answers[topic] = vlm.ask(query).answer
        items.append((s.truth, answers))
    acc = score(items, {t: q.layer for t, q in questions.items()}).accuracy()
    # held-out textures and seeds; the full held-out sets score 94 % of questions, 85 % of
    # paths (docs/vlm.md): these bounds leave room for this small set's spread
    assert acc["per_question"]["category"] >= 0.8, acc
    assert acc["all_questions"] >= 0.88, acc
    assert acc["whole_path"] >= 0.65, acc


class ReachedAnAction(Exception):
    """The tree started its first action (the still camera has no arms to move)."""


class StillCamera:
    """A robot that shows one frame and cannot move (the tree stops at its first action)."""

    arms = ("left", "right")

    def __init__(self, frame):
        self.frame = frame

    def state(self):
        raise ReachedAnAction  # an action reads the arms first (flatten: its home joints)

    def camera(self, *, depth=True, segmentation=True):
        return dataclasses.replace(self.frame, depth=self.frame.depth if depth else None)


@pytest.mark.parametrize(
    ("index", "expected"),
    [
        (0, "cloth_hat"),  # the first few objects of PLANS, initial states
        (4, "dress"),
        (7, "towel"),
        (8, "tissue"),
    ],
)
def test_universal_tree_routes_each_category_from_pixels(rendered, vlm, index, expected):
    from tracer_bt.perception.vlm.cot_eval import path_topics

    from tracer_bt.context import RunContext
    from tracer_bt.loader import load_tree
    from tracer_bt.skill import Skill
    from tracer_bt.tacot import Ask

    initial = [s for s in rendered if s.step == "initial"]
    state = next(s for s in initial if s.object_name == expected)
    loaded = load_tree("tacot")
    root = loaded.root
    asked = []

    class Journal:
        def event(self, name, **data):
            if name == "vlm_answer":
                asked.append(data["key"])

    context = RunContext(robot=StillCamera(state.frame), vlm=vlm, journal=Journal())
    py_trees.trees.setup(root, context=context)
    for _ in range(400):
        try:
            root.tick_once()
        except ReachedAnAction:
            break
        for node in root.iterate():  # as the runner's fast mode: wait for a query in flight
            future = node.background() if isinstance(node, Ask) else None
            if future is not None:
                future.exception(timeout=30)
        skills = [
            n
            for n in root.iterate()
            if isinstance(n, Skill) and n.status != py_trees.common.Status.INVALID
        ]
        if skills or root.status != py_trees.common.Status.RUNNING:
            break
    assert loaded.store.get("category") == expected
    # the questions asked before the first action are the true path's, in order
    path = path_topics(state.truth)
    assert asked == list(path[: len(asked)]) and asked, (asked, path)
    assert any(isinstance(n, Ask) for n in root.iterate())
