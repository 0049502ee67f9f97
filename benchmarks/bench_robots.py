# ruff: noqa: E501  (result rows are kept one per line)
"""Robot stack speed: IK, Ruckig offline and online, the EGM loop, the MuJoCo arm scene.

Run: python benchmarks/bench_robots.py [--quick] [--egm-only] [--seconds 8]. Prints a table and
one JSON line. Targets (issue 3): IK median < 1 ms; 12-DoF trajectory < 50 us median; online
cycle < 20 us; EGM 250 Hz with p99 jitter < 1 ms; arm-only MuJoCo scene >= 5x real time. Each row
also gives a baseline measured in the same run (FK, raw Ruckig, a bare mj_step loop, the bare
loopback link under the same options) so that ratios survive slower machines. ``--egm-only``: the
EGM jitter study alone (about 80 s: each option, the bare link under it, the wake-up alone);
each EGM row traces its intervals off by more than 1 ms to the stub, the delivery or the driver
(robots.abb.lateness) and gives the host's steal time and CPU pressure over it; ``--rows
egm,egm_pin_spin`` runs only those.
"""

import argparse
import json
import socket
import time

import numpy as np
from tracer_bt.robots.gl import headless_gl

headless_gl()  # before mujoco is imported below


def _median_us(fn, n):
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return float(np.median(ts) * 1e6), float(np.percentile(ts, 99) * 1e6)


def bench_ik(n):
    from tracer_bt.robots.kinematics import arm_kinematics, top_down_pose

    k = arm_kinematics("left")
    rng = np.random.default_rng(0)
    seed = k.solve(top_down_pose([0.5, 0.1, 0.15], 0.0)).q
    targets = [
        top_down_pose([rng.uniform(0.22, 0.78), rng.uniform(-0.15, 0.5), rng.uniform(0, 0.35)],
                      rng.uniform(-1.5, 1.5))
        for _ in range(n)
    ]  # fmt: skip
    it = iter(targets)
    ik = _median_us(lambda: k.solve(next(it), seed), n)
    fk = _median_us(lambda: k.fk(seed), n)
    return {"ik_median_us": ik[0], "ik_p99_us": ik[1], "fk_median_us": fk[0]}


def bench_collision(n):
    from tracer_bt.robots import kinematics
    from tracer_bt.robots.collision import CollisionChecker
    from tracer_bt.robots.models import home_joints
    from tracer_bt.robots.motion import MotionStreamer

    checker = CollisionChecker()
    home = home_joints()
    one = _median_us(lambda: checker.problem(home), n)
    clock = [0.0]
    streamer = MotionStreamer(home, 0.004, lambda: clock[0], collisions=checker)
    step = np.array([0.6, 0.3, -0.4, 0.5, -0.3, 0.6])
    sign = [1.0]

    def command(move):
        """(call returns [s], plan ready [s]) of one command; the arms then stay at home."""
        t = time.perf_counter()
        h = move()
        returned = time.perf_counter() - t
        streamer.wait_planned()
        ready = time.perf_counter() - t
        assert h.error is None, h.error
        streamer.abort("benchmark")  # the clock stands still: the arms stay at home
        return returned, ready

    def joints():
        sign[0] = -sign[0]
        return streamer.move_joints({"left": home["left"] + sign[0] * step})

    p = kinematics.arm_kinematics("left").fk(home["left"]).position
    down = kinematics.top_down_pose([p[0], p[1], p[2] - 0.15], 0.0)
    checked = np.array([command(joints) for _ in range(20)])
    line = np.array(
        [command(lambda: streamer.move_poses({"left": down}, linear=True)) for _ in range(5)]
    )
    return {
        "collision_config_median_us": one[0],
        "move_joints_checked_median_ms": float(np.median(checked[:, 1])) * 1e3,
        "move_joints_return_median_us": float(np.median(checked[:, 0])) * 1e6,
        "linear_plan_median_ms": float(np.median(line[:, 1])) * 1e3,
        "linear_return_median_us": float(np.median(line[:, 0])) * 1e6,
    }


