"""The ask leaf runs the VLM off the tick: RUNNING first, the answer typed onto the blackboard."""

import threading
import time

import numpy as np
import py_trees
import pytest

from tracer_bt.blackboard import KeySpec, TypedBlackboard
from tracer_bt.context import RunContext
from tracer_bt.protocols import VLMAnswer
from tracer_bt.tacot import Ask, TickTracker

from .snippets import run_python

S, F, R = (
    py_trees.common.Status.SUCCESS,
    py_trees.common.Status.FAILURE,
    py_trees.common.Status.RUNNING,
)


class GatedVLM:
    """Answers only once ``release`` is set, from a worker thread; records the queries."""

    def __init__(self, answer="long", error=None):
        self.answer, self.error = answer, error
        self.release = threading.Event()
        self.queries = []
        self.threads = []

    def ask(self, query):
        self.queries.append(query)
        self.threads.append(threading.current_thread().name)
        assert self.release.wait(5.0)
        if self.error:
            raise self.error
        return VLMAnswer(self.answer, confidence=0.75, raw=f"it is {self.answer}")


class Camera:
    def __init__(self):
        self.rgb = np.full((4, 6, 3), 7, dtype=np.uint8)


class Robot:
    def camera(self):
        return Camera()


class Journal:
    def __init__(self):
        self.events = []

    def event(self, name, **data):
        self.events.append((name, data))


def make(vlm, robot=None, enum=None):
    board = TypedBlackboard({"sleeve": KeySpec("sleeve", "str", None, enum)})
    board.reset()
    ask = Ask("ask sleeve", "How long are the sleeves?", ["long", "short"], "sleeve", board)
    journal = Journal()
    ask.setup(context=RunContext(robot=robot, vlm=vlm, journal=journal))
    return ask, board, journal


def tick_until_done(node, limit_s=5.0):
    deadline = time.monotonic() + limit_s
    while time.monotonic() < deadline:
        status = TickTracker().tick(node)
        if status != R:
            return status
        time.sleep(0.001)
    raise AssertionError("ask never finished")


def test_first_tick_returns_running_without_waiting_for_the_vlm():
    vlm = GatedVLM()
    ask, board, journal = make(vlm, robot=Robot())
    start = time.perf_counter()
    assert TickTracker().tick(ask) == R
    assert TickTracker().tick(ask) == R
    assert time.perf_counter() - start < 0.5  # the VLM is still blocked
    assert board.get("sleeve") is None
    vlm.release.set()
    assert tick_until_done(ask) == S
    assert board.get("sleeve") == "long" and ask.answer == "long"
    query = vlm.queries[0]
    assert query.topic == "sleeve" and query.answers == ("long", "short")
    assert query.image.shape == (4, 6, 3) and int(query.image[0, 0, 0]) == 7
    assert vlm.threads[0].startswith("tracer-ask")
    assert journal.events[-1] == (
        "vlm_answer",
        {
            "node": "ask sleeve",
            "key": "sleeve",
            "question": "How long are the sleeves?",
            "answer": "long",
            "confidence": 0.75,
        },
    )


def test_no_robot_means_no_image():
    vlm = GatedVLM()
    vlm.release.set()
    ask, _, _ = make(vlm)
    assert tick_until_done(ask) == S
    assert vlm.queries[0].image is None


def test_answer_outside_answers_fails_and_leaves_the_key():
    vlm = GatedVLM(answer="medium")
    vlm.release.set()
    ask, board, journal = make(vlm)
    assert tick_until_done(ask) == F
    assert ask.reason == (
        "VLM answered 'medium', not one of ['long', 'short'] "
        "(asked 2 times; last reply: 'it is medium')"
    )
    assert len(vlm.queries) == 2  # re-asked once
    assert vlm.queries[1].context["previous_reply"] == "it is medium"
    assert board.get("sleeve") is None
    assert journal.events[-1][0] == "vlm_failure"


def test_vlm_exception_fails_with_the_reason():
    vlm = GatedVLM(error=TimeoutError("backend took too long"))
    vlm.release.set()
    ask, _, _ = make(vlm)
    assert tick_until_done(ask) == F
    assert ask.reason == "VLM failed: TimeoutError: backend took too long"


def test_answer_breaking_the_key_enum_fails():
    vlm = GatedVLM(answer="short")
    vlm.release.set()
    ask, board, _ = make(vlm, enum=("long", "sleeveless"))
    assert tick_until_done(ask) == F
    assert "'short' is not one of ['long', 'sleeveless']" in ask.reason
    assert board.get("sleeve") is None


def test_without_vlm_fails_at_once():
    ask, _, _ = make(None)
    assert TickTracker().tick(ask) == F
    assert ask.reason == "no VLM in the run context"


def test_interruption_forgets_the_pending_answer():
    vlm = GatedVLM()
    ask, board, _ = make(vlm)
    assert TickTracker().tick(ask) == R
    deadline = time.monotonic() + 5.0
    while not vlm.queries and time.monotonic() < deadline:  # the query is in flight
        time.sleep(0.001)
    ask.stop(py_trees.common.Status.INVALID)
    vlm.release.set()
    time.sleep(0.05)
    assert board.get("sleeve") is None  # the late answer was dropped
    # a new run asks again
    assert tick_until_done(ask) == S
    assert len(vlm.queries) == 2 and board.get("sleeve") == "long"


def test_typed_blackboard_refuses_bad_writes():
    from tracer_bt.blackboard import BlackboardError

    board = TypedBlackboard(
        {"n": KeySpec("n", "int", 0), "cat": KeySpec("cat", "str", None, ("towel",))}
    )
    board.reset()
    assert board.get("n") == 0
    with pytest.raises(BlackboardError, match="blackboard key 'n': expected int, got bool True"):
        board.set("n", True)
    with pytest.raises(
        BlackboardError, match=r"'towl' is not one of \['towel'\] \(did you mean 'towel'\?\)"
    ):
        board.set("cat", "towl")
    with pytest.raises(BlackboardError, match="did you mean 'cat'"):
        board.set("cats", "towel")
    board.set("n", 3)
    assert py_trees.blackboard.Blackboard.storage["/n"] == 3


def test_a_hanging_vlm_does_not_keep_the_process_alive():
    code = (
        "import threading, time\n"
        "from tracer_bt.blackboard import KeySpec, TypedBlackboard\n"
        "from tracer_bt.context import RunContext\n"
        "from tracer_bt.tacot import Ask, TickTracker\n"
        "class Hang:\n"
        "    def ask(self, query):\n"
        "        threading.Event().wait()\n"
        "board = TypedBlackboard({'k': KeySpec('k', 'str')})\n"
        "ask = Ask('a', 'q?', ['x'], 'k', board)\n"
        "ask.setup(context=RunContext(vlm=Hang()))\n"
        "print(TickTracker().tick(ask).value)\n"
    )
    assert run_python(code, timeout_s=30) == "RUNNING"


def test_the_asking_tick_returns_running_even_for_an_instant_answer():
    vlm = GatedVLM()
    vlm.release.set()  # answers at once
    ask, board, _ = make(vlm)
    statuses = []
    for _ in range(200):
        statuses.append(TickTracker().tick(ask))
        if statuses[-1] != R:
            break
        time.sleep(0.002)
    assert statuses[0] == R and statuses[-1] == S
    assert board.get("sleeve") == "long"
