"""The stop path: a raising halt, a failing journal or a blocking leaf never keep arms moving."""

import os
import signal
import threading
import time

import numpy as np
import py_trees
import pytest

from tracer_bt.context import RunContext
from tracer_bt.halt import TICK_GRACE_S
from tracer_bt.journal import Journal, read_journal
from tracer_bt.providers import RunOptions
from tracer_bt.runner import EXIT_FAILURE, EXIT_INTERRUPTED, Runner
from tracer_bt.testing import FakeRobot, Misbehave, MoveJoints, ScriptedSkill

pytestmark = pytest.mark.usefixtures("absorb_stray_sigint")

Status = py_trees.common.Status


class TimedRobot(FakeRobot):
    """A FakeRobot that notes when ``stop()`` is called (wall clock) and from which thread."""

    def __init__(self):
        super().__init__(max_speed=1.0)
        self.stopped_at: list[tuple[float, str]] = []

    def stop(self):
        self.stopped_at.append((time.monotonic(), threading.current_thread().name))
        return super().stop()


class FullDisk(Journal):
    """A journal whose writes fail after ``good`` records (a disk that filled up)."""

    def __init__(self, path, good):
        super().__init__(path)
        self.good = good

    def write(self, record):
        if self.records >= self.good:
            raise OSError(28, "No space left on device")
        super().write(record)


def parallel(*children):
    policy = py_trees.common.ParallelPolicy.SuccessOnAll()
    return py_trees.composites.Parallel("both", policy=policy, children=list(children))


def long_move():
    return MoveJoints("long move", MoveJoints.Params(arm="left", q=[3.0, 0, 0, 0, 0, 0]))


def misbehave(name="bad", **params):
    return Misbehave(name, Misbehave.Params(**params))


def at_rest(robot, spins=5):
    """The arms do not move on the next cycles."""
    before = {a: robot.q[a].copy() for a in robot.arms}
    for _ in range(spins):
        robot.spin(0.02)
    return all(np.array_equal(before[a], robot.q[a]) for a in robot.arms)


def stop_after(runner, seconds, reason="interrupted (test)"):
    threading.Timer(seconds, runner.request_stop, args=(reason,)).start()


def test_a_raising_halt_still_brakes_halts_the_others_and_reports(tmp_path):
    robot = TimedRobot()
    side = ScriptedSkill("side", ScriptedSkill.Params(ticks=10**9))
    root = parallel(long_move(), misbehave(raise_on_halt=True), side)
    journal = Journal(tmp_path / "journal.jsonl")
    runner = Runner(root, RunContext(robot=robot, journal=journal), RunOptions(realtime=True))
    stop_after(runner, 0.2)
    result = runner.run()
    journal.close()
    assert result.exit_code == EXIT_INTERRUPTED
    assert "bad: halt: RuntimeError: bad cannot halt" in result.reason
    assert robot.stopped_at and side.stops == 1  # the brake, and the other leaf's halt
    assert 0.1 < robot.q["left"][0] < 1.0 and at_rest(robot)
    assert all(n.status == Status.INVALID for n in root.iterate())
    records = list(read_journal(tmp_path / "journal.jsonl"))
    kinds = [r.get("event") or r["type"] for r in records]
    assert kinds.index("halt") < kinds.index("robot_stopped") < kinds.index("halt_problem")
    assert "INTERRUPTED" in result.summary()


def test_a_journal_that_fails_on_the_interrupt_still_brakes(tmp_path):
    robot = TimedRobot()
    journal = FullDisk(tmp_path / "journal.jsonl", good=10**9)
    runner = Runner(long_move(), RunContext(robot=robot, journal=journal), RunOptions())

    def fill_and_stop():
        journal.good = 0  # from now on every write fails
        runner.request_stop("interrupted (SIGINT)")

    root_robot_spin = robot.spin

    def spin(dt):  # fill the disk on the 20th tick, from inside the loop
        root_robot_spin(dt)
        if abs(robot.time - 0.4) < 1e-9:
            fill_and_stop()

    robot.spin = spin
    result = runner.run()
    journal.close()
    assert result.exit_code == EXIT_INTERRUPTED and result.reason.startswith("interrupted (SIGINT)")
    assert "journal: OSError" in result.reason
    assert robot.stopped_at and at_rest(robot)
    assert robot.q["left"][0] == pytest.approx(0.4, abs=0.03)


def test_a_journal_that_fails_mid_run_is_an_error_with_its_reason_and_a_brake(tmp_path):
    robot = TimedRobot()
    journal = FullDisk(tmp_path / "journal.jsonl", good=3)
    result = Runner(long_move(), RunContext(robot=robot, journal=journal), RunOptions()).run()
    journal.close()
    assert result.exit_code == EXIT_FAILURE and result.outcome == "error"
    assert result.reason.startswith("OSError: [Errno 28] No space left on device")
    assert robot.stopped_at and at_rest(robot)