def bench_ruckig(n):
    import ruckig
    from tracer_bt.robots.limits import cell_limits
    from tracer_bt.robots.trajectory import plan_joint_motion

    lim = cell_limits()
    rng = np.random.default_rng(1)
    pairs = [(rng.uniform(-1, 1, 12), rng.uniform(-1, 1, 12)) for _ in range(n)]
    it = iter(pairs)
    ours = _median_us(lambda: plan_joint_motion(*next(it), lim), n)
    otg, inp, traj = ruckig.Ruckig(12), ruckig.InputParameter(12), ruckig.Trajectory(12)
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = (
        lim.velocity.tolist(),
        lim.acceleration.tolist(),
        lim.jerk.tolist(),
    )
    it = iter(pairs)

    def raw():
        a, b = next(it)
        inp.current_position, inp.target_position = a.tolist(), b.tolist()
        otg.calculate(inp, traj)

    raw_t = _median_us(raw, n)
    # online: a 4 ms control loop following a target
    on, oin, out = ruckig.Ruckig(12, 0.004), ruckig.InputParameter(12), ruckig.OutputParameter(12)
    oin.max_velocity, oin.max_acceleration, oin.max_jerk = (
        inp.max_velocity,
        inp.max_acceleration,
        inp.max_jerk,
    )
    oin.current_position, oin.target_position = [0.0] * 12, rng.uniform(-1, 1, 12).tolist()

    def cycle():
        on.update(oin, out)
        out.pass_to_input(oin)

    online = _median_us(cycle, n)
    # what our backends do every cycle: sample both arms' setpoints from the running motion
    from tracer_bt.robots.models import home_joints
    from tracer_bt.robots.motion import MotionStreamer

    clock = [0.0]
    streamer = MotionStreamer(home_joints(), 0.004, lambda: clock[0])
    streamer.move_joints({a: q + 0.3 for a, q in home_joints().items()})

    def stream_cycle():
        clock[0] += 0.004
        streamer.sample("left")
        streamer.sample("right")
        streamer.advance(0.004)

    stream = _median_us(stream_cycle, min(n, 200))
    return {
        "stream_cycle_median_us": stream[0],"traj12_median_us": ours[0], "traj12_p99_us": ours[1], "ruckig_raw_median_us": raw_t[0],
            "online_cycle_median_us": online[0], "online_cycle_p99_us": online[1]}  # fmt: skip


