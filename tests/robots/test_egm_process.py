"""EGM in its own process: streams the plan, and a fault on either side stops the arms."""

import time

import numpy as np
import pytest
from tracer_bt.robots.models import home_joints

from tests.robots.test_egm_link import start_cell

HOME = home_joints()
STEP = np.array([0.8, 0.3, -0.4, 0.6, 0.4, -0.8])


@pytest.fixture
def cell():
    robot, stub, _ = start_cell(process=True)
    yield robot, stub
    robot.close()
    stub.close()


def settle_speed(stub, arm="left", window=0.1):
    """How far [rad] the stub's arm moves in ``window`` seconds."""
    q0 = stub.arms[arm].q.copy()
    time.sleep(window)
    return float(np.abs(stub.arms[arm].q - q0).max())


def test_streams_a_motion_from_its_own_process(cell):
    robot, stub = cell
    assert robot.driver.scheduling.startswith("own process")
    h = robot.move_joints({"left": HOME["left"] + STEP})
    while not h.done:
        time.sleep(0.01)
    time.sleep(0.2)
    assert h.error is None and not robot.faults(), robot.faults()
    np.testing.assert_allclose(stub.arms["left"].q, HOME["left"] + STEP, atol=np.radians(0.05))
    np.testing.assert_allclose(robot.state().arms["left"].q, stub.arms["left"].q, atol=1e-4)


def test_a_dead_egm_process_faults_the_main_side(cell):
    robot, stub = cell
    h = robot.move_joints({"left": HOME["left"] + STEP})
    time.sleep(0.2)
    robot.driver._proc.kill()
    killed = time.perf_counter()
    while not any(f.startswith("EGM process died") for f in robot.faults()):
        assert time.perf_counter() - killed < 0.5, f"no fault for the death: {robot.faults()}"
        time.sleep(0.002)
    while not h.done:
        time.sleep(0.005)
    assert h.failure.kind == "fault"
    time.sleep(0.05)
    assert settle_speed(stub) == 0.0  # nobody commands the arm any more: it holds


def test_a_stalled_main_process_makes_the_egm_process_brake(cell):
    robot, stub = cell
    far = HOME["left"] + np.array([2.0, 0, 0, 0, 0, 0])  # 2 rad of the first joint: > 1.5 s
    robot.move_joints({"left": far})
    end = time.perf_counter() + 3.0
    while settle_speed(stub, window=0.02) < 1e-3:  # wait until it moves (planning under load)
        assert time.perf_counter() < end, "the arm never moved"
    robot.driver._stop.set()  # the feeder stops: as if the main process hung or died
    stalled = time.perf_counter()
    while settle_speed(stub, window=0.02) > 1e-6:
        assert time.perf_counter() - stalled < 1.5, "the EGM process did not brake"
    # braked (0.4 s to notice, then the brake) short of the goal, not run to the plan's end
    assert np.abs(stub.arms["left"].q - far).max() > 0.05


def test_the_feeder_runs_one_real_time_priority_below_the_egm_loop():
    import os

    from tracer_bt.robots.abb.robot import AbbRobot
    from tracer_bt.robots.abb.stub import EgmControllerStub, StubConfig

    from tests.robots.test_egm_link import free_ports

    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(1))
        os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
    except OSError:
        pytest.skip("real-time scheduling is not permitted here")
    ports = free_ports()
    stub = EgmControllerStub(StubConfig(ports=ports, start_q=HOME)).start()
    robot = AbbRobot(ports, controller=stub.addresses, process=True, rt_priority=10,
                     connect_timeout_s=15)  # fmt: skip
    try:
        feeder = robot.driver._feeder
        deadline = time.perf_counter() + 2.0
        while robot.driver.feeder_scheduling == "not started":
            assert time.perf_counter() < deadline
            time.sleep(0.01)
        assert robot.driver.feeder_scheduling == "SCHED_FIFO 9"
        assert os.sched_getscheduler(feeder.native_id) == os.SCHED_FIFO
        assert os.sched_getparam(feeder.native_id).sched_priority == 9
        assert os.sched_getscheduler(0) == os.SCHED_OTHER  # the feeder only, not its caller
    finally:
        robot.close()
        stub.close()


def test_the_egm_process_locks_its_memory_or_says_why_not(cell):
    robot, _ = cell
    deadline = time.time() + 2.0
    while robot.driver.scheduling == "own process" and time.time() < deadline:
        time.sleep(0.01)  # the note comes over the pipe once the loop starts
    note = robot.driver.scheduling
    status = open(f"/proc/{robot.driver._child.pid}/status").read()
    locked_kb = int(status.split("VmLck:")[1].split()[0])
    if "refused" in note:
        assert note.startswith("own process, mlockall refused (") and locked_kb == 0
    else:  # the interpreter, numpy and the message logs: tens of MB resident, all locked
        assert note.startswith("own process, memory locked") and locked_kb > 10_000
