"""EGM on loopback: the driver streams Ruckig setpoints to the stub and guards the link."""

import socket
import sys
import time

import numpy as np
import pytest
from tracer_bt.robots.abb.driver import EgmDriver
from tracer_bt.robots.abb.robot import AbbRobot
from tracer_bt.robots.abb.stub import EgmControllerStub, StubConfig
from tracer_bt.robots.kinematics import top_down_pose
from tracer_bt.robots.models import home_joints

from tracer_bt.errors import RobotError
from tracer_bt.protocols import Robot

HOME = home_joints()


def free_ports():
    socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(2)]
    for s in socks:
        s.bind(("127.0.0.1", 0))
    ports = {"left": socks[0].getsockname()[1], "right": socks[1].getsockname()[1]}
    for s in socks:
        s.close()
    return ports


@pytest.fixture
def cell(request):
    kwargs = dict(getattr(request, "param", {}))
    # 50 cycles (200 ms) keeps a loaded CI machine (gaps of 100 ms were seen at load 5 on 2
    # cores) from faulting healthy links; the dead-link test uses the default, 15.
    missing = kwargs.pop("missing_cycles", 50)
    ports = free_ports()
    stub = EgmControllerStub(StubConfig(ports=ports, start_q=HOME, **kwargs)).start()
    robot = AbbRobot(ports, missing_cycles=missing, controller=stub.addresses)
    yield robot, stub
    robot.close()
    stub.close()


def wait(handle, limit_s=8.0):
    end = time.monotonic() + limit_s
    while not handle.done:
        assert time.monotonic() < end, f"{handle} did not finish"
        time.sleep(0.005)
    return handle


def test_connects_and_reports_the_stub_state(cell):
    robot, stub = cell
    assert isinstance(robot, Robot)
    assert sys.getswitchinterval() <= 0.001  # other threads yield the GIL to EGM every 1 ms
    s = robot.state()
    np.testing.assert_allclose(s.arms["left"].q, HOME["left"], atol=1e-6)  # degrees on the wire
    assert s.arms["left"].gripper_opening == pytest.approx(0.08)


def test_tracks_a_dual_arm_trajectory(cell):
    robot, stub = cell
    targets = {
        "left": top_down_pose([0.5, 0.2, 0.1], 0.3),
        "right": top_down_pose([0.55, -0.25, 0.05], -0.4),
    }
    h = robot.move_poses(targets)
    worst = 0.0
    while not h.done:
        time.sleep(0.01)
        for a in ("left", "right"):
            worst = max(
                worst, float(np.abs(robot.state().arms[a].q - robot.motion.sample(a)[0]).max())
            )
    assert h.error is None
    time.sleep(0.15)  # the stub's lag settles
    for a, target in targets.items():
        tcp = robot.state().arms[a].tcp.position
        assert np.linalg.norm(tcp - target.position) < 1e-3
    # following error while moving: the stub's 12 ms lag + one cycle delay at < 1.1 rad/s
    # (1.1 deg on an idle host; a late stub cycle at load 16 on 2 cores was seen at 4.7 deg)
    assert np.degrees(worst) < 6.0
    assert stub.received["left"] > 100 and stub.arms["left"].limit_events == 0


@pytest.mark.parametrize("cell", [{"loss": 0.1, "seed": 3}], indirect=True)
def test_tolerates_packet_loss(cell):
    robot, stub = cell
    goal = HOME["left"] + np.array([0.4, 0.1, -0.2, 0.3, 0.2, -0.4])
    h = wait(robot.move_joints({"left": goal}))
    time.sleep(0.15)
    assert h.error is None and not robot.faults()
    assert stub.dropped > 20
    np.testing.assert_allclose(robot.state().arms["left"].q, goal, atol=np.radians(0.05))


@pytest.mark.parametrize("cell", [{"missing_cycles": 15}], indirect=True)  # the default
def test_dead_stub_faults_and_stops_within_100ms(cell):
    robot, stub = cell
    step = np.array([0.6, 0.3, -0.4, 0.5, -0.3, 0.6])
    h = robot.move_joints({"left": HOME["left"] + step, "right": HOME["right"] - step})
    assert h.error is None
    time.sleep(0.15)
    stub.kill()
    killed = time.perf_counter()
    while not robot.faults():
        assert time.perf_counter() - killed < 0.1, "no fault within 100 ms"
        time.sleep(0.001)
    fault_ms = (robot.driver.fault_at - killed) * 1000
    # 15 cycles of 4 ms since the last feedback (which may be a late cycle or two before kill())
    assert 45 < fault_ms < 100
    assert "missing" in robot.faults()[0]
    wait(h, 2.0)
    assert h.error == robot.faults()[0]  # braked, not carried on, and the skill sees why
    assert h.failure.kind == "fault"
    assert robot.move_joints({"left": HOME["left"]}).error.startswith("robot is in fault")


