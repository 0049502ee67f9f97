"""TA-CoT behaviours tick by tick: gate states, feedback attempts, layers, annotate's dormant."""

import py_trees
import pytest

from tracer_bt.tacot import (
    Check,
    Feedback,
    Gate,
    LayerSelector,
    LayerSequence,
    TickTracker,
    annotate,
    make_layer,
)

S, F, R, INVALID = (
    py_trees.common.Status.SUCCESS,
    py_trees.common.Status.FAILURE,
    py_trees.common.Status.RUNNING,
    py_trees.common.Status.INVALID,
)


class Scripted(py_trees.behaviour.Behaviour):
    """Returns the scripted statuses, one per tick (the last repeats); counts ticks and starts."""

    def __init__(self, name, *statuses):
        super().__init__(name)
        self.script = list(statuses)
        self.ticks = 0
        self.starts = 0

    def initialise(self):
        self.starts += 1

    def update(self):
        status = self.script[min(self.ticks, len(self.script) - 1)]
        self.ticks += 1
        return status


class Journal:
    def __init__(self):
        self.events = []

    def event(self, name, **data):
        self.events.append((name, data))


def with_context(root):
    from tracer_bt.context import RunContext

    journal = Journal()
    context = RunContext(journal=journal)
    for node in root.iterate():
        node.setup(context=context)
    return journal


# --------------------------------------------------------------------------- gate


def test_gate_accept_ticks_branch_and_reports_its_status():
    branch = Scripted("branch", R, S)
    gate = Gate("g", Scripted("cond", S), branch)
    journal = with_context(gate)
    tracker = TickTracker()
    assert gate.tacot_state() is None
    assert tracker.tick(gate) == R
    assert gate.decision == "accept" and branch.ticks == 1
    assert tracker.tick(gate) == S
    assert branch.ticks == 2
    assert journal.events == [("gate", {"node": "g", "decision": "accept"})]


def test_gate_reject_fails_without_ticking_branch():
    branch = Scripted("branch", S)
    gate = Gate("g", Scripted("cond", F), branch)
    tracker = TickTracker()
    assert tracker.tick(gate) == F
    assert gate.decision == "reject"
    assert branch.ticks == 0 and branch.id not in tracker.ticked
    labels = annotate(gate, tracker.ticked)
    assert labels[gate.id] == "reject"
    assert labels[branch.id] == "dormant"


def test_gate_undecided_while_condition_runs_then_decides():
    cond, branch = Scripted("cond", R, R, S), Scripted("branch", S)
    gate = Gate("g", cond, branch)
    assert TickTracker().tick(gate) == R
    assert gate.decision is None and branch.ticks == 0
    assert TickTracker().tick(gate) == R
    assert TickTracker().tick(gate) == S
    assert gate.decision == "accept" and branch.ticks == 1


def test_gate_keeps_its_decision_while_running_and_decides_afresh_on_restart():
    cond, branch = Scripted("cond", S, F), Scripted("branch", R, R, S, S)
    gate = Gate("g", cond, branch)
    tracker = TickTracker()
    for _ in range(3):
        tracker.tick(gate)
    assert gate.status == S and cond.ticks == 1 and branch.ticks == 3  # condition read once
    assert tracker.tick(gate) == F  # a new run: the condition (now failing) is asked again
    assert gate.decision == "reject" and cond.ticks == 2 and branch.ticks == 3


def test_selector_over_gates_moves_to_next_gate_and_marks_dormant():
    b1, b2, b3 = Scripted("b1", S), Scripted("b2", S), Scripted("b3", S)
    g1 = Gate("hood", Scripted("c1", F), b1)
    g2 = Gate("no hood", Scripted("c2", S), b2)
    g3 = Gate("spare", Scripted("c3", S), b3)
    layer = make_layer("structure layer", "structure", [g1, g2, g3], composite="selector")
    assert isinstance(layer, LayerSelector)
    tracker = TickTracker()
    assert tracker.tick(layer) == S
    assert (g1.decision, g2.decision, g3.decision) == ("reject", "accept", None)
    assert (b1.ticks, b2.ticks, b3.ticks) == (0, 1, 0)
    labels = annotate(layer, tracker.ticked)
    assert labels[layer.id] == "structure"
    assert labels[g1.id] == "reject" and labels[b1.id] == "dormant"
    assert labels[g1.children[0].id] == ""  # the condition itself was ticked
    assert labels[g2.id] == "accept" and labels[b2.id] == ""
    assert {labels[n.id] for n in g3.iterate()} == {"dormant"}  # never reached


