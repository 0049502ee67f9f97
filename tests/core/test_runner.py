"""The tick loop: outcomes, exit codes, halting on timeout, realtime pacing, action counting."""

import time

import py_trees
import pytest

from tracer_bt.context import RunContext
from tracer_bt.journal import Journal, read_journal
from tracer_bt.protocols import Measure
from tracer_bt.providers import ProviderError, RunOptions
from tracer_bt.runner import EXIT_FAILURE, EXIT_INTERRUPTED, EXIT_OK, Runner
from tracer_bt.tacot import Check, Gate
from tracer_bt.testing import FakeRobot, MoveJoints, ScriptedSkill

Status = py_trees.common.Status


def scripted(name, ticks=1, outcome="success", reason="scripted failure"):
    return ScriptedSkill(name, ScriptedSkill.Params(ticks=ticks, outcome=outcome, reason=reason))


def move(name, q0, arm="left"):
    return MoveJoints(name, MoveJoints.Params(arm=arm, q=[q0, 0, 0, 0, 0, 0]))


def seq(name, *children):
    return py_trees.composites.Sequence(name, memory=True, children=list(children))


def test_success_counts_ticks_actions_and_sim_time():
    robot = FakeRobot(max_speed=1.0)
    # 0.5 rad at 1 rad/s = 25 ticks of 20 ms; then 3 ticks of the scripted skill
    root = seq("root", move("reach", 0.5), scripted("wait", ticks=3))
    result = Runner(root, RunContext(robot=robot), RunOptions(rate_hz=50)).run()
    assert result.outcome == "success" and result.exit_code == EXIT_OK
    assert result.actions == 2
    assert result.ticks == 26 + 2  # the move ends on the tick after the 25th spin; then 3 ticks
    assert result.sim_time_s == pytest.approx(result.ticks / 50)
    assert robot.q["left"][0] == pytest.approx(0.5)
    assert robot.time == pytest.approx(result.sim_time_s)


def test_failure_reports_the_failed_leaf_reason():
    root = seq(
        "root",
        scripted("ok"),
        scripted("grasp", ticks=2, outcome="failure", reason="no grasp point"),
    )
    result = Runner(root, RunContext(), RunOptions()).run()
    assert result.exit_code == EXIT_FAILURE and result.outcome == "failure"
    assert result.reason == "grasp: no grasp point"
    assert result.actions == 1


def test_failure_reason_names_the_failed_skill_not_a_rejected_gate():
    # a selector whose gates reject (routing) and whose last branch's skill fails: the reason
    # a user needs is the skill's, although the rejected gates' conditions failed later in order
    failing = scripted("cuffs to hem", outcome="failure", reason="attempt 2: grasp lost (left)")
    root = py_trees.composites.Selector(
        "route",
        memory=True,
        children=[
            seq("fold", failing),
            Gate("hood?", Check("hood", "hood == 'yes'", lambda: False), scripted("never")),
        ],
    )
    result = Runner(root, RunContext(), RunOptions()).run()
    assert result.outcome == "failure"
    assert result.reason == "cuffs to hem: attempt 2: grasp lost (left)"


def test_success_measure_decides_the_exit_code():
    root = scripted("done")

    def failing():
        return Measure("final_fold", 0.2, 0.5, False)

    result = Runner(root, RunContext(), RunOptions(), measure=failing).run()
    assert result.status == "SUCCESS"
    assert result.exit_code == EXIT_FAILURE
    assert "final_fold" in result.reason and result.measure.value == 0.2


