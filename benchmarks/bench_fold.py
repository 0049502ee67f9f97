"""How fast a fold simulates: physics cost per step by solver and timestep, and whole folds.

Two parts, each measured side by side in one run (the machine is shared and noisy: compare
only the ratios of one run):

- ``physics``: CPU ms per ``mj_step`` and CPU s per simulated second (process time: the wall
  clock of a shared machine mostly measures the other processes) for the full cell (arms, table,
  the hoodie at rest) and for the cloth alone (the world's test fixture, during a scripted
  fold step, so contacts and grasps are live), for each (solver, timestep) variant, with
  MuJoCo's own stage timers (collision, constraint build, solver) and contact/row counts.
- ``fold``: ``tracer-bt run fold_hoodie --seed S`` end to end, wall and simulated time and the
  success measure, for this checkout and, with ``--baseline-python`` / ``--baseline-dir``,
  another one (e.g. the previous main in a git worktree with its own venv), alternating.

    python benchmarks/bench_fold.py physics
    python benchmarks/bench_fold.py fold --seeds 1 2 \
        --baseline-python ../base/.venv/bin/python --baseline-dir ../base
    python benchmarks/bench_fold.py all --json fold.json

A baseline checkout: ``git worktree add ../base REV && cp -a .venv ../base/.venv &&
../base/.venv/bin/python -m pip install -e ../base --no-deps``.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tracer_bt.robots.gl import headless_gl

headless_gl()  # before mujoco is imported below

import mujoco  # noqa: E402

#: (label, solver, timestep [s], sleep); the first (the cell before 4 ms and sleep) is the
#: reference of the ratios, the last is what the cell ships.
VARIANTS = (
    ("newton 2 ms", mujoco.mjtSolver.mjSOL_NEWTON, 0.002, False),
    ("cg 2 ms", mujoco.mjtSolver.mjSOL_CG, 0.002, False),
    ("cg 4 ms", mujoco.mjtSolver.mjSOL_CG, 0.004, False),
    ("newton 4 ms", mujoco.mjtSolver.mjSOL_NEWTON, 0.004, False),
    ("newton 4 ms+sleep", mujoco.mjtSolver.mjSOL_NEWTON, 0.004, True),
)
_STAGES = ("POS_COLLISION", "POS_MAKE", "CONSTRAINT")


def _timers(data: mujoco.MjData) -> dict[str, tuple[float, int]]:
    """MuJoCo's accumulated stage timers: stage -> (seconds, calls)."""
    out = {}
    for stage in _STAGES:
        timer = data.timer[getattr(mujoco.mjtTimer, f"mjTIMER_{stage}")]
        out[stage.lower()] = (float(timer.duration), int(timer.number))
    return out


def _stage_ms(before: dict, after: dict) -> dict[str, float]:
    """ms per call of each stage between two :func:`_timers` readings."""
    return {
        f"{k}_ms": 1e3 * (after[k][0] - before[k][0]) / max(1, after[k][1] - before[k][1])
        for k in after
    }


def _options(spec: mujoco.MjSpec, solver: int, dt: float, sleep: bool) -> None:
    spec.option.solver, spec.option.timestep = solver, dt
    bit = mujoco.mjtEnableBit.mjENBL_SLEEP
    spec.option.enableflags = (
        (spec.option.enableflags | bit) if sleep else (spec.option.enableflags & ~bit)
    )


def _full_cell(solver: int, dt: float, sleep: bool, seed: int):
    from tracer_bt.robots.models import cell_spec
    from tracer_bt.robots.world import make_world

    spec = cell_spec()
    make_world(spec, "cloth_hat", seed=seed, texture="plaid")
    _options(spec, solver, dt, sleep)
    model = spec.compile()
    return model, mujoco.MjData(model), None