def test_sequence_of_gates_stops_at_reject():
    g1 = Gate("long", Scripted("c1", S), Scripted("b1", S))
    g2 = Gate("short", Scripted("c2", F), Scripted("b2", S))
    g3 = Gate("after", Scripted("c3", S), Scripted("b3", S))
    layer = make_layer("attribute layer", "attribute", [g1, g2, g3])
    assert isinstance(layer, LayerSequence)
    tracker = TickTracker()
    assert tracker.tick(layer) == F
    labels = annotate(layer, tracker.ticked)
    assert [labels[g.id] for g in (g1, g2, g3)] == ["accept", "reject", "dormant"]


def test_annotate_without_tracker_uses_status():
    gate = Gate("g", Scripted("cond", F), Scripted("branch", S))
    labels = annotate(gate)
    assert set(labels.values()) == {"dormant"}
    TickTracker().tick(gate)
    assert annotate(gate)[gate.id] == "reject"


def test_layer_kinds_are_checked():
    with pytest.raises(ValueError, match="layer kind 'typ' is not one of"):
        make_layer("x", "typ", [])
    with pytest.raises(ValueError, match="composite 'parallel'"):
        make_layer("x", "type", [], composite="parallel")


# --------------------------------------------------------------------------- feedback


def test_feedback_target_already_met_skips_act():
    act = Scripted("act", S)
    node = Feedback("fb", Scripted("verify", S), act, max_attempts=3)
    journal = with_context(node)
    assert TickTracker().tick(node) == S
    assert act.ticks == 0 and node.attempts == 0
    assert node.outcome == "met" and node.tacot_state() == "met"
    assert journal.events == [("feedback", {"node": "fb", "outcome": "met", "attempts": 0})]


def test_feedback_acts_until_verified():
    verify = Scripted("verify", F, S)  # fails before the act, holds after it
    act = Scripted("act", R, R, S)
    node = Feedback("fb", verify, act, max_attempts=3)
    tracker = TickTracker()
    assert tracker.tick(node) == R
    assert node.attempts == 1 and node.tacot_state() == "feedback 1/3"
    assert tracker.tick(node) == R
    assert tracker.tick(node) == S  # act finished, verify ran again in the same tick
    assert act.ticks == 3 and act.starts == 1 and verify.ticks == 2
    assert node.outcome == "reached" and node.tacot_state() == "feedback 1/3"


def test_feedback_exhausts_attempts():
    verify = Scripted("verify", F)
    act = Scripted("act", S)
    node = Feedback("fb", verify, act, max_attempts=2)
    journal = with_context(node)
    assert TickTracker().tick(node) == F
    assert act.starts == 2 and verify.ticks == 3  # verify, act, verify, act, verify
    assert node.attempts == node.max_attempts == 2
    assert node.tacot_state() == "exhausted"
    assert "attempts exhausted (2/2)" in node.feedback_message
    attempts = [data["attempt"] for name, data in journal.events if name == "feedback_attempt"]
    assert attempts == [1, 2]


def test_feedback_failed_act_still_counts_and_reverifies():
    verify = Scripted("verify", F, F, S)
    act = Scripted("act", F)
    node = Feedback("fb", verify, act, max_attempts=3)
    assert TickTracker().tick(node) == S
    assert node.attempts == 2 and verify.ticks == 3


def test_feedback_restarts_its_count_on_a_new_run():
    verify = Scripted("verify", F, S, F, S)
    node = Feedback("fb", verify, Scripted("act", S), max_attempts=1)
    assert TickTracker().tick(node) == S and node.attempts == 1
    assert TickTracker().tick(node) == S and node.attempts == 1


def test_feedback_interrupted_invalidates_running_act():
    act = Scripted("act", R)
    node = Feedback("fb", Scripted("verify", F), act)
    TickTracker().tick(node)
    assert act.status == R
    node.stop(INVALID)
    assert act.status == INVALID


def test_feedback_rejects_zero_attempts():
    with pytest.raises(ValueError, match="max_attempts must be >= 1, got 0"):
        Feedback("fb", Scripted("v", S), Scripted("a", S), max_attempts=0)


# --------------------------------------------------------------------------- check


def test_check_runs_its_predicate_each_tick():
    store = {"ok": False}
    check = Check("c", "ok", lambda: store["ok"])
    assert TickTracker().tick(check) == F
    store["ok"] = True
    assert TickTracker().tick(check) == S
