"""Journals from elsewhere: versions, corrupt lines, malformed records, pauses, cut-short runs."""

import io
import json

import pytest

from tracer_bt import replay as replay_module
from tracer_bt.journal import Journal, JournalError, read_journal
from tracer_bt.replay import MAX_PAUSE_S, Replay, play

STRUCTURE = [
    {"path": "r", "name": "root", "cls": "Sequence", "kind": "sequence", "depth": 0,
     "children": ["r/a", "r/b"]},
    {"path": "r/a", "name": "grasp\x1b[2J\nFAKE LINE", "cls": "Check", "kind": "leaf", "depth": 1},
    {"path": "r/b", "name": "b", "cls": "Check", "kind": "leaf", "depth": 1},
]  # fmt: skip
HEADER = {"type": "header", "format": 1, "tree": "t\x1b]0;owned\x07", "structure": STRUCTURE}


def status(tick, node, new, t=None):
    return {"type": "status", "tick": tick, "t": tick * 0.02 if t is None else t, "node": node,
            "old": "INVALID", "new": new}  # fmt: skip


SUMMARY = {"type": "summary", "tick": 3, "t": 0.06, "outcome": "success", "reason": "", "ticks": 4}


def write(tmp_path, *lines):
    path = tmp_path / "journal.jsonl"
    path.write_text("".join(f"{x if isinstance(x, str) else json.dumps(x)}\n" for x in lines))
    return path


def played(path, **kwargs):
    out = io.StringIO()
    play(Replay(path), out, speed=0, **kwargs)
    return out.getvalue()


def test_a_newer_format_is_refused_with_what_to_do(tmp_path):
    path = write(tmp_path, {**HEADER, "format": 2}, SUMMARY)
    with pytest.raises(
        JournalError, match=r"format 2 is newer than this tracer-bt reads \(format 1\); upgrade"
    ):
        Replay(path)
    with pytest.raises(JournalError, match="no journal format version"):
        Replay(write(tmp_path, {**HEADER, "format": "one"}))


def test_a_corrupt_middle_line_is_reported_by_number_and_replay_goes_on(tmp_path):
    path = write(
        tmp_path,
        HEADER,
        status(0, "r", "RUNNING"),
        '{"type": "sta',
        status(1, "r/b", "SUCCESS"),
        SUMMARY,
    )
    replay = Replay(path)
    assert replay.problems == [f"{path}:3: not JSON (Unterminated string starting at); skipped"]
    text = played(path)
    assert "tick 1" in text and "result: success (ok), 4 ticks" in text
    assert text.rstrip().endswith(
        f"warning: {path}:3: not JSON (Unterminated string starting at); skipped"
    )


def test_a_torn_last_line_says_the_run_stopped_mid_write(tmp_path):
    path = write(tmp_path, HEADER, status(0, "r", "RUNNING"), '{"type": "sta')
    problems = []
    assert [r["type"] for r in read_journal(path, problems)] == ["header", "status"]
    assert problems == [f"{path}:3: a torn last line (the run stopped mid-write); skipped"]


S = {"type": "status", "tick": 1, "node": "r", "new": "RUNNING"}
NEW = "a status record's 'new' is one of SUCCESS, FAILURE, RUNNING, INVALID, got {'x': 1}"
MALFORMED = [
    ([1, 2], "a record is a JSON object, got list"),
    (7, "a record is a JSON object, got int"),
    ('"status"', "a record is a JSON object, got str"),
    ({"tick": 1, "node": "r"}, "a record's 'type' is a string, got None"),
    ({**S, "tick": "abc"}, "'tick' is a whole number >= 0, got 'abc'"),
    ({**S, "tick": -3}, "'tick' is a whole number >= 0, got -3"),
    ({**S, "t": "soon"}, "'t' is a finite number of seconds, got 'soon'"),
    ({**S, "t": float("nan")}, "'t' is a finite number of seconds, got nan"),
    ({**S, "node": ["r"]}, "a status record names its node by path, got ['r']"),
    ({**S, "node": "r/zzz"}, "a status record for 'r/zzz', which is not in the header's tree"),
    ({**S, "new": {"x": 1}}, NEW),
    ({**S, "type": "label", "new": 5}, "a label record's 'new' is a string or null, got 5"),
]


@pytest.mark.parametrize(("record", "why"), MALFORMED)
def test_malformed_records_are_skipped_with_a_reason(tmp_path, record, why):
    path = write(
        tmp_path, HEADER, status(0, "r", "RUNNING"), record, status(2, "r", "SUCCESS"), SUMMARY
    )
    text = played(path)
    assert "result: success" in text
    warnings = [line for line in text.splitlines() if line.startswith("warning: ")]
    assert len(warnings) == 1 and why in warnings[0] and "skipped" in warnings[0]
    assert "[o] root" in played(path, at=2)  # the later records still count


@pytest.mark.parametrize(
    "structure",
    [
        "nope",
        [{"path": "r"}],
        [{**STRUCTURE[2], "path": ["r"]}],
        [{**STRUCTURE[2], "depth": "deep"}],
    ],
)
def test_a_malformed_structure_is_a_journal_error(tmp_path, structure):
    with pytest.raises(JournalError, match="cannot replay"):
        Replay(write(tmp_path, {**HEADER, "structure": structure}))


def test_a_cyclic_structure_draws_each_node_once(tmp_path):
    cyclic = [{**STRUCTURE[0], "children": ["r", "r/a"]}, STRUCTURE[1]]
    text = played(write(tmp_path, {**HEADER, "structure": cyclic}, status(0, "r", "RUNNING")), at=0)
    assert text.count("root") == 1


def test_long_pauses_are_clamped(tmp_path, monkeypatch):
    slept = []
    monkeypatch.setattr(replay_module.time, "sleep", slept.append)
    path = write(
        tmp_path, HEADER, status(0, "r", "RUNNING"), status(1, "r/b", "SUCCESS", t=1e9), SUMMARY
    )
    out = io.StringIO()
    play(Replay(path), out, speed=1.0)
    assert slept and max(slept) == MAX_PAUSE_S
    assert f"(1e+09 s of the run shortened to {MAX_PAUSE_S:g})" in out.getvalue()


def test_a_killed_run_is_marked_cut_short(tmp_path):
    path = write(tmp_path, HEADER, status(0, "r", "RUNNING"), status(5, "r/a", "RUNNING"))
    replay = Replay(path)
    assert replay.cut_short
    ending = "the run was cut short: the journal ends at tick 5 without a summary"
    assert ending in played(path) and ending in played(path, at=1)
    assert not Replay(write(tmp_path, HEADER, SUMMARY)).cut_short


def test_names_from_the_journal_cannot_drive_the_terminal(tmp_path):
    path = write(tmp_path, HEADER, status(0, "r/a", "FAILURE"),
                 {"type": "outcome", "tick": 0, "node": "r/a", "reason": "bad\x9b31m"})  # fmt: skip
    for text in (played(path), played(path, at=0)):
        assert "\x1b" not in text and "\x9b" not in text and "\x07" not in text
        assert "grasp\\x1b[2J\\nFAKE LINE" in text and "t\\x1b]0;owned\\x07" in text
        assert not any(line.startswith("FAKE LINE") for line in text.splitlines())


def test_a_journal_is_never_overwritten(tmp_path):
    first = Journal(tmp_path / "journal.jsonl")
    first.header(tree="one")
    first.close()
    with pytest.raises(JournalError, match="already exists: a journal holds one run"):
        Journal(tmp_path / "journal.jsonl")
    assert [r["tree"] for r in read_journal(tmp_path)] == ["one"]