def _fixture(solver: int, dt: float, sleep: bool, seed: int):
    from tracer_bt.robots.world import fixture_spec, make_world

    spec = fixture_spec(timestep=dt)
    world = make_world(spec, "cloth_hat", seed=seed, texture="plaid")
    _options(spec, solver, dt, sleep)
    model = spec.compile()
    data = mujoco.MjData(model)
    world.bind(model, data)
    return model, data, world


def _time_steps(model, data, seconds: float) -> dict:
    n = max(1, int(round(seconds / model.opt.timestep)))
    for _ in range(min(n, 25)):  # warm up (and let the cloth touch down)
        mujoco.mj_step(model, data)
    before = _timers(data)
    start, iterations = time.process_time(), 0
    for _ in range(n):
        mujoco.mj_step(model, data)
        iterations += int(data.solver_niter[0])
    cpu = time.process_time() - start
    return {
        "ms_per_step": round(1e3 * cpu / n, 3),
        "cpu_s_per_sim_s": round(cpu / (n * model.opt.timestep), 3),
        "ncon": int(data.ncon),
        "nefc": int(data.nefc),
        "solver_iter": round(iterations / n, 1),
        **{k: round(v, 3) for k, v in _stage_ms(before, _timers(data)).items()},
    }


def _time_fold_step(model, data, world) -> dict:
    from tracer_bt.robots.world.scripted import fold_step

    mujoco.mj_step(model, data)
    before = _timers(data)
    start = time.process_time()
    t0 = data.time
    fold_step(world, "hood_folded")
    cpu = time.process_time() - start
    sim = data.time - t0
    steps = sim / model.opt.timestep
    measure = world.measure("hood_folded")
    return {
        "ms_per_step": round(1e3 * cpu / max(steps, 1), 3),
        "cpu_s_per_sim_s": round(cpu / max(sim, 1e-9), 3),
        "ncon": int(data.ncon),
        "nefc": int(data.nefc),
        "solver_iter": float(data.solver_niter[0]),  # of the last step
        "hood_folded": bool(measure.passed),
        **{k: round(v, 3) for k, v in _stage_ms(before, _timers(data)).items()},
    }


#: What the folded layers cost, on the shipped variant's cloth at rest after a scripted hood
#: fold: (label, model edit). Diagnostics, not options: each changes how the cloth behaves
#: (docs/performance.md says what each did to a fold).
DIAGNOSTICS = (
    ("as shipped", lambda m: None),
    ("no self-collision", lambda m: m.flex_selfcollide.__setitem__(slice(None), 0)),
    ("self condim 1", lambda m: m.flex_condim.__setitem__(slice(None), 1)),
    ("sleep tolerance 0.02", lambda m: setattr(m.opt, "sleep_tolerance", 0.02)),
    ("solver tolerance 1e-6", lambda m: setattr(m.opt, "tolerance", 1e-6)),
)


def bench_folded_rest(seconds: float, seed: int) -> dict:
    """CPU per step of the folded cloth lying still, as shipped and under each diagnostic edit.

    The hood is folded onto the body by the scripted fold (a mocap grasp), then the cloth rests
    1 s; every row starts from that same state. Ratios are against "as shipped", in this run.
    """
    from tracer_bt.robots.world.scripted import fold_step

    _, solver, dt, sleep = VARIANTS[-1]
    model, data, world = _fixture(solver, dt, sleep, seed)
    mujoco.mj_step(model, data)
    fold_step(world, "hood_folded")
    for _ in range(int(1.0 / dt)):
        mujoco.mj_step(model, data)
    qpos, qvel = data.qpos.copy(), data.qvel.copy()
    rows = {}
    for label, edit in DIAGNOSTICS:
        m = _copy_model(model)
        edit(m)
        d = mujoco.MjData(m)
        d.qpos[:], d.qvel[:] = qpos, qvel
        mujoco.mj_forward(m, d)
        row = _time_steps(m, d, seconds)
        row["drift_mm"] = round(1e3 * float(abs(d.qpos - qpos).max()), 2)
        row["awake_trees"] = int(d.ntree_awake)
        rows[label] = row
    ref = rows["as shipped"]["cpu_s_per_sim_s"]
    for row in rows.values():
        row["speedup_vs_ref"] = round(ref / max(row["cpu_s_per_sim_s"], 1e-9), 2)
    return rows