def bench_egm(
    seconds,
    rt_priority=None,
    planning=False,
    process=False,
    cpu=None,
    spin_us=0.0,
    tag=None,
    rendering=False,
):
    """The driver in this process, the stub in its own (as two controllers would be).

    ``planning``: a thread plans straight lines back to back meanwhile (the GIL contention a
    planning thread brings; the driver sets a 1 ms GIL switch interval against it).
    ``process``: the driver in its own process (robots.abb.process), fed over shared memory.
    ``cpu``: the EGM loop and the stub's loop on this CPU, the EGM loop one real-time priority
    above the stub (it runs the moment a message is sent), this process (planner, feeder) on
    the others. ``spin_us``: the stub sleeps until that long before each send, then spins.
    ``rendering``: a second thread renders the cell offscreen (224 x 224, software EGL) back to
    back meanwhile, as the camera of a run does; the frames rendered per second are reported.
    Besides the receive jitter (the driver's intake intervals, the figure of every earlier run)
    each row gives the sender's own jitter (the stub's stamps), delivery and reply times
    (robots.abb.cycle_log).
    """
    import os
    import signal
    import subprocess
    import sys
    import tempfile
    import threading

    from tracer_bt.robots.abb.lateness import trace_late_messages
    from tracer_bt.robots.abb.robot import AbbRobot
    from tracer_bt.robots.cartesian import plan_linear
    from tracer_bt.robots.kinematics import arm_kinematics, top_down_pose

    busy = threading.Event()
    frames = [0]
    ready = threading.Event()

    def render_frames():
        # Built before the EGM link starts: compiling the cell and making the GL context hold
        # the GIL for 0.3-0.5 s, a stall the feeder cannot hide (the setup of a run, not its
        # steady state).
        import mujoco
        from tracer_bt.robots.models import cell_spec

        model = cell_spec().compile()
        model.vis.quality.shadowsize = 0
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        renderer = mujoco.Renderer(model, height=224, width=224)
        ready.set()
        try:
            busy.wait()
            while busy.is_set():
                renderer.update_scene(data)
                renderer.render()
                frames[0] += 1
        finally:
            renderer.close()

    socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(2)]
    for s in socks:
        s.bind(("127.0.0.1", 0))
    ports = [s.getsockname()[1] for s in socks]
    for s in socks:
        s.close()
    affinity = os.sched_getaffinity(0)
    if cpu is not None:
        os.sched_setaffinity(0, (affinity - {cpu}) or affinity)  # inherited by our threads
    if rendering:
        threading.Thread(target=render_frames, daemon=True).start()
        ready.wait(60)
    stub_opts = ["--rt-priority", str(rt_priority)] if rt_priority else []
    stub_opts += ["--cpu", str(cpu)] if cpu is not None else []
    stub_opts += ["--spin-us", str(spin_us)] if spin_us else []
    ticks_path = os.path.join(tempfile.mkdtemp(prefix="egm_ticks_"), "ticks.npy")
    stub_opts += ["--timing-log", ticks_path]
    stub = subprocess.Popen(
        [sys.executable, "-m", "tracer_bt", "abb-stub", "--left-port", str(ports[0]),
         "--right-port", str(ports[1]), "--duration", str(seconds + 5),
         "--left-source-port", "0", "--right-source-port", "0", *stub_opts],
        stdout=subprocess.DEVNULL,
    )  # fmt: skip
    robot = AbbRobot(
        {"left": ports[0], "right": ports[1]},
        connect_timeout_s=15.0,
        rt_priority=rt_priority + 1 if rt_priority and cpu is not None else rt_priority,
        process=process,
        egm_cpu=cpu,
    )

    def plan_lines():
        q = robot.state().arms["left"].q
        p = arm_kinematics("left").fk(q).position
        down = top_down_pose([p[0], p[1], p[2] - 0.15], 0.0)
        while busy.is_set():
            plan_linear({"left": q}, {"left": down}, 0.004)

    if planning:
        threading.Thread(target=plan_lines, daemon=True).start()
    busy.set()
    try:
        home = {a: s.q for a, s in robot.state().arms.items()}
        step = np.array([0.4, 0.2, -0.3, 0.4, -0.3, 0.5])
        t_end = time.monotonic() + seconds
        t_cpu = _cpu_seconds(stub.pid)
        host0 = _host_counters()
        frames0 = frames[0]
        sign = 1.0
        while time.monotonic() < t_end:
            h = robot.move_joints(
                {"left": home["left"] + sign * step, "right": home["right"] - sign * step}
            )
            while not h.done and time.monotonic() < t_end:
                time.sleep(0.01)
            sign = -sign
        stub_cpu = (_cpu_seconds(stub.pid) - t_cpu) / seconds
        host = _host_delta(host0)
        driver_rows = {a: robot.driver.cycle_rows(a) for a in ("left", "right")}
        if tag is None:
            tag = "egm" + ("_plan" if planning else "") + ("_rt" if rt_priority else "")
            tag += "_proc" if process else ""
        stats = {
            f"{tag}_{a}_{k}": v
            for a in ("left", "right")
            for k, v in robot.driver.cycle_stats(a).items()
        }
        stats[f"{tag}_faults"] = len(robot.faults())
        stats[f"{tag}_driver_scheduling"] = robot.driver.scheduling
        stats[f"{tag}_stub_cpu_fraction"] = stub_cpu
        stats.update({f"{tag}_{k}": v for k, v in host.items()})
        if rendering:
            stats[f"{tag}_frames_per_s"] = (frames[0] - frames0) / seconds
    finally:
        busy.clear()
        robot.close()
        stub.send_signal(signal.SIGINT)  # it saves its tick log on the way out
        stub.wait(5)
        os.sched_setaffinity(0, affinity)
    ticks = np.load(ticks_path)
    os.remove(ticks_path)
    os.rmdir(os.path.dirname(ticks_path))
    for i, a in enumerate(("left", "right")):
        late = trace_late_messages(driver_rows[a], ticks, i)
        stats[f"{tag}_{a}_late"] = late
    return stats


