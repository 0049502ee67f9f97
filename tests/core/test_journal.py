"""The run journal: JSON-safe values, per-tick flushing, what a run records, and replay."""

import io
import json

import numpy as np
import py_trees
import pytest

from tracer_bt.context import RunContext
from tracer_bt.geometry import Pose
from tracer_bt.journal import Journal, JournalError, read_journal, to_jsonable
from tracer_bt.launch import run_task
from tracer_bt.protocols import Measure
from tracer_bt.providers import RunOptions
from tracer_bt.replay import Replay, play
from tracer_bt.runner import Runner
from tracer_bt.skill import Skill
from tracer_bt.testing import ScriptedSkill

DATA = __import__("pathlib").Path(__file__).parent / "data"
Status = py_trees.common.Status


def test_to_jsonable_keeps_small_values_and_summarises_big_arrays(tmp_path):
    journal = Journal(tmp_path / "journal.jsonl", inline_limit=8)
    heat = np.linspace(0, 1, 100, dtype=np.float32).reshape(10, 10)
    journal.header(tree="t")
    journal.write({"type": "blackboard", "key": "heatmap", "value": heat})
    journal.write(
        {
            "type": "event",
            "pose": Pose(np.array([0.5, 0.1, 0.02])),
            "measure": Measure("final_fold", 0.75, 0.5, True),
            "point": np.array([1.5, 2.5]),
            "n": np.int64(3),
            "bad": float("nan"),
            "tags": {"b", "a"},
            "status": Status.RUNNING,
        }
    )
    journal.close()
    records = list(read_journal(tmp_path / "journal.jsonl"))
    summary = records[1]["value"]
    assert summary["shape"] == [10, 10] and summary["dtype"] == "float32"
    assert summary["min"] == 0.0 and summary["max"] == 1.0
    assert summary["mean"] == pytest.approx(0.5)
    saved = np.load(tmp_path / summary["file"])
    np.testing.assert_array_equal(saved, heat)
    event = records[2]
    assert event["pose"]["position"] == [0.5, 0.1, 0.02]
    assert event["pose"]["quaternion"] == [1.0, 0.0, 0.0, 0.0]
    assert event["measure"] == {
        "name": "final_fold",
        "value": 0.75,
        "threshold": 0.5,
        "passed": True,
        "detail": {},
    }
    assert event["point"] == [1.5, 2.5] and event["n"] == 3 and event["bad"] == "nan"
    assert event["tags"] == ["a", "b"] and event["status"] == "RUNNING"
    assert to_jsonable(object()).startswith("<object")


class PeekJournal(Skill):
    """On its third poll, reads the journal file from disk (what a crash would leave)."""

    seen: list = []

    def start(self):
        self.polls = 0

    def poll(self):
        self.polls += 1
        self.context.record("peek", n=self.polls)
        if self.polls < 3:
            return Status.RUNNING
        path = self.context.journal.path
        PeekJournal.seen = [json.loads(line) for line in path.read_text().splitlines()]
        return Status.SUCCESS


def test_every_tick_is_flushed_before_the_next(tmp_path):
    journal = Journal(tmp_path / "journal.jsonl")
    root = py_trees.composites.Sequence(
        "root",
        memory=True,
        children=[ScriptedSkill("first", ScriptedSkill.Params(ticks=1)), PeekJournal("peek")],
    )
    Runner(root, RunContext(journal=journal), RunOptions()).run()
    journal.close()
    seen = PeekJournal.seen
    assert seen[0]["type"] == "header"
    # peek polled on ticks 0, 1, 2 and read during tick 2: ticks 0 and 1 are on disk
    assert {r["tick"] for r in seen[1:]} >= {0, 1}
    assert [r["n"] for r in seen if r.get("event") == "peek"][:2] == [1, 2]
    assert {
        "type": "outcome",
        "node": "root/first",
        "status": "SUCCESS",
        "skill": "scripted",
    }.items() <= next(r for r in seen if r["type"] == "outcome").items()


def test_a_torn_last_line_is_skipped_and_bad_files_are_named(tmp_path):
    path = tmp_path / "journal.jsonl"
    path.write_text(
        '{"type":"header","format":1,"tree":"t"}\n{"type":"status","tick":0}\n{"type":"sta'
    )
    assert [r["type"] for r in read_journal(path)] == ["header", "status"]
    with pytest.raises(JournalError, match="no journal"):
        list(read_journal(tmp_path / "missing.jsonl"))
    path.write_text('{"type":"status"}\n')
    with pytest.raises(JournalError, match="not a header"):
        list(read_journal(path))


@pytest.fixture
def scripted_run(tmp_path):
    options = RunOptions(
        backend="fake",
        vlm="scripted",
        seed=7,
        run_dir=tmp_path / "run",
        extra={"vlm_answers": {"category": "towel", "folded": ["no", "yes"]}},
    )
    result = run_task(str(DATA / "scripted_task.yaml"), options, stream=io.StringIO())
    return result, list(read_journal(result.run_dir / "journal.jsonl"))


