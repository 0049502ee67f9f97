"""Benchmarks of the deformable world (robots/world): render, physics while grasped, build.

Targets (issue 4): 224x224 RGB-D + segmentation under 10 ms; a hoodie at least 0.5x real time
on 2 cores while grasped; scene build + settle under 3 s. Baselines measured in the same run:
the empty cell (render, physics without cloth) so the ratios show what the cloth costs.

    python benchmarks/bench_world.py [--object cloth_hat] [--json out.json]
    python benchmarks/bench_world.py --layers [OBJECT ...] [--seconds 0.5]   # one vs two layers
"""

from __future__ import annotations

import argparse
import dataclasses
import pathlib
import statistics
import sys
import time
from functools import partial

from tracer_bt.robots.gl import headless_gl

headless_gl()  # before mujoco is imported below

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from tracer_bt.robots.models import cell_spec  # noqa: E402
from tracer_bt.robots.mujoco import MujocoCamera, MujocoRobot  # noqa: E402
from tracer_bt.robots.world import WorldOptions, fixture_spec, make_world, render_frame  # noqa: E402
from tracer_bt.robots.world.build import RADIUS  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from _report import report  # noqa: E402  (one way to report, one timing helper)
from _timing import median_ms  # noqa: E402


def _fresh_heatmap(world, frame) -> None:
    world._frame_cache = None  # time the projection and rasterisation, not the cache
    world.affordance_map(frame, "grasp_sleeve")


def bench_render(name: str, n: int) -> dict:
    """224x224 RGB-D + segmentation with and without the cloth, timed alternately."""
    scenes = {}
    for label, with_cloth in (("render_224_empty_ms", False), ("render_224_ms", True)):
        spec = fixture_spec()
        world = make_world(spec, name, seed=0) if with_cloth else None
        model = spec.compile()
        data = mujoco.MjData(model)
        if world:
            world.bind(model, data)
        mujoco.mj_forward(model, data)
        scenes[label] = (MujocoCamera(model, width=224, height=224), data, world)
    times = {label: [] for label in scenes}
    for _ in range(n + 1):  # the first round warms up
        for label, (cam, data, _) in scenes.items():
            t = time.perf_counter()
            cam.render(data)
            times[label].append(time.perf_counter() - t)
    out = {label: 1e3 * statistics.median(ts[1:]) for label, ts in times.items()}
    cam, data, world = scenes["render_224_ms"]
    frame = render_frame(cam, data)
    out["gt_heatmap_224_ms"] = median_ms(partial(_fresh_heatmap, world, frame), n)
    for cam, _, _ in scenes.values():
        cam.close()
    return out


def _real_time(step, dt: float, seconds: float, clock=time.perf_counter) -> float:
    n = int(seconds / dt)
    t = clock()
    for _ in range(n):
        step()
    return n * dt / (clock() - t)


def _fixture_rtf(name: str, seconds: float, options: WorldOptions, clock=time.perf_counter):
    """Real-time factors of ``name`` on the fixture, resting and then grasped and lifted."""
    out = {}
    spec = fixture_spec()
    world = make_world(spec, name, seed=0, options=options)
    model = spec.compile()
    data = mujoco.MjData(model)
    world.bind(model, data)
    world.settle(None, 0.3)

    def step():
        mujoco.mj_step(model, data)
        world.after_step()

    out["fixture_resting_rtf"] = _real_time(step, model.opt.timestep, seconds, clock)
    mocap = model.body_mocapid[model.body("left_gripper").id]
    grip = world.region_points(
        "left_shoulder" if "left_shoulder" in world.regions() else world.regions()[0]
    ).mean(axis=0)
    data.mocap_pos[mocap] = grip
    mujoco.mj_forward(model, data)
    world.on_gripper("left", True)
    for k in range(250):  # lift 10 cm, then hold it there while timing
        data.mocap_pos[mocap] = grip + [0, 0, 0.1 * k / 250]
        step()
    out["fixture_grasped_rtf"] = _real_time(step, model.opt.timestep, seconds, clock)
    out["vertices"] = len(world.positions())
    out["grasp_held"] = bool(world.holding("left"))
    return out


def bench_physics(name: str, seconds: float, mesh_scale: float = 1.0) -> dict:
    options = WorldOptions(fold_probability=0, mesh_scale=mesh_scale)
    out = _fixture_rtf(name, seconds, options)
    if mesh_scale != 1.0:
        return out

    empty = MujocoRobot(cell_spec().compile())
    out["cell_empty_rtf"] = _real_time(lambda: empty.spin(empty.dt), empty.dt, seconds)
    spec = cell_spec()
    world = make_world(spec, name, seed=0, options=WorldOptions(fold_probability=0))
    robot = MujocoRobot(spec.compile(), hooks=[world])
    world.settle(robot, 0.3)
    out["cell_resting_rtf"] = _real_time(lambda: robot.spin(robot.dt), robot.dt, seconds)
    return out


