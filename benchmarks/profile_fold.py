"""Where a fold's CPU goes: one ``tracer-bt run`` in this process, split by phase.

``bench_fold.py`` says how fast a fold is; this says what to work on. It runs the tree in
this process with thread CPU timers around the parts of a simulated run:

- ``mj_step`` with the cloth awake and asleep (MuJoCo's sleep: ``data.nv_awake``), and the
  steps' mean contact count;
- the Python of each ``MujocoRobot.step`` around ``mj_step`` (setpoints, gripper and
  instability checks, step hooks, the rest rule);
- camera renders, by the caller that asked (snapshots, perception, VLM asks): a render on the
  stepping thread that nobody asked for would show here;
- the rest of the main thread (the tick loop, tree, journal, imports) and the other threads
  (the motion planner: IK, Ruckig, collision checks);
- MuJoCo's own stage timers (wall clock: constraint, collision, ...).

    python benchmarks/profile_fold.py --seed 2
    python benchmarks/profile_fold.py --tree fold_dress --seed 1 --json split.json

Thread CPU (``time.thread_time``) is a system call on some VMs (~10-20 us), so phases called
every step (the Python of a step) carry that much overhead per call: compare them between
checkouts, not with ``mj_step``'s absolute figures.
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import sys
import tempfile
import time
import traceback
from pathlib import Path

from tracer_bt.robots.gl import headless_gl

headless_gl()  # before mujoco is imported below

import mujoco  # noqa: E402

_AWAKE_DOFS = 100  # nv_awake above this: the cloth (hundreds of vertex dofs) is awake


class Split:
    """Accumulated CPU seconds and calls per phase, filled by the patched functions."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = collections.defaultdict(float)
        self.calls: collections.Counter[str] = collections.Counter()
        self.contacts: dict[str, int] = collections.defaultdict(int)
        self.robots: list = []

    def add(self, phase: str, seconds: float) -> None:
        self.seconds[phase] += seconds
        self.calls[phase] += 1


def _patch(split: Split) -> None:
    """Wrap mj_step, MujocoRobot.step / __init__ and MujocoCamera.render with timers."""
    import tracer_bt.robots.mujoco.camera as camera
    import tracer_bt.robots.mujoco.robot as robot

    clock, step, mj_step = time.thread_time, robot.MujocoRobot.step, mujoco.mj_step
    init, render = robot.MujocoRobot.__init__, camera.MujocoCamera.render

    def timed_mj_step(model, data, *args):
        t0 = clock()
        mj_step(model, data, *args)
        phase = "mj_step, cloth awake" if data.nv_awake > _AWAKE_DOFS else "mj_step, cloth asleep"
        split.add(phase, clock() - t0)
        split.contacts[phase] += int(data.ncon)

    def timed_step(self):
        t0 = clock()
        step(self)
        split.add("robot step (mj_step included)", clock() - t0)

    def keep(self, *args, **kwargs):
        init(self, *args, **kwargs)
        split.robots.append(self)

    def timed_render(self, data, *args, **kwargs):
        t0 = clock()
        out = render(self, data, *args, **kwargs)
        frames = traceback.extract_stack(limit=5)[-2:-5:-1]
        caller = " < ".join(f"{Path(f.filename).stem}.{f.name}" for f in frames)
        split.add(f"render: {caller}", clock() - t0)
        return out

    mujoco.mj_step = timed_mj_step
    robot.MujocoRobot.step, robot.MujocoRobot.__init__ = timed_step, keep
    camera.MujocoCamera.render = timed_render


def profile(tree: str, seed: int, sets: list[str]) -> dict:
    """Run ``tree`` once with the timers; the split as a dict (seconds, %, calls)."""
    from tracer_bt.cli import main

    split = Split()
    _patch(split)
    cpu0, wall0, main0 = time.process_time(), time.perf_counter(), time.thread_time()
    with tempfile.TemporaryDirectory() as tmp:
        argv = ["run", tree, "--seed", str(seed), "-q", "--run-dir", str(Path(tmp) / "run")]
        code = main(argv + [a for kv in sets for a in ("--set", kv)])
    cpu, main_cpu = time.process_time() - cpu0, time.thread_time() - main0
    s = split.seconds
    awake, asleep = s["mj_step, cloth awake"], s["mj_step, cloth asleep"]
    renders = sum(v for k, v in s.items() if k.startswith("render"))
    phases = {
        "mj_step, cloth awake": awake,
        "mj_step, cloth asleep": asleep,
        "Python of the robot steps": s["robot step (mj_step included)"] - awake - asleep,
        "renders": renders,
        "rest of the main thread (tick loop, tree, imports)": main_cpu
        - s["robot step (mj_step included)"]
        - renders,
        "other threads (motion planning)": cpu - main_cpu,
    }
    out = {
        "tree": tree,
        "seed": seed,
        "exit": code,
        "cpu_s": round(cpu, 2),
        "wall_s": round(time.perf_counter() - wall0, 1),
        "load": round(os.getloadavg()[0], 1),
        "phases": {
            k: {"cpu_s": round(v, 3), "pct": round(100 * v / cpu, 1)} for k, v in phases.items()
        },
        "steps": {k: split.calls[k] for k in ("mj_step, cloth awake", "mj_step, cloth asleep")},
        "mean_contacts": {
            k: round(split.contacts[k] / max(1, split.calls[k]), 1) for k in split.contacts
        },
        "renders": {k[len("render: ") :]: split.calls[k] for k in s if k.startswith("render")},
    }
    if split.robots:
        data = split.robots[0].data
        out["mujoco_timers_wall_s"] = {
            name[len("mjTIMER_") :].lower(): round(float(data.timer[int(t)].duration), 3)
            for name, t in mujoco.mjtTimer.__members__.items()
            if name != "mjNTIMER" and data.timer[int(t)].number
        }
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--tree", default="fold_hoodie")
    parser.add_argument("--seed", type=int, default=2)
    parser.add_argument("--set", action="append", default=[], metavar="K=V", dest="sets")
    parser.add_argument("--json", help="also write the split here")
    args = parser.parse_args(argv)
    result = profile(args.tree, args.seed, args.sets)
    print(f"{args.tree} seed {args.seed}: {result['cpu_s']} CPU s, load {result['load']}")
    for phase, r in result["phases"].items():
        print(f"  {r['cpu_s']:8.2f} s {r['pct']:5.1f} %  {phase}")
    print(json.dumps(result))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=1))
    return 0 if result["exit"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
