"""Typed failures: kinds on errors and handles, and a failed skill's kind in the journal."""

import json
from dataclasses import dataclass

import py_trees
import pytest

from tracer_bt.context import RunContext
from tracer_bt.errors import RobotError
from tracer_bt.failures import Failure, FailureKind
from tracer_bt.journal import Journal, read_journal
from tracer_bt.providers import RunOptions
from tracer_bt.runner import Runner
from tracer_bt.skill import Skill

Status = py_trees.common.Status


def test_kinds_are_the_words_the_journal_writes():
    assert FailureKind("grasp_lost") is FailureKind.GRASP_LOST
    assert json.dumps({"kind": FailureKind.COLLISION}) == '{"kind": "collision"}'
    with pytest.raises(ValueError):
        FailureKind("grasp lost")  # a message is not a kind
    f = Failure(
        FailureKind.COLLISION, "left_palm and right_palm touch", ("left_palm", "right_palm")
    )
    assert str(f) == f.message and f.prefixed("carry").message == "carry: " + f.message
    assert f.prefixed("carry").parts == f.parts
    assert f.to_dict() == {"kind": "collision", "reason": f.message, "parts": list(f.parts)}


def test_robot_errors_carry_a_kind_refused_unless_told():
    assert RobotError("no targets").failure == Failure(FailureKind.REFUSED, "no targets")
    err = RobotError("in fault", FailureKind.FAULT, ["left"])
    assert (err.kind, err.parts, str(err)) == (FailureKind.FAULT, ("left",), "in fault")


class Slips(Skill):
    """Fails on its first poll with a lost grasp."""

    skill_name = "slips"

    @dataclass
    class Params:
        """None."""

    def poll(self) -> Status:
        return self.fail(Failure(FailureKind.GRASP_LOST, "grasp lost (left)", ("left",)))


def test_a_failed_skill_journals_its_kind_in_its_outcome_and_its_event(tmp_path):
    journal = Journal(tmp_path / "journal.jsonl")
    root = py_trees.composites.Sequence("root", memory=True, children=[Slips("slip")])
    result = Runner(root, RunContext(journal=journal), RunOptions()).run()
    journal.close()
    assert result.outcome == "failure" and result.reason == "slip: grasp lost (left)"
    records = list(read_journal(tmp_path / "journal.jsonl"))
    outcome = next(r for r in records if r["type"] == "outcome" and r["node"] == "root/slip")
    assert (outcome["status"], outcome["kind"]) == ("FAILURE", "grasp_lost")
    event = next(r for r in records if r.get("event") == "skill_failure")
    assert (event["reason"], event["kind"]) == ("grasp lost (left)", "grasp_lost")