def test_gripper_over_rapid_data(cell):
    robot, stub = cell
    wait(robot.set_gripper("right", True))
    assert robot.state().arms["right"].gripper_opening < 1e-3
    assert stub.arms["right"].close_gripper
    wait(robot.set_gripper("right", False))
    assert robot.state().arms["right"].gripper_opening == pytest.approx(0.08, abs=1e-3)


def test_driver_refuses_setpoints_beyond_limits():
    ports = free_ports()
    bad = {"value": HOME["left"].copy()}
    faults = []

    def setpoint(arm, t):
        return (bad["value"] if arm == "left" else HOME["right"]), False

    stub = EgmControllerStub(StubConfig(ports=ports, start_q=HOME)).start()
    driver = EgmDriver(ports, setpoint, on_fault=faults.append).start()
    try:
        driver.wait_connected()
        time.sleep(0.05)
        sent = driver.sent["left"]
        bad["value"] = HOME["left"] + np.array([0, 0, 1.0, 0, 0, 0])  # J3 past +85 deg
        time.sleep(0.05)
        assert faults and "beyond the limits" in faults[0] and "left_joint_3" in faults[0]
        assert driver.refused >= 1
        # nothing beyond the limits reached the controller
        assert stub.arms["left"].planned[2] <= np.radians(85) + 1e-9
        assert stub.arms["left"].limit_events == 0
        assert driver.sent["left"] >= sent
    finally:
        driver.close()
        stub.close()


def test_driver_refuses_a_jump_faster_than_the_datasheet():
    ports = free_ports()
    target = {"value": HOME["left"].copy()}
    faults = []
    stub = EgmControllerStub(StubConfig(ports=ports, start_q=HOME)).start()
    driver = EgmDriver(
        ports,
        lambda a, t: (target["value"] if a == "left" else HOME["right"], False),
        on_fault=faults.append,
    ).start()
    try:
        driver.wait_connected()
        time.sleep(0.03)
        target["value"] = HOME["left"] + np.array([0.3, 0, 0, 0, 0, 0])  # 0.3 rad in one cycle
        time.sleep(0.05)
        assert faults and "speed limit" in faults[0]
        assert abs(stub.arms["left"].planned[0] - HOME["left"][0]) < 1e-6
    finally:
        driver.close()
        stub.close()


def test_no_controller_is_a_clear_error():
    with pytest.raises(RobotError, match="no EGM feedback"):
        AbbRobot(free_ports(), connect_timeout_s=0.1)


@pytest.mark.parametrize("cell", [{"latency_s": 0.012}], indirect=True)
def test_tolerates_latency_below_the_watchdog(cell):
    robot, stub = cell
    goal = HOME["right"] + np.array([-0.3, 0.1, 0.2, -0.2, 0.1, 0.3])
    h = wait(robot.move_joints({"right": goal}))
    time.sleep(0.2)
    assert h.error is None and not robot.faults()
    np.testing.assert_allclose(robot.state().arms["right"].q, goal, atol=np.radians(0.05))


def test_open_abb_session_describes_the_link():
    from tracer_bt.robots.abb.session import open_abb

    from tracer_bt.providers import RunOptions

    ports = free_ports()
    stub = EgmControllerStub(StubConfig(ports=ports, start_q=HOME)).start()
    extra = {"left_port": ports["left"], "right_port": ports["right"], "missing_cycles": 5}
    extra.update({f"{a}_controller_port": stub.addresses[a][1] for a in ("left", "right")})
    session = open_abb(None, RunOptions(backend="abb", extra=extra))
    try:
        info = session.describe()
        assert info["backend"] == "abb" and info["ports"] == ports and info["missing_cycles"] == 5
        assert info["controllers"]["left"] == list(stub.addresses["left"])
        assert info["bound"]["left"] == ["127.0.0.1", ports["left"]]  # loopback, not 0.0.0.0
        assert session.world is None and session.realtime
        with pytest.raises(RobotError, match="no camera"):
            session.robot.camera()
    finally:
        session.close()
        stub.close()


def test_stub_cli_runs_and_reports(capsys):
    import argparse

    from tracer_bt.robots.abb import cli

    parser = argparse.ArgumentParser()
    cli.add_arguments(parser)
    ports = free_ports()
    args = parser.parse_args(
        [
            "--left-port",
            str(ports["left"]),
            "--right-port",
            str(ports["right"]),
            "--duration",
            "0.3",
            "--left-source-port",
            "0",
            "--right-source-port",
            "0",
        ]
    )
    assert cli.main(args) == 0
    out = capsys.readouterr().out
    assert "250 Hz" in out and "sent" in out
    assert cli.main(parser.parse_args(["--loss", "1.5", "--duration", "0.1"])) == 2


