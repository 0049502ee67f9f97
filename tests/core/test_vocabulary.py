"""The vocabulary as data: counts, groupings, the topics' answers, and the names' messages."""

import subprocess
import sys

import pytest

from tracer_bt.expr import CONSTANTS, evaluate
from tracer_bt.vocabulary import (
    AFFORDANCE_SPECS,
    AFFORDANCES,
    ATTRIBUTE_TOPICS,
    MEASURE_NAMES,
    MULTI_STEP,
    OBJECT_NAMES,
    OBJECT_SPECS,
    ROLES,
    SINGLE_STEP,
    TOPIC_SPECS,
    Affordance,
    Group,
    Names,
    Steps,
    object_spec,
)


def test_fifteen_objects_eight_multi_step_seven_single_step():
    assert len(OBJECT_NAMES) == 15 and list(OBJECT_NAMES) == sorted(OBJECT_NAMES)
    assert len(MULTI_STEP) == 8 and len(SINGLE_STEP) == 7
    assert set(MULTI_STEP) | set(SINGLE_STEP) == set(OBJECT_NAMES)
    assert CONSTANTS == {Steps.MULTI.value: MULTI_STEP, Steps.SINGLE.value: SINGLE_STEP}
    assert evaluate("category in multi_step", {"category": "dress", **CONSTANTS})
    assert not evaluate("category in multi_step", {"category": "tie", **CONSTANTS})


def test_groups_follow_the_steps_and_each_object_succeeds_by_its_last_measure():
    single_groups = {Group.PULL_OUT, Group.PULL, Group.HANG, Group.ROLL}
    for spec in OBJECT_SPECS.values():
        assert (spec.group in single_groups) == (spec.steps is Steps.SINGLE), spec.name
        assert spec.success == spec.measures[-1]
        assert set(spec.measures) <= set(MEASURE_NAMES)
    assert object_spec("cloth_hat").facts() == {
        "category": "cloth_hat",
        "hood": "yes",
        "sleeve": "long",
        "leg": "none",
    }
    assert object_spec("pants").measures == ("legs_folded", "final_fold")


def test_fifteen_affordances_each_a_grasp_or_a_place():
    assert len(AFFORDANCES) == 15 and list(AFFORDANCES) == sorted(AFFORDANCES)
    assert {s.role for s in AFFORDANCE_SPECS.values()} == set(ROLES)
    assert [a for a, s in AFFORDANCE_SPECS.items() if s.role == "place"] == [
        "clip",
        "place",
        "put_center",
        "put_hem",
        "put_pantslegs",
    ]


def test_topics_allow_the_answers_of_every_objects_facts():
    assert ATTRIBUTE_TOPICS == ("category", "hood", "sleeve", "leg")
    assert TOPIC_SPECS["category"].answers == OBJECT_NAMES
    for spec in OBJECT_SPECS.values():
        for topic, answer in spec.facts().items():
            assert answer in TOPIC_SPECS[topic].answers, (spec.name, topic)
    for measure in MEASURE_NAMES:
        assert TOPIC_SPECS[measure].answers == ("yes", "no") and TOPIC_SPECS[measure].measure


def test_names_say_what_is_unknown_and_suggest_the_closest():
    names = Affordance.__metadata__[0]
    assert isinstance(names, Names) and names.values == AFFORDANCES
    assert names.problem("put_hem") == ("", "")
    message, hint = names.problem("put_hme")
    assert message.startswith("unknown affordance 'put_hme' (choose from: clip, grasp_hat,")
    assert hint == "did you mean 'put_hem'?"
    assert names.problem(3)[1] == ""
    with pytest.raises(KeyError, match=r"unknown object 'tshirt'.*did you mean"):
        object_spec("tshirt")


def test_importing_the_vocabulary_imports_no_library():
    code = (
        "import sys, tracer_bt; before = set(sys.modules); import tracer_bt.vocabulary; "
        "print(sorted(set(sys.modules) - before))"
    )
    added = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert all(m.startswith("tracer_bt.vocabulary") for m in eval(added.stdout)), added.stdout
