"""The ask protocol: TA-CoT context in the query, one re-ask, an answer cache, journalled."""

import time

import numpy as np
import py_trees

from tracer_bt.blackboard import KeySpec, TypedBlackboard
from tracer_bt.context import RunContext
from tracer_bt.protocols import VLMAnswer
from tracer_bt.tacot import Ask, TickTracker, make_layer
from tracer_bt.tacot.asking import AnswerCache

S, F, R = (
    py_trees.common.Status.SUCCESS,
    py_trees.common.Status.FAILURE,
    py_trees.common.Status.RUNNING,
)


class Journal:
    def __init__(self):
        self.events = []

    def event(self, name, **data):
        self.events.append((name, data))


class Camera:
    """A robot whose camera image can be changed between asks."""

    def __init__(self):
        self.rgb = np.zeros((4, 6, 3), np.uint8)

    def camera(self):
        return self


class Replies:
    def __init__(self, *replies, cache=False):
        self.replies, self.queries = list(replies), []
        self.cache_answers = cache

    def ask(self, query):
        self.queries.append(query)
        answer = self.replies.pop(0) if len(self.replies) > 1 else self.replies[0]
        return VLMAnswer(answer, 0.9, f"raw {answer}")


def tree(vlm, robot=None):
    board = TypedBlackboard(
        {
            "category": KeySpec("category", "str", None),
            "sleeve": KeySpec("sleeve", "str", None, ("long", "short")),
        }
    )
    board.reset()
    board.set("category", "long_T-shirt")
    ask = Ask("ask sleeve", "How long are the sleeves?", ["long", "short"], "sleeve", board)
    other = Ask("ask category", "Which object?", ["long_T-shirt"], "category", board)
    root = py_trees.composites.Sequence(
        "root",
        memory=True,
        children=[make_layer("L0", "type", [other]), make_layer("L1", "attribute", [ask])],
    )
    journal = Journal()
    ask.setup(context=RunContext(robot=robot, vlm=vlm, journal=journal))
    return root, ask, board, journal


def run(node):
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline:
        status = TickTracker().tick(node)
        if status != R:
            return status
        time.sleep(0.001)
    raise AssertionError("never finished")


def test_query_carries_the_layer_and_what_other_asks_concluded_and_is_journalled():
    vlm = Replies("long")
    _, ask, board, journal = tree(vlm)
    assert run(ask) == S and board.get("sleeve") == "long"
    assert vlm.queries[0].context == {
        "layer": "attribute",
        "concluded": {"category": "long_T-shirt"},
    }
    names = [e[0] for e in journal.events]
    assert names == ["vlm_query", "vlm_reply", "vlm_answer"]
    query, reply = journal.events[0][1], journal.events[1][1]
    assert query["context"]["layer"] == "attribute" and query["answers"] == ["long", "short"]
    assert reply["raw"] == "raw long" and reply["cached"] is False and reply["latency_s"] > 0
    assert [a["answer"] for a in reply["attempts"]] == ["long"]


def test_unusable_reply_is_re_asked_once_and_both_attempts_are_journalled():
    vlm = Replies("medium", "short")
    _, ask, board, journal = tree(vlm)
    assert run(ask) == S and board.get("sleeve") == "short"
    attempts = journal.events[1][1]["attempts"]
    assert [a["answer"] for a in attempts] == [None, "short"]
    assert "answered 'medium'" in attempts[0]["problem"]
    assert vlm.queries[1].context["previous_reply"] == "raw medium"


def test_answers_are_cached_per_observation_for_backends_that_allow_it():
    robot = Camera()
    vlm = Replies("long", "short", cache=True)
    _, ask, board, journal = tree(vlm, robot)
    assert run(ask) == S and run(ask) == S
    assert len(vlm.queries) == 1 and board.get("sleeve") == "long"  # same image: cached
    assert [e[1]["cached"] for e in journal.events if e[0] == "vlm_reply"] == [False, True]
    robot.rgb = robot.rgb + 1  # the scene changed
    assert run(ask) == S and len(vlm.queries) == 2 and board.get("sleeve") == "short"


def test_backends_that_do_not_allow_caching_are_asked_every_time():
    robot = Camera()
    vlm = Replies("long", "short")
    _, ask, board, _ = tree(vlm, robot)
    assert run(ask) == S and run(ask) == S
    assert len(vlm.queries) == 2 and board.get("sleeve") == "short"


def test_cache_keys_on_image_question_and_context():
    from tracer_bt.protocols import VLMQuery

    cache, image = AnswerCache(), np.zeros((2, 2, 3), np.uint8)
    q = VLMQuery("q?", ("a", "b"), "t", image, {"concluded": {"x": "1"}})
    cache.put(q, VLMAnswer("a"))
    assert cache.get(q).answer == "a"
    assert cache.get(VLMQuery("q?", ("a", "b"), "t", image, {"concluded": {"x": "2"}})) is None
    assert cache.get(VLMQuery("q?", ("a", "b"), "t", image + 1)) is None
    assert cache.get(VLMQuery("q?", ("a", "b"), "t", None)) is None  # no image: never cached
