"""What the EGM timing figures mean, and the knobs that steady the loop (CPU, spin)."""

import os
import socket
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from tracer_bt.robots.abb.cycle_log import SEND_COLUMNS, CycleLog, SendLog
from tracer_bt.robots.abb.lateness import trace_late_messages
from tracer_bt.robots.abb.realtime import pace_until, pin_cpu, try_realtime
from tracer_bt.robots.abb.robot import AbbRobot
from tracer_bt.robots.abb.stub import EgmControllerStub, StubConfig
from tracer_bt.robots.models import home_joints

from tests.robots.test_abb import free_ports


def test_the_log_splits_receive_jitter_into_sender_delivery_and_reply():
    log = CycleLog(0.004)
    # sender sends every 4 ms except one 1 ms late send (row 5); delivery 0.2 ms, one 2 ms
    # (row 8); the driver replies 0.1 ms after intake, the reply to row 3 never leaves
    stamps = 100.0 + 0.004 * np.arange(12)
    stamps[5] += 0.001
    delivery = np.full(12, 0.0002)
    delivery[8] = 0.002
    for i in range(12):
        wall = stamps[i] + delivery[i]
        perf = wall - 90.0  # another clock, the same pace
        row = log.intake(perf, wall, stamps[i])
        if i != 3:
            log.replied(row, perf + 0.0001)
    s = log.stats(skip=0)
    assert s["n"] == 11
    # sender: +1 ms then -1 ms around row 5, otherwise exact
    assert s["sender_max_interval_ms"] == pytest.approx(5.0)
    assert s["sender_p50_jitter_ms"] == pytest.approx(0.0, abs=1e-6)
    # intake: row 5 late by 1 ms, row 8 late by 1.8 ms: intervals 5, 3, 5.8, 2.2 ms
    assert s["max_interval_ms"] == pytest.approx(5.8)
    assert s["delivery_p50_ms"] == pytest.approx(0.2)
    assert s["delivery_max_ms"] == pytest.approx(2.0)
    assert s["reply_max_ms"] == pytest.approx(0.1, abs=1e-6)
    assert s["response_max_ms"] == pytest.approx(2.1, abs=1e-6)  # row 8: 2 ms + 0.1 ms


def test_the_log_keeps_the_last_messages_in_order_when_full():
    log = CycleLog(0.004, capacity=8)
    for i in range(20):
        log.intake(i * 0.004, 0.0, None)
    assert len(log) == 8
    s = log.stats(skip=0)
    assert s["n"] == 7 and s["max_interval_ms"] == pytest.approx(4.0)  # no wrap-around jump
    assert "sender_p99_jitter_ms" not in s  # no stamps (a controller without feedBack.time)


def test_pace_until_never_returns_early_and_spins_only_the_margin():
    for spin in (0.0, 0.002):
        deadline = time.perf_counter() + 0.005
        cpu0 = time.thread_time()
        pace_until(deadline, spin)
        assert time.perf_counter() >= deadline
        # sleeping costs no CPU; the spin costs at most its margin (plus a wake-up's worth)
        assert time.thread_time() - cpu0 < spin + 0.001


def test_pin_cpu_pins_the_calling_thread_only_and_reports_a_refusal():
    cpu = max(os.sched_getaffinity(0))
    before = os.sched_getaffinity(0)
    seen = {}

    def pinned():
        seen["note"] = pin_cpu(cpu)
        seen["affinity"] = os.sched_getaffinity(0)

    t = threading.Thread(target=pinned)
    t.start()
    t.join()
    assert seen == {"note": f", CPU {cpu}", "affinity": {cpu}}
    assert os.sched_getaffinity(0) == before
    assert pin_cpu(None) == ""
    assert "CPU 4096 refused" in pin_cpu(4096)


