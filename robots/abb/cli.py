"""``tracer-bt abb-stub``: run the two simulated GoFa controllers (EGM over UDP on 127.0.0.1).

Start it, then ``tracer-bt run TREE --backend abb`` in another terminal (the same ports).
Ctrl-C ends it and prints what was exchanged.
"""

from __future__ import annotations

import argparse
import gc
import sys
import time

__all__ = ["EXAMPLES", "HELP", "add_arguments", "main"]

HELP = "run the ABB controller stub (EGM over UDP on loopback)"
EXAMPLES = """examples:
  tracer-bt abb-stub                              both arms at 250 Hz on the default ports
  tracer-bt abb-stub --loss 0.3 --latency-ms 5    a lossy, late link
  tracer-bt run fold_towel --backend abb          (in another shell) drive the stub"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the ``abb-stub`` verb."""
    parser.add_argument("--left-port", type=int, default=6510, help="left arm sensor port (6510)")
    parser.add_argument("--right-port", type=int, default=6511, help="right arm sensor port (6511)")
    add_src = parser.add_argument
    add_src("--left-source-port", type=int, default=6610, help="left controller's port (6610)")
    add_src("--right-source-port", type=int, default=6611, help="right controller's port (6611)")
    parser.add_argument("--cycle-ms", type=float, default=4.0, help="EGM cycle [ms] (4 = 250 Hz)")
    parser.add_argument(
        "--lag-ms", type=float, default=12.0, help="joint response time constant [ms]"
    )
    parser.add_argument("--loss", type=float, default=0.0, help="packet loss probability, 0..1")
    parser.add_argument("--latency-ms", type=float, default=0.0, help="extra feedback latency [ms]")
    add = parser.add_argument
    add("--die-after", type=float, default=None, metavar="S", help="go silent after S seconds")
    add("--duration", type=float, default=None, metavar="S", help="exit after S seconds")
    add("--seed", type=int, default=0, help="seed of packet loss")
    add("--rt-priority", type=int, default=None, metavar="N", help="SCHED_FIFO priority (Linux)")
    add("--cpu", type=int, default=None, metavar="N", help="run the stub loop on CPU N only")
    add("--spin-us", type=float, default=0.0, metavar="US", help="spin the last US before a send")
    add("--timing-log", default=None, metavar="FILE.npy", help="save each tick's timing at exit")


def main(args: argparse.Namespace) -> int:
    """Run the stub until Ctrl-C (or ``--duration``); returns an exit code."""
    from tracer_bt.robots.abb.realtime import lock_memory, try_realtime
    from tracer_bt.robots.abb.stub import EgmControllerStub, StubConfig
    from tracer_bt.robots.models import home_joints

    if not 0.0 <= args.loss < 1.0:
        sys.stderr.write(f"--loss must be in [0, 1), got {args.loss}\n")
        return 2
    config = StubConfig(
        ports={"left": args.left_port, "right": args.right_port},
        cycle_s=args.cycle_ms / 1000.0,
        lag_s=args.lag_ms / 1000.0,
        loss=args.loss,
        latency_s=args.latency_ms / 1000.0,
        seed=args.seed,
        start_q=home_joints(),
        rt_priority=args.rt_priority,
        source_ports={"left": args.left_source_port, "right": args.right_source_port},
        cpu=args.cpu,
        spin_s=args.spin_us * 1e-6,
    )
    gc.freeze()  # all there is now lives as long as the process: collections skip it
    memory = lock_memory() if args.rt_priority else ""  # a real-time stub: no page faults
    stub = EgmControllerStub(config).start()
    # This thread takes the GIL when it wakes: at normal priority it can be preempted while
    # holding it, and the real-time stub thread then waits a whole time slice for it.
    try_realtime(args.rt_priority)
    sys.stdout.write(
        f"abb-stub: two EGM controllers on 127.0.0.1 -> sensor ports left {args.left_port}, "
        f"right {args.right_port}, {1 / config.cycle_s:.0f} Hz, loss {args.loss:.0%}, "
        f"latency {args.latency_ms:g} ms (Ctrl-C to stop)\n"
    )
    time.sleep(0.05)
    sys.stdout.write(f"abb-stub: scheduling: {stub.scheduling}{memory}\n")
    sys.stdout.flush()
    start = time.monotonic()
    try:  # wakes only for --die-after and --duration (each wake-up takes the stub's GIL)
        if args.die_after is not None:
            _sleep_until(start + args.die_after, start, args.duration)
            if args.duration is None or args.die_after < args.duration:
                stub.kill()
                sys.stdout.write("abb-stub: connection dropped (--die-after)\n")
                sys.stdout.flush()
        _sleep_until(start + (args.duration if args.duration is not None else float("inf")))
    except KeyboardInterrupt:
        pass
    finally:
        stub.close()
        if args.timing_log:  # robots.abb.cycle_log.SEND_COLUMNS, one row per tick
            import numpy as np

            np.save(args.timing_log, stub.ticks.rows())
    sys.stdout.write(
        f"abb-stub: sent {stub.sent}, received {stub.received}, dropped {stub.dropped}, "
        f"limit events { {a: s.limit_events for a, s in stub.arms.items()} }\n"
    )
    return 0


def _sleep_until(t: float, start: float = 0.0, duration: float | None = None) -> None:
    """Sleep until monotonic ``t``, or the end of ``duration`` from ``start`` if sooner."""
    if duration is not None:
        t = min(t, start + duration)
    while (left := t - time.monotonic()) > 0:
        time.sleep(min(left, 3600.0))  # Ctrl-C still interrupts it
