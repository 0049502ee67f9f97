"""The EGM link trusts only its controller and faults, with the reason, when it is unhealthy."""

import socket
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tracer_bt.robots.abb.channel import EgmChannel, decode_feedback
from tracer_bt.robots.abb.health import LOSS_FAULT
from tracer_bt.robots.abb.robot import AbbRobot
from tracer_bt.robots.abb.stub import EgmControllerStub, StubConfig
from tracer_bt.robots.models import home_joints

from tests.robots.test_abb import free_ports
from tracer_bt.context import RunContext
from tracer_bt.errors import RobotError
from tracer_bt.journal import Journal, read_journal
from tracer_bt.providers import RunOptions
from tracer_bt.runner import EXIT_FAILURE, Runner
from tracer_bt.testing import MoveJoints

HOME = home_joints()
STEP = np.array([0.6, 0.3, -0.4, 0.5, -0.3, 0.6])


def start_cell(missing_cycles=50, process=False, **stub_config):
    """A stub on free ports and an AbbRobot trusting it (its EGM loop in a process or not)."""
    ports = free_ports()
    stub = EgmControllerStub(StubConfig(ports=ports, start_q=HOME, **stub_config)).start()
    robot = AbbRobot(
        ports,
        missing_cycles=missing_cycles,
        controller=stub.addresses,
        process=process,
        connect_timeout_s=15 if process else 2,
    )
    return robot, stub, ports


def wait_fault(robot, limit_s):
    end = time.perf_counter() + limit_s
    while not robot.faults():
        assert time.perf_counter() < end, f"no fault within {limit_s} s"
        time.sleep(0.002)
    return robot.faults()[0]


def test_binds_loopback_for_the_stub_and_refuses_the_wildcard():
    channel = EgmChannel(0, ("127.0.0.1", 0))
    try:
        assert channel.address[0] == "127.0.0.1"
    finally:
        channel.close()
    with pytest.raises(RobotError, match="not '0.0.0.0'.*every network"):
        EgmChannel(0, ("127.0.0.1", 0), bind_host="0.0.0.0")


def test_a_second_sender_is_ignored_and_the_watchdog_still_faults():
    robot, stub, ports = start_cell(missing_cycles=15)
    rogue = EgmControllerStub(StubConfig(ports=ports, start_q=HOME)).start()  # same targets
    try:
        h = robot.move_joints({"left": HOME["left"] + STEP})
        time.sleep(0.3)
        assert robot.driver.channels["left"].foreign > 30  # the rogue's feedback, dropped
        assert rogue.received["left"] == 0  # and it gets no commands
        stub.kill()
        killed = time.perf_counter()
        reason = wait_fault(robot, 0.2)
        assert (robot.driver.fault_at - killed) < 0.1
        assert "missing" in reason and "datagrams from other senders ignored" in reason
        while not h.done:
            time.sleep(0.005)
        assert h.error == reason and h.failure.kind == "fault"
    finally:
        robot.close()
        rogue.close()
        stub.close()


@pytest.mark.parametrize("loss", [0.3, 0.5])
def test_heavy_loss_faults_with_counts(loss):
    robot, stub, _ = start_cell(loss=loss, seed=1)
    try:
        start = time.perf_counter()
        robot.move_joints({"left": HOME["left"] + STEP})
        reason = wait_fault(robot, 3.0)
        assert f"fault at {LOSS_FAULT:.0%}" in reason and "of the last" in reason, reason
        assert time.perf_counter() - start < 1.0  # one loss window (0.4 s) and a little
        refused = robot.move_joints({"left": HOME["left"]})
        assert refused.failure.kind == "fault" and reason in refused.error
    finally:
        robot.close()
        stub.close()