def test_the_egm_process_runs_its_loop_on_the_cpu_asked_and_times_the_stub_link():
    cpu = max(os.sched_getaffinity(0))
    ports = free_ports()
    stub = EgmControllerStub(StubConfig(ports=ports, start_q=home_joints())).start()
    robot = AbbRobot(
        ports,
        controller=stub.addresses,
        process=True,
        connect_timeout_s=15,
        egm_cpu=cpu,
        missing_cycles=250,  # pinned at normal priority, a loaded CPU can hold it up (no escape)
    )
    try:
        time.sleep(0.6)
        pid = robot.driver._child.pid
        allowed = {
            (task / "status").read_text().split("Cpus_allowed_list:")[1].split()[0]
            for task in Path(f"/proc/{pid}/task").iterdir()
        }
        assert str(cpu) in allowed  # the loop thread; the main thread waits anywhere
        s = robot.driver.cycle_stats("left")
        # the stub stamps each message as it leaves: delivery over loopback is positive and
        # short, and the driver answers each message (real UDP, real processes)
        assert 0.0 < s["delivery_p50_ms"] < 50.0
        assert 0.0 < s["reply_p50_ms"] < 50.0
        assert s["response_p50_ms"] == pytest.approx(
            s["delivery_p50_ms"] + s["reply_p50_ms"], rel=0.5
        )
        assert not robot.faults()
    finally:
        robot.close()
        stub.close()


def test_a_late_link_shows_in_delivery_not_in_the_senders_timing():
    ports = free_ports()
    config = StubConfig(ports=ports, start_q=home_joints(), latency_s=0.02)
    stub = EgmControllerStub(config).start()
    robot = AbbRobot(ports, controller=stub.addresses, connect_timeout_s=2, missing_cycles=50)
    try:
        time.sleep(0.5)
        s = robot.driver.cycle_stats("left")
        # the stub holds each message 20 ms (the network) and stamps it as if sent unheld
        assert 20.0 <= s["delivery_p50_ms"] < 30.0
        # ... and still on its ticks: the 20 ms are not the sender's (a loaded host makes the
        # in-process stub's own ticks irregular by 1.5-2 ms at the median)
        assert s["sender_p50_jitter_ms"] < 5.0
    finally:
        robot.close()
        stub.close()


def _two_sided_logs(n=40, cycle=0.004):
    """A stub's tick log and the driver's log of the left arm: every message sent 0.05 ms
    after its tick, delivered 0.1 ms later, taken in 0.02 ms after the driver woke.
    """
    ticks, rows = SendLog(), CycleLog(cycle)
    for k in range(n):
        due = 10.0 + k * cycle
        ticks.tick(due, due, 0.0)
        ticks.sent(0, due + 5e-5, k + 1)
        woke = due + 1.5e-4
        rows.intake(woke + 2e-5, 0.0, None, k + 1, woke, 0.0)
    return ticks.rows(), rows.rows()


def test_each_late_message_is_traced_to_the_side_that_lost_the_time():
    ticks, rows = _two_sided_logs()
    # message 15: the stub woke 2 ms late and the kernel never saw it runnable (the host);
    # message 25: delivered 3 ms late while the driver's thread waited runnable (this guest)
    d = {c: i for i, c in enumerate(SEND_COLUMNS)}
    ticks[14, [d["woke"], d["sent_left"]]] += 0.002
    rows[14, [0, 5]] += 0.002  # ... so it arrived 2 ms late too
    rows[24, [0, 5]] += 0.003
    rows[24, 6] = 0.0028
    out = trace_late_messages(rows, ticks, 0, skip=0)
    assert out["matched"] == 39
    # each late message makes two intervals off by its lateness (one long, one short)
    assert out["events"] == 4
    assert out["n_sender_wake_host"] == 2 and out["n_delivery_guest"] == 2
    assert out["ms_sender_wake_host"] == pytest.approx(4.0)
    worst = out["worst"][0]
    assert worst["cause"] == "delivery_guest" and worst["interval_off_ms"] == pytest.approx(3.0)
    assert worst["delivery_ms"] == pytest.approx(3.1)  # 0.1 ms of the link + 3 ms late