#: The garments ``WorldOptions.layers=2`` makes two sheets sewn at the seams.
TWO_LAYER = ("cloth_hat", "long_T-shirt", "short_T-shirt", "cloth_sleeveless", "dress")
TWO_LAYER += ("pants", "shorts")


def bench_layers(names: tuple[str, ...], seconds: float) -> dict:
    """Each garment's real-time factor as one sheet and as two layers, CPU time, same run.

    ``{name}_{resting|grasped}_rtf_{1|2|2f|2t}``: one sheet, two layers as shipped (each layer
    meshed ``WorldOptions.layer_mesh_scale`` coarser, ``layer_radius`` thin), two layers on the
    single sheet's mesh (``layer_mesh_scale=1``) and two layers as thick as the sheet
    (``layer_radius`` 3 mm, before the thin layers); ``_ratio`` (two /
    one), ``_ratio_f`` (fine two / one), ``_speedup`` (two / fine two) and ``_thin`` (two /
    thick two): what the coarser layers buy against the cost of the back layer and the
    contacts that hold it under the front, and what the thin layers cost.
    """
    out = {}
    variants = (("1", 1, {}), ("2", 2, {}), ("2f", 2, {"layer_mesh_scale": 1.0}))
    variants += (("2t", 2, {"layer_radius": RADIUS}),)
    for name in names:
        for tag, layers, changes in variants:
            options = WorldOptions(fold_probability=0, wrinkle_probability=0, layers=layers)
            options = dataclasses.replace(options, **changes)
            rtf = _fixture_rtf(name, seconds, options, clock=time.process_time)
            out[f"{name}_vertices_{tag}"] = rtf["vertices"]
            for state in ("resting", "grasped"):
                out[f"{name}_{state}_rtf_{tag}"] = rtf[f"fixture_{state}_rtf"]
        for state in ("resting", "grasped"):
            one, two, fine, thick = (out[f"{name}_{state}_rtf_{t}"] for t in ("1", "2", "2f", "2t"))
            out[f"{name}_{state}_ratio"] = two / one
            out[f"{name}_{state}_ratio_f"] = fine / one
            out[f"{name}_{state}_speedup"] = two / fine
            out[f"{name}_{state}_thin"] = two / thick
        print(f"{name}: grasped ratio {out[f'{name}_grasped_ratio']:.3f}", file=sys.stderr)
    return out


def bench_build(name: str, repeats: int) -> dict:
    times = []
    for seed in range(repeats):
        t = time.perf_counter()
        spec = cell_spec()
        world = make_world(spec, name, seed=seed)
        robot = MujocoRobot(spec.compile(), hooks=[world])
        world.settle(robot, 0.5)
        times.append(time.perf_counter() - t)
        robot.close()
    return {"build_settle_0.5s_s": statistics.median(times)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--object", default="cloth_hat")
    parser.add_argument("--seconds", type=float, default=1.0, help="simulated time per rate")
    parser.add_argument("--json", help="also write the results here")
    parser.add_argument(
        "--layers",
        nargs="*",
        metavar="OBJECT",
        help="only compare one sheet with two layers (CPU real-time factors) for these "
        f"garments (none named: {', '.join(TWO_LAYER)})",
    )
    args = parser.parse_args()
    if args.layers is not None:
        res = bench_layers(tuple(args.layers) or TWO_LAYER, args.seconds)
        report(res, args.json, digits=3)
        return
    res = {"object": args.object}
    res.update(bench_render(args.object, 30))
    res.update(bench_physics(args.object, args.seconds))
    res.update(bench_build(args.object, 3))
    fine = bench_physics(args.object, args.seconds, mesh_scale=0.68)
    res.update({f"fine_{k}": v for k, v in fine.items() if k.startswith(("fixture", "vert"))})
    res["render_ratio_vs_empty"] = res["render_224_ms"] / res["render_224_empty_ms"]
    res["cell_ratio_vs_empty"] = res["cell_resting_rtf"] / res["cell_empty_rtf"]
    res["targets"] = {
        "render_224_ms < 10": res["render_224_ms"] < 10,
        "fixture_grasped_rtf >= 0.5": res["fixture_grasped_rtf"] >= 0.5,
        "fine_fixture_grasped_rtf >= 0.5": res["fine_fixture_grasped_rtf"] >= 0.5,
        "build_settle_0.5s_s < 3": res["build_settle_0.5s_s"] < 3,
    }
    report(res, args.json, digits=3)


if __name__ == "__main__":
    np.set_printoptions(precision=3)
    main()