def _copy_model(model: mujoco.MjModel) -> mujoco.MjModel:
    import copy

    return copy.deepcopy(model)


def bench_physics(seconds: float, seed: int) -> dict:
    """Both scenes for every variant, the variants interleaved scene by scene."""
    rows = {}
    for label, solver, dt, sleep in VARIANTS:
        model, data, _ = _full_cell(solver, dt, sleep, seed)
        rows.setdefault(label, {})["full_cell_rest"] = _time_steps(model, data, seconds)
    for label, solver, dt, sleep in VARIANTS:
        model, data, world = _fixture(solver, dt, sleep, seed)
        rows[label]["cloth_only_fold_step"] = _time_fold_step(model, data, world)
    ref = rows[VARIANTS[0][0]]
    for label in rows:
        for scene, row in rows[label].items():
            row["speedup_vs_ref"] = round(
                ref[scene]["cpu_s_per_sim_s"] / max(row["cpu_s_per_sim_s"], 1e-9), 2
            )
    return rows


_MEASURE = re.compile(r"measure (\w+)[^\n]*?(pass|PASS|fail|FAIL)")
_TIME = re.compile(r"time ([\d.]+) s simulated, ([\d.]+) s wall")


def _children_cpu_s() -> float:
    """User + system CPU seconds of finished child processes (steadier than wall time on a
    shared machine: another process's load stretches the wall clock, not our CPU time)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _run_fold(
    python: str, cwd: str | None, seed: int, tree: str, sets: tuple[str, ...] = ()
) -> dict:
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    with tempfile.TemporaryDirectory() as run_dir:
        command = [python, "-m", "tracer_bt", "run", tree, "--seed", str(seed)]
        command += [arg for kv in sets for arg in ("--set", kv)]
        command += ["--run-dir", str(Path(run_dir) / "run")]
        start, cpu0 = time.perf_counter(), _children_cpu_s()
        done = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True)
        wall, cpu = time.perf_counter() - start, _children_cpu_s() - cpu0
    out = done.stdout + done.stderr
    measure, timing = _MEASURE.search(out), _TIME.search(out)
    return {
        "seed": seed,
        "exit": done.returncode,
        "wall_s": round(wall, 1),
        "cpu_s": round(cpu, 1),
        "sim_s": float(timing.group(1)) if timing else None,
        "passed": bool(measure and measure.group(2).lower() == "pass"),
        "load": round(os.getloadavg()[0], 1),  # 1-min load average as the run ended
    }


def bench_fold(args: argparse.Namespace) -> dict:
    """Whole folds of this checkout (and the baseline, and ``--compare-set``), seed by seed."""
    sides: dict[str, tuple[str, str | None, tuple[str, ...]]] = {
        "current": (sys.executable, None, ())
    }
    if args.baseline_python:
        sides["baseline"] = (args.baseline_python, args.baseline_dir, ())
    if args.compare_set:
        sides["current+set"] = (sys.executable, None, tuple(args.compare_set))
    runs: dict[str, list[dict]] = {side: [] for side in sides}
    for seed in args.seeds:
        for side, (python, cwd, sets) in sides.items():
            row = _run_fold(python, cwd, seed, args.tree, sets)
            runs[side].append(row)
            print(f"  {side:8s} seed {seed}: {row}", file=sys.stderr, flush=True)
    summary = {}
    for side, rows in runs.items():
        walls = [r["wall_s"] for r in rows]
        sims = [r["sim_s"] or 0.0 for r in rows]
        summary[side] = {
            "median_wall_s": statistics.median(walls),
            "median_cpu_s": statistics.median(r["cpu_s"] for r in rows),
            "sim_over_wall": round(sum(sims) / max(sum(walls), 1e-9), 3),
            "cpu_per_sim_s": round(sum(r["cpu_s"] for r in rows) / max(sum(sims), 1e-9), 3),
            "passed": f"{sum(r['passed'] for r in rows)}/{len(rows)}",
        }
    for other, key in (("baseline", "speedup"), ("current+set", "set_speedup")):
        if other not in summary:
            continue
        slow, fast = ("baseline", "current") if other == "baseline" else ("current", other)
        for what in ("wall", "cpu"):
            base, now = summary[slow][f"median_{what}_s"], summary[fast][f"median_{what}_s"]
            summary[f"{key}_{what}"] = round(base / max(now, 1e-9), 2)
    return {"tree": args.tree, "runs": runs, "summary": summary}


def _print_physics(rows: dict) -> None:
    print(f"{'variant':22s} {'scene':22s} {'ms/step':>8s} {'cpu/sim':>8s} {'x ref':>6s}  ncon nefc")
    for label, scenes in rows.items():
        for scene, r in scenes.items():
            print(
                f"{label:22s} {scene:22s} {r['ms_per_step']:8.2f} {r['cpu_s_per_sim_s']:8.2f}"
                f" {r['speedup_vs_ref']:6.2f}  {r['ncon']:4d} {r['nefc']:4d}"
                f" {r['solver_iter']:5.1f}"
            )


def _print_fold(fold: dict) -> None:
    """Each side's folds seed by seed, then the ratios (baseline / current, medians)."""
    print(
        f"{'side':12s} {'seed':>4s} {'cpu s':>6s} {'wall s':>7s} {'sim s':>6s} {'load':>5s}  passed"
    )
    for side, rows in fold["runs"].items():
        for r in rows:
            print(
                f"{side:12s} {r['seed']:4d} {r['cpu_s']:6.1f} {r['wall_s']:7.1f}"
                f" {r['sim_s'] or 0.0:6.2f} {r.get('load', 0.0):5.1f}  {r['passed']}"
            )
    summary = fold["summary"]
    for side in fold["runs"]:
        s = summary[side]
        print(f"{side:12s} cpu/sim {s['cpu_per_sim_s']:.2f}, sim/wall {s['sim_over_wall']:.3f}")
    for key in ("speedup", "set_speedup"):
        if f"{key}_cpu" in summary:
            print(f"{key}: cpu x{summary[f'{key}_cpu']}, wall x{summary[f'{key}_wall']}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("part", choices=("physics", "fold", "all"), nargs="?", default="all")
    parser.add_argument("--seconds", type=float, default=0.6, help="simulated s per scene")
    parser.add_argument("--seed", type=int, default=1, help="scene seed of the physics part")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2], help="fold seeds")
    parser.add_argument("--tree", default="fold_hoodie")
    parser.add_argument("--baseline-python", help="the baseline checkout's venv python")
    parser.add_argument("--baseline-dir", help="the baseline checkout (its working directory)")
    parser.add_argument(
        "--compare-set",
        action="append",
        metavar="K=V",
        help="also run this checkout with --set K=V (repeatable), e.g. sleep_at_rest=false",
    )
    parser.add_argument("--json", help="also write the results here")
    args = parser.parse_args(argv)
    results: dict = {"machine": f"{os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}"}
    if args.part in ("physics", "all"):
        results["physics"] = bench_physics(args.seconds, args.seed)
        _print_physics(results["physics"])
        results["folded_rest"] = bench_folded_rest(args.seconds, args.seed)
        _print_physics({k: {"folded rest": v} for k, v in results["folded_rest"].items()})
    if args.part in ("fold", "all"):
        results["fold"] = bench_fold(args)
        _print_fold(results["fold"])
    print(json.dumps(results))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
