"""Injected EGM and robot faults on the ABB backend against the stub: each ends as defined."""

import time

import numpy as np
import pytest
from tracer_bt.robots.abb.robot import AbbRobot
from tracer_bt.robots.abb.stub import EgmControllerStub, StubConfig
from tracer_bt.robots.models import home_joints

from tests.robots.test_abb import free_ports
from tracer_bt.context import RunContext
from tracer_bt.inject import Injector, parse_faults
from tracer_bt.journal import Journal, read_journal
from tracer_bt.providers import RunOptions
from tracer_bt.runner import EXIT_FAILURE, Runner
from tracer_bt.testing import MoveJoints

HOME = home_joints()
STEP = np.array([0.8, 0.3, -0.4, 0.6, 0.4, -0.8])


@pytest.mark.parametrize(
    ("faults", "expected"),
    [
        (["egm_loss=0.4"], "loses"),
        (["egm_disconnect@0.3"], "missing for"),
        (["egm_latency=0.2"], "missing for"),  # later than the 60 ms watchdog
        (["estop@0.4"], "emergency stop (injected at 0.4"),
    ],
)
def test_injected_fault_ends_the_run_with_its_reason_and_the_arms_at_rest(
    tmp_path, faults, expected
):
    ports = free_ports()
    stub = EgmControllerStub(StubConfig(ports=ports, start_q=HOME)).start()
    robot = AbbRobot(ports, missing_cycles=15, controller=stub.addresses)
    journal = Journal(tmp_path / "journal.jsonl")
    injector = Injector(parse_faults(faults), journal)
    there = list(HOME["left"] + STEP)
    back = MoveJoints("swing", MoveJoints.Params(arm="left", q=there))
    context = RunContext(robot=injector.wrap_robot(robot), journal=journal)
    try:
        result = Runner(back, context, RunOptions(realtime=True, timeout_s=5.0)).run()
        time.sleep(0.2)
        q0 = stub.arms["left"].q.copy()
        time.sleep(0.1)
        moved = float(np.abs(stub.arms["left"].q - q0).max())
    finally:
        journal.close()
        robot.close()
        stub.close()
    assert result.exit_code == EXIT_FAILURE and result.outcome == "failure", result.reason
    assert result.reason.startswith("swing: ") and expected in result.reason, result.reason
    assert moved < 1e-4  # braked and holding
    events = [r.get("event") for r in read_journal(tmp_path / "journal.jsonl")]
    assert "fault_injected" in events and "robot_fault" in events
    assert events.index("robot_stopped") > events.index("skill_failure")  # braked at the end