def _host_counters():
    """Steal time per CPU [ms] (/proc/stat) and the CPU pressure stall total [ms]
    (/proc/pressure/cpu, "some": time some runnable task waited for a CPU).
    """
    import os

    tick_ms = 1000.0 / os.sysconf("SC_CLK_TCK")
    out = {}
    with open("/proc/stat") as f:
        for line in f:
            if line.startswith("cpu") and line[3].isdigit():
                name, *vals = line.split()
                out[f"steal_{name}_ms"] = int(vals[7]) * tick_ms
    try:
        with open("/proc/pressure/cpu") as f:
            out["psi_cpu_some_ms"] = int(f.readline().split("total=")[1]) / 1000.0
    except (OSError, IndexError):
        pass
    return out


def _host_delta(before):
    """What :func:`_host_counters` grew by since ``before``."""
    return {k: v - before.get(k, 0.0) for k, v in _host_counters().items()}


def _cpu_seconds(pid):
    """User + system CPU time [s] of process ``pid`` so far (Linux /proc)."""
    import os

    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _udp_sender(port, cycle_s, n, rt_priority, cpu, spin_s, out):
    """Send ``n`` datagrams every ``cycle_s`` (each carries its send time); report the times."""
    import struct

    from tracer_bt.robots.abb.realtime import pace_until, pin_cpu, try_realtime

    try_realtime(rt_priority)
    pin_cpu(cpu)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    payload = bytearray(200)
    sent, due = np.zeros(n), np.zeros(n)
    t = time.perf_counter() + 0.05
    cpu0 = time.process_time()
    for i in range(n):
        t += cycle_s
        pace_until(t, spin_s)
        now = time.perf_counter()
        struct.pack_into("<d", payload, 0, now)
        s.sendto(payload, ("127.0.0.1", port))
        sent[i], due[i] = now, t
    s.close()
    out.put((sent.tolist(), due.tolist(), (time.process_time() - cpu0) / (n * cycle_s)))


def bench_udp_floor(seconds, rt_priority=10, cycle_s=0.004, cpu=None, spin_us=0.0, tag="udp_floor"):
    """The loopback link alone: a bare sender process every ``cycle_s``, a bare receiver here.

    No EGM, no protobuf, no planning: the jitter this machine's scheduler and network stack
    give any two processes talking over UDP at 250 Hz (both SCHED_FIFO when allowed). The EGM
    rows are read against it: the driver cannot beat the link it listens on. Each datagram
    carries its send time, so the receive jitter splits into the sender's own (its wake-up) and
    the delivery (kernel and the receiver's wake-up). ``cpu``: both on that CPU, the receiver
    one priority above the sender (as ``bench_egm``); ``spin_us``: the sender spins that last
    part of each wait.
    """
    import multiprocessing
    import os
    import struct

    from tracer_bt.robots.abb.realtime import pin_cpu, try_realtime

    affinity = os.sched_getaffinity(0)
    rx_prio = rt_priority + 1 if rt_priority and cpu is not None else rt_priority
    prior = try_realtime(rx_prio)
    if "refused" in prior:
        rt_priority = rx_prio = 0
    prior += pin_cpu(cpu)
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    rx.settimeout(2.0)
    n = int(seconds / cycle_s)
    ctx = multiprocessing.get_context("spawn")
    out = ctx.Queue()
    args = (rx.getsockname()[1], cycle_s, n, rt_priority, cpu, spin_us * 1e-6, out)
    tx = ctx.Process(target=_udp_sender, args=args)
    host0 = _host_counters()
    tx.start()
    got, sent_at = [], []
    try:
        while len(got) < n:
            data = rx.recv(1024)
            got.append(time.perf_counter())
            sent_at.append(struct.unpack_from("<d", data)[0])
    except TimeoutError:
        pass
    finally:
        if rt_priority:
            os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
        os.sched_setaffinity(0, affinity)
        sent, due, tx_cpu = out.get(timeout=10)
        tx.join(5)
        rx.close()
    got, sent_at = np.array(got[10:]), np.array(sent_at[10:])
    sent, due = np.array(sent[10:]), np.array(due[10:])
    d, ds = np.diff(got), np.diff(sent)
    jitter, send_jitter = np.abs(d - cycle_s) * 1000, np.abs(ds - cycle_s) * 1000
    late, delivery = (sent - due) * 1000, (got - sent_at) * 1000
    return {
        f"{tag}_p50_jitter_ms": float(np.percentile(jitter, 50)),
        f"{tag}_p99_jitter_ms": float(np.percentile(jitter, 99)),
        f"{tag}_max_interval_ms": float(d.max() * 1000),
        f"{tag}_sender_p99_jitter_ms": float(np.percentile(send_jitter, 99)),
        f"{tag}_sender_p99_late_ms": float(np.percentile(late, 99)),
        f"{tag}_sender_max_late_ms": float(late.max()),
        f"{tag}_delivery_p50_ms": float(np.percentile(delivery, 50)),
        f"{tag}_delivery_p99_ms": float(np.percentile(delivery, 99)),
        f"{tag}_delivery_max_ms": float(delivery.max()),
        f"{tag}_sender_cpu_fraction": float(tx_cpu),
        f"{tag}_scheduling": prior,
        **{f"{tag}_{k}": v for k, v in _host_delta(host0).items()},
    }