def test_a_run_journals_statuses_gates_outcomes_blackboard_and_events(scripted_run):
    result, records = scripted_run
    assert result.outcome == "success" and result.actions == 2
    header = records[0]
    assert header["tree"] == "scripted_task" and header["seed"] == 7
    assert header["session"]["backend"] == "fake"
    assert header["options"]["vlm"] == "scripted"
    assert header["blackboard"] == {"category": None, "folded": None}  # the declared defaults
    paths = [n["path"] for n in header["structure"]]
    assert "TA-CoT/structure layer/towel?/move arm" in paths

    def of(kind, **match):
        return [
            r for r in records if r["type"] == kind and all(r.get(k) == v for k, v in match.items())
        ]

    # gate decisions: the gate's own events and its label in the status records
    decisions = {(e["node"], e["decision"]) for e in of("event", event="gate")}
    assert decisions == {("tissue?", "reject"), ("towel?", "accept")}
    assert (
        of("status", node="TA-CoT/structure layer/tissue?", new="FAILURE")[0]["label"] == "reject"
    )
    assert of("label", node="TA-CoT/structure layer/tissue?/pull out", new="dormant")
    # feedback: verify failed once ("no"), one act, verify passed ("yes")
    labels = [r["new"] for r in of("label", node="TA-CoT/attribute layer/fold")]
    # ("feedback 0/3" shows only when the first answer takes a tick; the VLM runs on a thread)
    assert labels[-1] == "feedback 1/3"
    assert set(labels) <= {"dormant", "feedback 0/3", "feedback 1/3"}
    verify_failed = of(
        "outcome", node="TA-CoT/attribute layer/fold/verify folded/folded?", status="FAILURE"
    )
    assert len(verify_failed) == 1
    # blackboard writes of the VLM answers, in order
    assert [r["value"] for r in of("blackboard", key="folded")] == ["no", "yes"]
    assert [r["value"] for r in of("blackboard", key="category")] == ["towel"]
    # skills' own events, the snapshots, and the summary
    assert of("event", event="scripted_done", node="fold once")
    assert {e["path"] for e in of("event", event="snapshot")} == {"before.png", "after.png"}
    assert (result.run_dir / "before.png").read_bytes().startswith(b"\x89PNG")
    summary = of("summary")[0]
    assert summary["measure"]["name"] == "final_fold" and summary["measure"]["passed"] is True
    # ticks are non-decreasing through the file
    ticks = [r["tick"] for r in records[1:]]
    assert ticks == sorted(ticks)


def test_replay_rebuilds_the_tree_from_the_journal_alone(scripted_run):
    result, _ = scripted_run
    replay = Replay(result.run_dir)
    final = replay.view_at(10**6)
    assert final.status["TA-CoT"] == "SUCCESS"
    assert final.labels["TA-CoT/structure layer/towel?"] == "accept"
    assert final.labels["TA-CoT/attribute layer/fold"] == "feedback 1/3"
    # the VLM answers on a worker thread, so the tick the move starts at varies: look it up
    move = "TA-CoT/structure layer/towel?/move arm"
    started = next(
        r["tick"] for r in replay.records if r.get("node") == move and r.get("new") == "RUNNING"
    )
    at_start = replay.view_at(started)
    assert at_start.status[move] == "RUNNING"
    assert at_start.status["TA-CoT/attribute layer"] == "INVALID"
    assert at_start.labels["TA-CoT/attribute layer"] == "dormant"
    if started > 0:
        assert replay.view_at(started - 1).status[move] == "INVALID"
    out = io.StringIO()
    assert play(replay, out, at=started) == 1
    assert "move arm (skill fake_move)  <<< running" in out.getvalue()
    out = io.StringIO()
    frames = play(replay, out, speed=0)
    assert frames == len(list(replay.frames())) >= 4
    assert out.getvalue().rstrip().endswith(f"result: success (ok), {result.ticks} ticks")
    with pytest.raises(JournalError, match="tick must be >= 0"):
        replay.view_at(-1)
    out = io.StringIO()
    play(replay, out, at=10**6)
    last = replay.last_tick
    assert out.getvalue().startswith(
        f"scripted_task at tick {last} (the last: the run has ticks 0..{last})\n"
    )
    screen = io.StringIO()  # on a terminal: redrawn in place, each line cleared, never scrolled
    assert play(replay, screen, speed=0, tty=True) == frames
    drawn = screen.getvalue()
    assert (
        drawn.startswith("\x1b[H\x1b[2Jscripted_task  tick 0") and drawn.count("\x1b[H") == frames
    )
    assert all(len(line) < 80 for line in drawn.split("\x1b[K\n"))
