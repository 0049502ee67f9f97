"""Node kinds come from a class attribute, so renamed and subclassed nodes draw as what they are."""

import xml.etree.ElementTree as ET

import py_trees

from tracer_bt.blackboard import TypedBlackboard
from tracer_bt.context import RunContext
from tracer_bt.node_kinds import NodeKind, kind_of
from tracer_bt.providers import RunOptions
from tracer_bt.render import render_text, to_btcpp_xml, view_of
from tracer_bt.render.model import structure
from tracer_bt.runner import Runner
from tracer_bt.tacot import Ask, Check, Feedback, FeedbackOutcome, Gate, GateState, make_layer
from tracer_bt.testing import ScriptedSkill


class Door(Gate):
    """A gate under a name that says nothing about gates."""


class Loop(Feedback):
    """A feedback node under another name."""


def test_kinds_are_looked_up_on_the_class_not_read_from_its_name():
    def check(name="ok?"):
        return Check(name, "ok", lambda: True)

    def skill(name="act"):
        return ScriptedSkill(name, ScriptedSkill.Params())

    ask = Ask("what?", "what is it?", ["a", "b"], "thing", TypedBlackboard({}))
    expected = {
        Door("door", check(), skill()): NodeKind.GATE,
        Loop("loop", check(), skill()): NodeKind.FEEDBACK,
        make_layer("Type", "type", [skill()]): NodeKind.LAYER,
        skill("a skill"): NodeKind.SKILL,
        ask: NodeKind.ASK,
        check("a check"): NodeKind.CHECK,
        py_trees.composites.Selector("s", memory=False): NodeKind.SELECTOR,
        py_trees.decorators.Inverter("not", check()): NodeKind.DECORATOR,
        py_trees.behaviours.Success("plain"): NodeKind.LEAF,
    }
    assert {node.name: kind_of(node) for node in expected} == {
        node.name: kind for node, kind in expected.items()
    }


def test_renamed_tacot_classes_render_and_export_by_kind():
    answers = iter([False, True])
    loop = Loop(
        "fold",
        Check("folded?", "folded", lambda: next(answers)),
        ScriptedSkill("fold once", ScriptedSkill.Params()),
    )
    door = Door("towel?", Check("towel", "category == 'towel'", lambda: True), loop)
    root = py_trees.composites.Sequence("root", memory=True, children=[door])
    nodes, _ = structure(root)
    assert [(n.name, n.kind) for n in nodes] == [
        ("root", "sequence"),
        ("towel?", "gate"),
        ("towel", "check"),
        ("fold", "feedback"),
        ("folded?", "check"),
        ("fold once", "skill"),
    ]
    result = Runner(root, RunContext(), RunOptions()).run()
    assert result.outcome == "success"
    assert door.decision is GateState.ACCEPT and loop.outcome is FeedbackOutcome.REACHED
    text = render_text(view_of(root))
    assert "towel? [accept]" in text and "towel (category == 'towel')" in text
    xml = ET.fromstring(to_btcpp_xml(root, "t"))
    gate = xml.find("BehaviorTree")[0][0]
    assert gate.tag == "Gate" and [c.tag for c in gate] == ["Check", "Feedback"]
    assert {el.get("ID") for el in xml.find("TreeNodesModel")} >= {"Gate", "Feedback", "Check"}


def test_a_failed_ask_explains_the_run_by_its_kind():
    ask = Ask("what?", "what is it?", ["a", "b"], "thing", TypedBlackboard({}))
    after = py_trees.behaviours.Failure("later leaf")
    root = py_trees.composites.Sequence("root", memory=True, children=[ask, after])
    result = Runner(root, RunContext(), RunOptions()).run()  # no VLM in the context
    assert result.outcome == "failure"
    assert result.reason.startswith("what?: ") and "VLM" in result.reason