def bench_timer(seconds, cpu, rt_priority=11, cycle_s=0.004):
    """The 250 Hz wake-up alone: a SCHED_FIFO thread on ``cpu`` sleeping to absolute deadlines.

    For each wake-up it reads how long the kernel saw it runnable but not running
    (``/proc/thread-self/schedstat``, run_delay). A late wake-up with no such wait was not held
    up by this kernel (another task, kernel preemption): its timer fired late, which on a
    virtual machine means the host did not run the vCPU; ``steal`` (/proc/stat) counts that time.
    """
    import os
    import threading

    from tracer_bt.robots.abb.realtime import pin_cpu, try_realtime

    out = {}

    def steal():
        with open("/proc/stat") as f:
            return next(int(x.split()[8]) for x in f if x.startswith(f"cpu{cpu} "))

    def loop():
        note = try_realtime(rt_priority) + pin_cpu(cpu)
        rows = np.zeros((int(seconds / cycle_s), 2))
        with open("/proc/thread-self/schedstat", "rb", buffering=0) as f:
            s0, t = steal(), time.perf_counter() + 0.01
            for i in range(len(rows)):
                t += cycle_s
                f.seek(0)
                waited = int(f.read().split()[1])
                time.sleep(max(t - time.perf_counter(), 0.0))
                rows[i, 0] = time.perf_counter() - t
                f.seek(0)
                rows[i, 1] = (int(f.read().split()[1]) - waited) * 1e-9
        out.update(rows=rows * 1000, steal=(steal() - s0) / os.sysconf("SC_CLK_TCK"), note=note)

    th = threading.Thread(target=loop)
    th.start()
    th.join()
    late, waited = out["rows"][:, 0], out["rows"][:, 1]
    big = late > 0.5
    return {
        "timer_p50_late_ms": float(np.percentile(late, 50)),
        "timer_p99_late_ms": float(np.percentile(late, 99)),
        "timer_max_late_ms": float(late.max()),
        "timer_late_over_0p5ms": int(big.sum()),
        "timer_late_over_0p5ms_total_ms": float(late[big].sum()),
        "timer_late_over_0p5ms_runnable_ms": float(waited[big].sum()),
        "timer_steal_ms": out["steal"] * 1000,
        "timer_scheduling": out["note"],
    }


def bench_mujoco(sim_seconds):
    import mujoco
    from tracer_bt.robots.models import cell_spec
    from tracer_bt.robots.mujoco import MujocoRobot

    model = cell_spec().compile()
    data = mujoco.MjData(model)
    steps = int(sim_seconds / model.opt.timestep)
    t = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data)
    bare = sim_seconds / (time.perf_counter() - t)
    robot = MujocoRobot(model)
    step = np.array([0.8, 0.3, -0.4, 0.6, -0.4, 0.8])
    q0 = {a: s.q for a, s in robot.state().arms.items()}
    t = time.perf_counter()
    sign = 1.0
    while robot.time < sim_seconds:
        h = robot.move_joints(
            {"left": q0["left"] + sign * step, "right": q0["right"] - sign * step}
        )
        robot.set_gripper("left", sign > 0)
        while not h.done and robot.time < sim_seconds:
            robot.spin(0.02)
        sign = -sign
    ours = robot.time / (time.perf_counter() - t)
    return {"mujoco_realtime_factor": ours, "mujoco_bare_step_realtime_factor": bare}