def test_timeout_halts_running_leaves_and_brakes_the_robot(tmp_path):
    robot = FakeRobot(max_speed=1.0)
    arm_move = move("long move", 3.0)  # needs 3 s; the timeout is 0.5 s
    side = scripted("side", ticks=10_000)
    root = py_trees.composites.Parallel(
        "both", policy=py_trees.common.ParallelPolicy.SuccessOnAll(), children=[arm_move, side]
    )
    journal = Journal(tmp_path / "journal.jsonl")
    context = RunContext(robot=robot, journal=journal)
    result = Runner(root, context, RunOptions(timeout_s=0.5)).run()
    journal.close()
    assert result.outcome == "timeout" and result.exit_code == EXIT_FAILURE
    assert result.ticks == 25
    assert side.stops == 1  # terminate(INVALID) reached the skill's halt()
    assert arm_move.handle.cancelled
    assert ("stop", None) in robot.calls
    assert robot.q["left"][0] == pytest.approx(0.5)  # stopped where it was: 25 ticks * 20 mrad
    assert all(n.status == Status.INVALID for n in root.iterate())
    records = list(read_journal(tmp_path / "journal.jsonl"))
    halt = next(r for r in records if r["type"] == "halt")
    assert set(halt["running"]) == {"both", "long move", "side"}
    stopped = next(r for r in records if r.get("event") == "robot_stopped")
    assert stopped["at_rest"] is True


def test_request_stop_from_another_thread_interrupts():
    root = scripted("forever", ticks=10**9)
    runner = Runner(root, RunContext(robot=FakeRobot()), RunOptions(rate_hz=200, realtime=True))
    import threading

    threading.Timer(0.1, runner.request_stop, args=("interrupted (test)",)).start()
    result = runner.run()
    assert result.exit_code == EXIT_INTERRUPTED
    assert result.reason == "interrupted (test)"
    assert root.stops == 1


def test_realtime_holds_the_rate():
    root = scripted("wait", ticks=10)
    start = time.monotonic()
    result = Runner(
        root, RunContext(robot=FakeRobot()), RunOptions(rate_hz=50, realtime=True)
    ).run()
    wall = time.monotonic() - start
    assert result.ticks == 10
    assert wall >= 9 * 0.02 * 0.95  # nine sleeps between ten ticks, at least


def test_gate_reject_keeps_branch_untouched_and_counts_no_action():
    never = scripted("never")
    root = py_trees.composites.Selector(
        "route",
        memory=True,
        children=[
            Gate("hood?", Check("hood", "hood == 'yes'", lambda: False), never),
            scripted("else"),
        ],
    )
    result = Runner(root, RunContext(), RunOptions()).run()
    assert result.outcome == "success"
    assert never.starts == 0 and result.actions == 1


def test_bad_options_raise_provider_errors():
    with pytest.raises(ProviderError, match="rate_hz"):
        RunOptions(rate_hz=0)
    with pytest.raises(ProviderError, match="timeout_s"):
        RunOptions(timeout_s=-1)


def test_a_leaf_that_raises_halts_and_reports_error():
    class Broken(py_trees.behaviour.Behaviour):
        def update(self):
            raise RuntimeError("sensor unplugged")

    robot = FakeRobot()
    root = py_trees.composites.Parallel(
        "p",
        policy=py_trees.common.ParallelPolicy.SuccessOnAll(),
        children=[move("m", 1.0), Broken("b")],
    )
    result = Runner(root, RunContext(robot=robot), RunOptions()).run()
    assert result.outcome == "error" and result.exit_code == EXIT_FAILURE
    assert "sensor unplugged" in result.reason
    assert ("stop", None) in robot.calls


class SlowThought(py_trees.behaviour.Behaviour):
    """Computes on a worker thread for 50 ms; exposes the future as ``background()``."""

    pool = __import__("concurrent.futures").futures.ThreadPoolExecutor(1)

    def initialise(self):
        self.future = self.pool.submit(time.sleep, 0.05)

    def background(self):
        return self.future

    def update(self):
        return Status.SUCCESS if self.future.done() else Status.RUNNING


def test_fast_mode_waits_for_background_work_so_it_takes_one_tick():
    for _ in range(3):  # the same tick count every time, whatever the thread timing
        robot = FakeRobot()
        root = seq("root", SlowThought("think"), SlowThought("think again"))
        result = Runner(root, RunContext(robot=robot), RunOptions()).run()
        assert result.outcome == "success"
        assert result.ticks == 3  # think: ticks 0-1; think again starts on 1, done on 2
        assert robot.time == pytest.approx(3 * 0.02)