def test_a_tick_the_stub_skipped_is_the_grid_not_a_late_message():
    ticks, rows = _two_sided_logs()
    keep = np.arange(len(rows)) != 20  # the 21st tick never happened (a host stall)
    out = trace_late_messages(rows[keep], ticks[keep], 0, skip=0)
    assert out["events"] == 1 and out["n_grid"] == 1
    assert out["worst"][0]["grid_ms"] == pytest.approx(4.0)


def test_the_stub_ticks_on_a_fixed_grid_and_logs_each_send():
    ports = free_ports()
    stub = EgmControllerStub(StubConfig(ports=ports, start_q=home_joints())).start()
    try:
        time.sleep(0.3)
    finally:
        stub.close()
    t = stub.ticks.rows()
    d = {c: i for i, c in enumerate(SEND_COLUMNS)}
    steps = np.diff(t[:, d["due"]]) / 0.004
    # a controller's clock: every due time on the grid from the start, a skipped tick is a
    # whole number of cycles (a stall of the host), never a new phase
    assert len(t) > 40 and np.allclose(steps, np.round(steps), atol=1e-6) and steps.min() >= 1
    sent = t[1:, d["sent_left"]]  # the first tick has nothing built yet
    assert np.all(sent >= t[1:, d["woke"]]) and np.all(t[:, d["woke"]] >= t[:, d["due"]])
    assert np.array_equal(t[1:, d["seq_left"]], np.arange(1, len(t)))


def test_a_busy_loop_on_the_stubs_cpu_never_holds_up_the_second_arms_send():
    # The stub on one CPU with a receiver a priority above it, which spends 2 ms on each left
    # message before it looks at the right one (a slow driver). Two controllers would send
    # both at the tick regardless: so must the stub.
    cpu = max(os.sched_getaffinity(0))
    ports = free_ports()
    rx = {a: socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for a in ports}
    for a, s in rx.items():
        s.bind(("127.0.0.1", ports[a]))
        s.settimeout(0.5)
    stop = threading.Event()
    note = {}

    def slow_driver():
        note["rt"] = try_realtime(11) + pin_cpu(cpu)
        while not stop.is_set():
            try:
                rx["left"].recv(65536)
            except TimeoutError:
                continue
            end = time.perf_counter() + 0.002
            while time.perf_counter() < end:
                pass

    config = StubConfig(ports=ports, start_q=home_joints(), rt_priority=10, cpu=cpu)
    stub = EgmControllerStub(config)
    driver = threading.Thread(target=slow_driver, daemon=True)
    driver.start()
    stub.start()
    try:
        time.sleep(0.4)
    finally:
        stub.close()
        stop.set()
        driver.join(1.0)
        for s in rx.values():
            s.close()
    if "refused" in note["rt"] or "refused" in stub.scheduling:
        pytest.skip("real-time scheduling is not permitted here")
    t = stub.ticks.rows()[5:]
    d = {c: i for i, c in enumerate(SEND_COLUMNS)}
    apart = (t[:, d["sent_right"]] - t[:, d["sent_left"]]) * 1000
    assert np.median(apart) < 0.5  # not the 2 ms the receiver spends on the left message


def test_the_stub_cli_saves_its_tick_log_at_exit(tmp_path):
    import subprocess
    import sys

    ports, path = free_ports(), tmp_path / "ticks.npy"
    command = [sys.executable, "-m", "tracer_bt", "abb-stub", "--duration", "0.6"]
    command += ["--left-port", str(ports["left"]), "--right-port", str(ports["right"])]
    command += ["--left-source-port", "0", "--right-source-port", "0"]
    done = subprocess.run([*command, "--timing-log", str(path)], capture_output=True, timeout=60)
    assert done.returncode == 0, done.stderr.decode()
    t = np.load(path)
    d = {c: i for i, c in enumerate(SEND_COLUMNS)}
    # at most 0.6 s at 250 Hz (and the CLI's start-up); a loaded host makes the stub skip ticks
    # of its grid (125 of 150 seen at load 10), so only the ceiling is a hard figure
    assert t.shape[1] == len(SEND_COLUMNS) and 20 <= len(t) <= 200
    # every tick after the first sends both arms
    assert np.all(np.isfinite(t[1:, [d["sent_left"], d["sent_right"]]]))