def _late_text(r, k, tag):
    """One arm's late intervals by cause (robots.abb.lateness) and the host's counters."""
    late = r.get(k + "late")
    if not late:
        return ""
    n = {c: late[f"n_{c}"] for c in ("sender_wake_host", "sender_wake_guest", "sender_work", "delivery_host", "delivery_guest", "driver", "grid")}  # fmt: skip
    steal = sum(v for key, v in r.items() if key.startswith(f"{tag}_steal_cpu"))
    return (
        f"; {late['events']} intervals off > 1 ms of {late['matched']}: stub's wake-up late {n['sender_wake_host']} (host) + {n['sender_wake_guest']} (runnable here), "
        f"stub's work {n['sender_work']}, delivery {n['delivery_host']} (host) + {n['delivery_guest']} (runnable here), driver {n['driver']}, grid {n['grid']}; "
        f"steal {steal:.0f} ms, CPU pressure {r.get(tag + '_psi_cpu_some_ms', 0):.0f} ms"
    )


def egm_rows(seconds, only=None):
    """The EGM loop while lines are planned, own process, SCHED_FIFO, and the bare loopback link
    under the same options, run side by side: as placed by the OS (the figure of record), EGM
    loop and stub on one CPU (the loop a priority above), and the stub spinning its last 0.5 ms.
    """
    import os

    pin = max(os.sched_getaffinity(0))
    runs = {
        "floor": lambda: bench_udp_floor(seconds, tag="udp_floor"),
        "floor_pin": lambda: bench_udp_floor(seconds, cpu=pin, tag="udp_floor_pin"),
        "floor_pin_spin": lambda: bench_udp_floor(seconds, cpu=pin, spin_us=500, tag="udp_floor_pin_spin"),
        "egm": lambda: bench_egm(seconds, rt_priority=10, planning=True, process=True),
        "egm_render": lambda: bench_egm(seconds, rt_priority=10, planning=True, process=True, rendering=True, tag="egm_render"),
        "egm_pin": lambda: bench_egm(seconds, rt_priority=10, planning=True, process=True, cpu=pin, tag="egm_pin"),
        "egm_pin_spin": lambda: bench_egm(seconds, rt_priority=10, planning=True, process=True, cpu=pin, spin_us=500, tag="egm_pin_spin"),
    }  # fmt: skip
    runs["timer"] = lambda: bench_timer(seconds, pin)
    chosen = set(runs) if only is None else set(only)
    unknown = chosen - set(runs)
    if unknown:
        raise SystemExit(f"--rows: unknown {sorted(unknown)}; choose from {sorted(runs)}")
    r = {"load_average_1min_before": os.getloadavg()[0], "egm_pinned_cpu": pin}
    for name, run in runs.items():
        if name in chosen:
            r.update(run())
    r["load_average_1min_after"] = os.getloadavg()[0]

    def egm(tag, label, floor):
        # the worse of the two arms' channels: the bar holds only if both are under it
        arm = max(("left", "right"), key=lambda a: r.get(f"{tag}_{a}_p99_jitter_ms", 0))
        k = f"{tag}_{arm}_"
        return (
            f"{label} ({arm}, the worse arm)",
            f"{r.get(k + 'p99_jitter_ms', 0):.3f} ms",
            "< 1 ms",
            f"{r.get(k + 'p99_jitter_ms', 0) / max(r.get(floor + '_p99_jitter_ms', float('nan')), 1e-9):.2f}x its link; p50 {r.get(k + 'p50_jitter_ms', 0):.3f}, max gap {r.get(k + 'max_interval_ms', 0):.1f} ms; "
            f"stub's own p99 {r.get(k + 'sender_p99_jitter_ms', 0):.3f}, delivery p99 {r.get(k + 'delivery_p99_ms', 0):.3f}, reply p99 {r.get(k + 'reply_p99_ms', 0):.3f} ms; stub CPU {r.get(tag + '_stub_cpu_fraction', 0):.0%}"
            + (
                f"; {r[tag + '_frames_per_s']:.0f} frames/s rendered"
                if tag + "_frames_per_s" in r
                else ""
            )
            + _late_text(r, k, tag),
        )

    def floor(tag, label):
        return (
            label,
            f"{r[tag + '_p99_jitter_ms']:.3f} ms",
            "",
            f"p50 {r[tag + '_p50_jitter_ms']:.3f}, max gap {r[tag + '_max_interval_ms']:.1f} ms; sender late p99 {r[tag + '_sender_p99_late_ms']:.3f} (max {r[tag + '_sender_max_late_ms']:.1f}), delivery p99 {r[tag + '_delivery_p99_ms']:.3f} ms; sender CPU {r[tag + '_sender_cpu_fraction']:.0%}; steal {sum(v for key, v in r.items() if key.startswith(tag + '_steal_cpu')):.0f} ms, CPU pressure {r.get(tag + '_psi_cpu_some_ms', 0):.0f} ms",
        )

    def response(tag, label):
        # the worse arm's send-to-reply: what the driver adds to a controller's own timing
        arm = max(("left", "right"), key=lambda a: r.get(f"{tag}_{a}_response_p99_ms", 0))
        k = f"{tag}_{arm}_"
        return (
            label + f" ({arm})",
            f"{r[k + 'response_p99_ms']:.3f} ms",
            "",
            f"p99; p50 {r[k + 'response_p50_ms']:.3f}, max {r[k + 'response_max_ms']:.2f} ms; delivery p99 {r[k + 'delivery_p99_ms']:.3f}, reply p99 {r[k + 'reply_p99_ms']:.3f} ms",
        )

    table = {
        "egm": lambda: egm("egm_plan_rt_proc", "EGM p99 jitter, lines planned, own process, SCHED_FIFO", "udp_floor"),
        "egm_render": lambda: egm("egm_render", "  the same, frames rendered meanwhile too (the bar's plans and renders)", "udp_floor"),
        "egm_pin": lambda: egm("egm_pin", f"  the same, EGM loop + stub on CPU {pin}, planner off it", "udp_floor_pin"),
        "egm_pin_spin": lambda: egm("egm_pin_spin", "  the same, the stub spins its last 0.5 ms", "udp_floor_pin_spin"),
        "response": lambda: response("egm_plan_rt_proc", "  send to reply, driver side (what a controller sees), as placed by the OS"),
        "response_pin_spin": lambda: response("egm_pin_spin", "  send to reply, driver side, pinned + spin"),
        "floor": lambda: floor("udp_floor", "bare loopback UDP link, 250 Hz (the floor)"),
        "floor_pin": lambda: floor("udp_floor_pin", f"  the same, sender + receiver on CPU {pin}"),
        "floor_pin_spin": lambda: floor("udp_floor_pin_spin", "  the same, the sender spins its last 0.5 ms"),
        "timer": lambda: (f"250 Hz wake-up alone, SCHED_FIFO sleep on CPU {pin}: p99 late", f"{r['timer_p99_late_ms']:.3f} ms", "", f"p50 {r['timer_p50_late_ms']:.3f}, max {r['timer_max_late_ms']:.1f} ms; {r['timer_late_over_0p5ms']} wake-ups > 0.5 ms late, {r['timer_late_over_0p5ms_total_ms']:.1f} ms, of it runnable here {r['timer_late_over_0p5ms_runnable_ms']:.1f} ms (the rest: the host); steal {r['timer_steal_ms']:.0f} ms"),
    }  # fmt: skip
    needs = {"response": "egm", "response_pin_spin": "egm_pin_spin"}
    rows = [row() for name, row in table.items() if needs.get(name, name) in chosen]
    rows.append(("load average (1 min), before / after", f"{r['load_average_1min_before']:.1f} / {r['load_average_1min_after']:.1f}", "", f"{os.cpu_count()} CPUs"))  # fmt: skip
    return r, rows


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--quick", action="store_true", help="fewer samples (CI smoke)")
    p.add_argument("--egm-only", action="store_true", help="only the EGM jitter and link rows")
    p.add_argument("--seconds", type=float, default=None, help="length of each EGM run [s] (8)")
    p.add_argument(
        "--rows",
        default=None,
        help="with --egm-only: the runs to do, e.g. egm,egm_pin_spin,floor (all)",
    )
    a = p.parse_args()
    n = 200 if a.quick else 1000
    egm_s = a.seconds or (1.5 if a.quick else 8.0)
    r, rows = {}, []
    if not a.egm_only:
        r.update(bench_ik(n))
        r.update(bench_ruckig(n))
        r.update(bench_collision(min(n, 300)))
        r.update(bench_egm(1.5 if a.quick else 4.0))
        r.update(bench_egm(1.5 if a.quick else 4.0, rt_priority=10))
        r.update(bench_egm(1.5 if a.quick else 4.0, planning=True))
        r.update(bench_egm(1.5 if a.quick else 4.0, planning=True, process=True))
        r.update(bench_mujoco(2.0 if a.quick else 5.0))
        rows = [
            ("IK median (top-down, workspace)", f"{r['ik_median_us']:.0f} us", "< 1000 us", f"{r['ik_median_us'] / r['fk_median_us']:.0f}x FK"),
            ("12-DoF trajectory (plan_joint_motion)", f"{r['traj12_median_us']:.1f} us", "< 50 us", f"{r['traj12_median_us'] / r['ruckig_raw_median_us']:.2f}x raw Ruckig"),
            ("online cycle Ruckig(12, 4 ms)", f"{r['online_cycle_median_us']:.1f} us", "< 20 us", ""),
            ("our stream cycle (sample 2 arms + advance)", f"{r['stream_cycle_median_us']:.1f} us", "< 20 us", "MotionStreamer"),
            ("collision check, one configuration", f"{r['collision_config_median_us']:.0f} us", "", "2 arms, 20 capsules"),
            ("move_joints incl. collision check", f"{r['move_joints_checked_median_ms']:.1f} ms", "", "every 20 ms of the motion"),
            ("move_joints call returns (plans on a thread)", f"{r['move_joints_return_median_us']:.0f} us", "< 1000 us", f"{r['move_joints_return_median_us'] / 1e3 / r['move_joints_checked_median_ms']:.3f}x its plan"),
            ("linear 0.15 m descent planned + checked", f"{r['linear_plan_median_ms']:.1f} ms", "", "IK every 4 ms cycle"),
            ("linear move call returns", f"{r['linear_return_median_us']:.0f} us", "< 1000 us", f"{r['linear_return_median_us'] / 1e3 / r['linear_plan_median_ms']:.4f}x its plan"),
            ("EGM rate, left", f"{r.get('egm_left_rate_hz', 0):.1f} Hz", "250 Hz", ""),
            ("EGM p99 cycle jitter, left", f"{r.get('egm_left_p99_jitter_ms', 0):.3f} ms", "< 1 ms", "normal scheduling"),
            ("EGM p99 cycle jitter, left, SCHED_FIFO", f"{r.get('egm_rt_left_p99_jitter_ms', 0):.3f} ms", "< 1 ms", r.get("egm_rt_driver_scheduling", "")),
            ("EGM p99 jitter, left, lines planned meanwhile", f"{r.get('egm_plan_left_p99_jitter_ms', 0):.3f} ms", "< 4 ms", f"{r.get('egm_plan_left_p99_jitter_ms', 0) / max(r.get('egm_left_p99_jitter_ms', 0), 1e-9):.2f}x idle; max gap {r.get('egm_plan_left_max_interval_ms', 0):.1f} ms"),
            ("EGM p99 jitter, left, lines planned, own process", f"{r.get('egm_plan_proc_left_p99_jitter_ms', 0):.3f} ms", "< 1 ms", f"{r.get('egm_plan_proc_left_p99_jitter_ms', 0) / max(r.get('egm_plan_left_p99_jitter_ms', 0), 1e-9):.2f}x in-process; p50 {r.get('egm_plan_proc_left_p50_jitter_ms', 0):.3f} vs {r.get('egm_plan_left_p50_jitter_ms', 0):.3f} ms"),
            ("MuJoCo arm scene", f"{r['mujoco_realtime_factor']:.1f}x real time", ">= 5x", f"{r['mujoco_realtime_factor'] / r['mujoco_bare_step_realtime_factor']:.2f}x bare mj_step"),
        ]  # fmt: skip
    egm_r, more = egm_rows(egm_s, a.rows.split(",") if a.rows else None)
    r.update(egm_r)
    rows += more
    w = max(len(x[0]) for x in rows)
    for name, value, target, ratio in rows:
        print(f"{name:<{w}}  {value:>18}  {target:>10}  {ratio}")
    print(json.dumps({k: round(v, 4) if isinstance(v, float) else v for k, v in r.items()}))


if __name__ == "__main__":
    main()
