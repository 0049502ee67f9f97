"""The stop path on the real backends: MuJoCo physics and ABB over EGM (against the stub).

Each case injects one failure - a leaf whose ``halt()`` raises, a journal that fails when the
interrupt arrives, a leaf whose ``start()`` blocks the tick for 10 s - and checks that
``robot.stop()`` ran (within 0.5 s of the signal), the arms stand still on the next cycles, the
run ends interrupted (130) and its summary says why.
"""

import signal
import threading
import time

import numpy as np
import py_trees
import pytest
from tracer_bt.robots.models import cell_spec, home_joints

from tracer_bt.context import RunContext
from tracer_bt.journal import Journal
from tracer_bt.providers import RunOptions
from tracer_bt.runner import EXIT_INTERRUPTED, TICK_GRACE_S, Runner
from tracer_bt.testing import Misbehave, MoveJoints, ScriptedSkill

pytestmark = pytest.mark.usefixtures("absorb_stray_sigint")

HOME = home_joints()
STEP = np.array([1.0, 0.3, -0.5, 0.8, -0.6, 1.0])  # [rad] within the limits from home


class FullDisk(Journal):
    """A journal whose writes fail once ``full`` is set (the disk filled up)."""

    full = False

    def write(self, record):
        if self.full:
            raise OSError(28, "No space left on device")
        super().write(record)


@pytest.fixture(scope="module")
def model():
    return cell_spec().compile()


@pytest.fixture
def mujoco_robot(model):
    from tracer_bt.robots.mujoco import MujocoRobot

    robot = MujocoRobot(model, realtime=True)  # the signal comes on the wall clock
    yield robot
    robot.close()


@pytest.fixture
def abb_robot():
    from tests.robots.test_egm_link import start_cell

    robot, stub, _ = start_cell()
    yield robot
    robot.close()
    stub.close()


@pytest.fixture
def abb_process_robot():
    from tests.robots.test_egm_link import start_cell

    robot, stub, _ = start_cell(process=True)
    yield robot
    robot.close()
    stub.close()


def backend_of(robot):
    return "abb" if hasattr(robot, "driver") else "mujoco"


def timed_stop(robot):
    """Wrap ``robot.stop`` to note the wall time of each call."""
    calls, original = [], robot.stop

    def stop():
        calls.append(time.monotonic())
        return original()

    robot.stop = stop
    return calls


def still(robot):
    """Whether the arms stand still over the next cycles: commanded dq zero, and the measured
    joints move less than 0.05 deg in 60 ms (after 0.2 s for a controller's lag to settle; an
    arm still moving at 0.1 rad/s would move 0.3 deg)."""
    spin = getattr(robot, "spin", None)
    for wait in (0.2, 0.06):
        before = robot.state()
        time.sleep(wait) if backend_of(robot) == "abb" else spin(wait)
    after = robot.state()
    for a in ("left", "right"):
        moved = np.degrees(np.abs(before.arms[a].q - after.arms[a].q).max())
        if moved > 0.05:
            return False
        if not np.allclose(after.arms[a].dq, 0.0, atol=1e-6):
            return False
    return True


@pytest.mark.parametrize("backend", ["mujoco", "abb", "abb_process"])
@pytest.mark.parametrize("fault", ["raising halt", "failing journal", "blocking start"])
def test_stop_path_brakes_the_arms(request, tmp_path, backend, fault):
    robot = request.getfixturevalue(f"{backend}_robot")
    realtime = True
    stops = timed_stop(robot)
    move = MoveJoints("long move", MoveJoints.Params(arm="left", q=list(HOME["left"] + STEP)))
    bad = Misbehave(
        "bad",
        Misbehave.Params(
            block_start_s=10.0 if fault == "blocking start" else 0.0,
            raise_on_halt=fault == "raising halt",
        ),
    )
    later = py_trees.composites.Sequence(
        "later", memory=True, children=[ScriptedSkill("wait", ScriptedSkill.Params(ticks=3)), bad]
    )
    policy = py_trees.common.ParallelPolicy.SuccessOnAll()
    root = py_trees.composites.Parallel("both", policy=policy, children=[move, later])
    journal = FullDisk(tmp_path / "journal.jsonl")
    runner = Runner(root, RunContext(robot=robot, journal=journal), RunOptions(realtime=realtime))
    sent = []

    def interrupt():
        sent.append(time.monotonic())
        journal.full = fault == "failing journal"
        signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)

    threading.Timer(0.4, interrupt).start()
    result = runner.run()
    ended = time.monotonic()
    journal.full = False
    journal.close()
    assert result.exit_code == EXIT_INTERRUPTED and "SIGINT" in result.reason
    assert stops and stops[0] - sent[0] < 0.5, "no brake within 0.5 s of the signal"
    assert move.handle.error == "cancelled"  # braked mid-motion, not finished
    assert ended - sent[0] < TICK_GRACE_S + 2.0
    assert still(robot)
    summary = result.summary()
    assert summary.startswith("both: INTERRUPTED")
    expected = {
        "raising halt": "bad: halt: RuntimeError: bad cannot halt",
        "failing journal": "journal: OSError: [Errno 28] No space left on device",
        "blocking start": "a leaf blocked the tick",
    }[fault]
    assert expected in summary