def test_moderate_loss_warns_with_counts_and_moves_on():
    robot, stub, _ = start_cell(loss=0.1, seed=3)
    try:
        h = robot.move_joints({"left": HOME["left"] + STEP})
        while not h.done:
            time.sleep(0.01)
        time.sleep(1.0)  # a full loss window
        assert h.error is None and not robot.faults()
        assert any("loses" in w and "of the last" in w for w in robot.warnings())
        stats = robot.driver.link_stats()["left"]
        assert stats["lost"] > 0.05 * stats["received"]
    finally:
        robot.close()
        stub.close()


def test_a_blocked_arm_is_a_following_error_fault():
    robot, stub, _ = start_cell()
    try:
        stub.block("left")
        h = robot.move_joints({"left": HOME["left"] + STEP})
        reason = wait_fault(robot, 2.0)
        assert reason.startswith("left arm does not follow its commands: joint")
        assert "bound 3 deg" in reason
        while not h.done:
            time.sleep(0.005)
        assert h.failure.kind == "fault"
    finally:
        robot.close()
        stub.close()


def test_motors_off_is_a_fault():
    robot, stub, _ = start_cell()
    try:
        stub.motors_off()
        assert "motors off" in wait_fault(robot, 0.5)
    finally:
        robot.close()
        stub.close()


def test_a_dead_controllers_reason_reaches_the_run_result_and_journal(tmp_path):
    robot, stub, _ = start_cell(missing_cycles=15)
    journal = Journal(tmp_path / "journal.jsonl")
    move = MoveJoints("swing out", MoveJoints.Params(arm="left", q=list(HOME["left"] + STEP)))
    try:
        import threading

        threading.Timer(0.3, stub.kill).start()
        result = Runner(
            move, RunContext(robot=robot, journal=journal), RunOptions(realtime=True)
        ).run()
    finally:
        journal.close()
        robot.close()
        stub.close()
    assert result.exit_code == EXIT_FAILURE
    assert result.reason.startswith("swing out: EGM feedback from left"), result.reason
    assert "cancelled" not in result.reason
    faults = [
        r for r in read_journal(tmp_path / "journal.jsonl") if r.get("event") == "robot_fault"
    ]
    assert len(faults) == 1 and "missing" in faults[0]["reason"]


def test_garbage_from_the_controller_is_counted_not_fatal():
    robot, stub, ports = start_cell()
    try:
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        for _ in range(20):  # from another address: foreign
            sock.sendto(b"\x08\x01garbage", ("127.0.0.1", ports["left"]))
        sock.close()
        time.sleep(0.1)
        assert robot.driver.channels["left"].foreign >= 20 and not robot.faults()
    finally:
        robot.close()
        stub.close()


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=512))
def test_the_feedback_decoder_raises_only_value_error(buf):
    try:
        fb = decode_feedback(buf)
    except ValueError:
        return
    assert fb.joints_deg.shape == (6,) and np.all(np.isfinite(fb.joints_deg))


def test_tracer_bt_run_prints_the_link_warnings(tmp_path):
    import io
    from pathlib import Path

    from tracer_bt.launch import run_task

    ports = free_ports()
    stub = EgmControllerStub(StubConfig(ports=ports, start_q=HOME, loss=0.1, seed=5)).start()
    # The stub shares this process's GIL with the run's tick thread, so the driver shares it too
    # (the loop on a thread, not the default process): a stall then holds both, not one.
    extra = {"left_port": ports["left"], "right_port": ports["right"], "missing_cycles": 250}
    extra["egm_process"] = False
    extra.update({f"{a}_controller_port": stub.addresses[a][1] for a in ("left", "right")})
    tree = Path(__file__).parents[1] / "core" / "data" / "slow_task.yaml"
    out = io.StringIO()
    options = RunOptions(
        backend="abb", vlm="none", perception="none", run_dir=tmp_path / "run", extra=extra
    )
    try:
        result = run_task(str(tree), options, live=False, stream=out)
    finally:
        stub.close()
    assert result.outcome == "success", result.reason
    assert "warning: EGM link of left loses" in out.getvalue()