@pytest.mark.parametrize("cell", [{"missing_cycles": 15}], indirect=True)
def test_fault_reset_after_the_link_returns(cell):
    robot, stub = cell
    stub.kill()
    time.sleep(0.15)
    assert robot.faults()
    with pytest.raises(RobotError, match="still missing"):
        robot.reset_faults()
    stub.revive()
    time.sleep(0.05)
    robot.reset_faults()
    assert robot.faults() == ()
    goal = HOME["left"] + np.array([0.2, 0.1, -0.1, 0.2, 0.1, -0.2])
    h = wait(robot.move_joints({"left": goal}))
    time.sleep(0.15)
    assert h.error is None and not robot.faults()
    np.testing.assert_allclose(robot.state().arms["left"].q, goal, atol=np.radians(0.05))


def test_linear_descent_over_egm_stays_on_the_line(cell):
    robot, stub = cell
    wait(robot.move_poses({"left": top_down_pose([0.5, 0.25, 0.2], 0.0)}))
    time.sleep(0.1)
    h = robot.move_poses({"left": top_down_pose([0.5, 0.25, 0.01], 0.0)}, linear=True)
    worst = 0.0
    while not h.done:
        p = robot.state().arms["left"].tcp.position  # from the measured joints
        worst = max(worst, float(np.hypot(p[0] - 0.5, p[1] - 0.25)))
        time.sleep(0.005)
    time.sleep(0.15)
    assert h.error is None and not robot.faults()
    assert worst < 0.002  # the stub's lag trails along the line, it does not leave it
    assert robot.state().arms["left"].tcp.position[2] == pytest.approx(0.01, abs=5e-4)


def test_egm_streams_on_while_a_move_is_planned(cell):
    """The planning thread holds no lock the EGM thread needs: setpoints keep flowing (the arm
    standing still) while a plan is held at a gate, and the motion follows once it is ready.
    """
    import threading

    from tracer_bt.robots.collision import CollisionChecker

    robot, stub = cell
    entered, gate, real = threading.Event(), threading.Event(), CollisionChecker()

    class Gated:
        def motion_problem(self, at, duration):
            entered.set()
            assert gate.wait(10.0)
            return real.motion_problem(at, duration)

    robot.motion.collisions = Gated()
    q0 = robot.state().arms["left"].q
    goal = HOME["left"] + np.array([0.2, 0.1, -0.1, 0.2, 0.1, -0.2])
    h = robot.move_joints({"left": goal})
    assert entered.wait(5.0) and not h.done
    sent = dict(robot.driver.sent)
    time.sleep(0.3)  # 75 EGM cycles with the plan unfinished
    try:
        assert all(robot.driver.sent[a] - sent[a] > 30 for a in sent) and not robot.faults()
        np.testing.assert_allclose(robot.state().arms["left"].q, q0, atol=np.radians(0.01))
        assert not h.done and h.progress == 0.0
    finally:
        gate.set()
    wait(h)
    time.sleep(0.15)
    assert h.error is None and not robot.faults()
    np.testing.assert_allclose(robot.state().arms["left"].q, goal, atol=np.radians(0.05))


def test_gil_switch_interval_is_restored_on_close():
    before = sys.getswitchinterval()
    ports = free_ports()
    stub = EgmControllerStub(StubConfig(ports=ports, start_q=HOME)).start()
    robot = AbbRobot(ports)
    try:
        assert sys.getswitchinterval() == pytest.approx(min(before, 0.001))
    finally:
        robot.close()
        stub.close()
    assert sys.getswitchinterval() == pytest.approx(before)


def test_stub_counts_a_too_fast_command_but_not_a_late_cycle():
    from tracer_bt.robots.abb.stub import ArmSim

    config = StubConfig(lag_s=0.0, delay_cycles=0)
    arm = ArmSim("left", np.zeros(6), config)
    vmax = arm.limits.hard_velocity[0]  # [rad/s]
    # half the joint's top speed over one nominal cycle: within the limit
    arm.command(np.r_[0.5 * vmax * config.cycle_s, np.zeros(5)])
    arm.step()
    assert arm.limit_events == 0
    # a command that advanced by two cycles' worth arrives in a cycle that was two cycles late
    arm.command(arm.q + np.r_[1.8 * vmax * config.cycle_s, np.zeros(5)])
    arm.step(elapsed_s=2 * config.cycle_s)
    assert arm.limit_events == 0
    # the same jump in a punctual cycle is faster than the joint can go: clamped and counted
    arm.command(arm.q + np.r_[1.8 * vmax * config.cycle_s, np.zeros(5)])
    before = arm.q.copy()
    arm.step()
    assert arm.limit_events == 1
    assert arm.q[0] - before[0] == pytest.approx(vmax * config.cycle_s)