def test_realtime_mode_does_not_wait_for_background_work():
    root = SlowThought("think")
    result = Runner(root, RunContext(), RunOptions(rate_hz=1000, realtime=True)).run()
    assert result.ticks > 10  # 50 ms of thinking at 1 kHz: the loop kept ticking


def test_halt_is_journalled_and_drawn_as_status_changes(tmp_path):
    """A replay or live view ends on the halted tree, not on its last running tick."""
    root = seq("root", move("long move", 3.0), scripted("after"))
    journal = Journal(tmp_path / "journal.jsonl")
    drawn = []
    result = Runner(
        root,
        RunContext(robot=FakeRobot(max_speed=1.0), journal=journal),
        RunOptions(timeout_s=0.2),
        display=lambda watch, changes, tick, t: drawn.append((tick, changes.status)),
    ).run()
    journal.close()
    assert result.outcome == "timeout" and result.ticks == 10
    records = list(read_journal(tmp_path / "journal.jsonl"))
    halt = next(i for i, r in enumerate(records) if r["type"] == "halt")
    after = [
        (r["node"], r["old"], r["new"], r["tick"]) for r in records[halt:] if r["type"] == "status"
    ]
    assert after == [
        ("root/long move", "RUNNING", "INVALID", 10),
        ("root", "RUNNING", "INVALID", 10),
    ]
    labels = [(r["node"], r["new"]) for r in records[halt:] if r["type"] == "label"]
    assert labels == [("root", "halted"), ("root/long move", "halted")]  # where it stopped
    tick, changes = drawn[-1]
    assert tick == 10 and [c["new"] for c in changes] == ["INVALID", "INVALID"]
    from tracer_bt.render import render_text
    from tracer_bt.replay import Replay

    final = render_text(list(Replay(tmp_path / "journal.jsonl").frames())[-1].view)
    assert final.splitlines()[:2] == [
        "[ ] root (sequence) [halted]",
        " |- [ ] long move (skill fake_move) [halted]",
    ]


class Blocking(py_trees.behaviour.Behaviour):
    """The mistake the runner must catch: waiting inside the tick."""

    def update(self):
        time.sleep(0.15)
        return Status.SUCCESS


def test_a_leaf_that_blocks_the_tick_is_named_in_the_journal(tmp_path):
    journal = Journal(tmp_path / "journal.jsonl")
    root = seq("root", scripted("quick", ticks=3), Blocking("blocks"), scripted("after"))
    # a 100 ms period: a loaded CI machine does not stretch a plain tick that far
    result = Runner(root, RunContext(journal=journal), RunOptions(rate_hz=10)).run()
    journal.close()
    assert result.outcome == "success" and result.slow_ticks == 1  # 150 ms > the 100 ms period
    slow = [r for r in read_journal(tmp_path / "journal.jsonl") if r.get("event") == "slow_tick"]
    assert len(slow) == 1 and slow[0]["tick"] == 2 and slow[0]["budget_ms"] == 100.0
    assert slow[0]["wall_ms"] >= 150.0 and slow[0]["ticked"] == ["quick", "blocks", "after"]
    assert "1 tick(s) took longer than the tick period" in result.summary()
    quick = Runner(scripted("quick", ticks=3), RunContext(), RunOptions(rate_hz=10)).run()
    assert quick.slow_ticks == 0 and "tick period" not in quick.summary()


class Hung(py_trees.behaviour.Behaviour):
    """Off-tick work that never finishes (a VLM server that stopped answering)."""

    def initialise(self):
        self.future = __import__("concurrent.futures").futures.Future()

    def background(self):
        return self.future

    def update(self):
        return Status.RUNNING


def test_a_stop_reaches_a_fast_run_waiting_for_hung_background_work():
    root = Hung("ask forever")
    runner = Runner(root, RunContext(robot=FakeRobot()), RunOptions())
    import threading

    threading.Timer(0.2, runner.request_stop, args=("interrupted (SIGINT)",)).start()
    start = time.monotonic()
    result = runner.run()
    assert result.exit_code == EXIT_INTERRUPTED and result.ticks == 1
    assert time.monotonic() - start < 5.0  # not the 120 s background limit