def test_a_raising_stop_is_reported_not_raised():
    robot = FakeRobot()

    def broken_stop():
        raise RuntimeError("controller unreachable")

    robot.stop = broken_stop
    runner = Runner(long_move(), RunContext(robot=robot), RunOptions())
    stop_after(runner, 0.0)
    result = runner.run()
    assert result.exit_code == EXIT_INTERRUPTED
    assert "robot.stop(): RuntimeError: controller unreachable" in result.reason


def test_ctrl_c_brakes_within_half_a_second_while_a_leaf_blocks_the_tick(tmp_path):
    """A start() that sleeps 10 s: the signal brakes from the stop path's thread at once, and
    the blocking tick is aborted a grace period later (the run does not wait 10 s)."""
    robot = TimedRobot()
    moving = long_move()
    blocker = Misbehave("blocks", Misbehave.Params(block_start_s=10.0))
    root = py_trees.composites.Sequence(
        "root",
        memory=True,
        children=[ScriptedSkill("first", ScriptedSkill.Params(ticks=5)), blocker],
    )
    root = parallel(moving, root)
    journal = Journal(tmp_path / "journal.jsonl")
    runner = Runner(root, RunContext(robot=robot, journal=journal), RunOptions(realtime=True))
    sent = []

    def interrupt():
        sent.append(time.monotonic())
        signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)

    threading.Timer(0.4, interrupt).start()  # the blocker starts on tick 5 (0.1 s)
    before = signal.getsignal(signal.SIGINT)
    result = runner.run()
    journal.close()
    ended = time.monotonic()
    assert result.exit_code == EXIT_INTERRUPTED
    assert "a leaf blocked the tick" in result.reason and "SIGINT" in result.reason
    first_stop, thread = robot.stopped_at[0]
    assert first_stop - sent[0] < 0.5 and thread == "stop-path"  # braked while blocked
    assert ended - sent[0] < TICK_GRACE_S + 1.0  # not the 10 s of the blocking leaf
    assert moving.handle.cancelled and at_rest(robot)
    assert blocker.halts == 1 and not blocker.in_progress  # interrupted inside start(): halted
    records = list(read_journal(tmp_path / "journal.jsonl"))
    assert records[-1]["event"] == "robot_stopped" and records[-1]["at_rest"] is True
    assert signal.getsignal(signal.SIGINT) is before  # restored


@pytest.mark.skipif(os.name != "posix", reason="signals")
def test_a_second_ctrl_c_aborts_the_blocking_tick_at_once():
    robot = TimedRobot()
    runner = Runner(misbehave(block_start_s=10.0), RunContext(robot=robot), RunOptions())
    main = threading.main_thread().ident
    threading.Timer(0.2, signal.pthread_kill, args=(main, signal.SIGINT)).start()
    threading.Timer(0.3, signal.pthread_kill, args=(main, signal.SIGINT)).start()
    start = time.monotonic()
    result = runner.run()
    assert result.exit_code == EXIT_INTERRUPTED
    assert time.monotonic() - start < 0.3 + TICK_GRACE_S / 2
    assert runner.root.halts == 1  # the aborted start() is halted once, like any running leaf


def test_cli_ctrl_c_with_a_blocking_raising_leaf_exits_130_with_the_summary(tmp_path):
    """End to end: the real signal, the fake backend, a leaf that blocks 10 s and whose halt
    raises; the run ends within the grace period with the summary and a complete journal."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    tree = Path(__file__).parent / "data" / "blocking_task.yaml"
    run_dir = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-m", "tracer_bt", "run", str(tree), "--backend", "fake", "--vlm",
         "none", "--perception", "none", "--realtime", "--quiet", "--run-dir", str(run_dir)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )  # fmt: skip
    journal = run_dir / "journal.jsonl"
    try:
        end = time.monotonic() + 30
        while '"name":"blocks"' not in (journal.read_text() if journal.exists() else ""):
            assert time.monotonic() < end and proc.poll() is None, proc.stderr.read()
            time.sleep(0.05)
        time.sleep(0.3)  # blocks is now sleeping in start()
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=20)
        took = time.monotonic() - sent
    finally:
        proc.kill()
    assert proc.returncode == EXIT_INTERRUPTED, err
    assert "Traceback" not in err and took < TICK_GRACE_S + 3.0
    assert "INTERRUPTED (interrupted (SIGINT) (a leaf blocked the tick" in out
    assert "stubborn: halt: RuntimeError: stubborn cannot halt" in out
    records = [json.loads(line) for line in journal.read_text().splitlines()]
    kinds = [r.get("event") or r["type"] for r in records]
    assert kinds.index("halt") < kinds.index("robot_stopped") < kinds.index("summary")
    assert records[-1]["exit_code"] == EXIT_INTERRUPTED
