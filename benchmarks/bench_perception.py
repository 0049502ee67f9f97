"""Inference time of the affordance model per 224 x 224 frame, beside the oracle's.

Target (issue 10): stage 1 + ICRF at most 50 ms per 224 x 224 frame on 2 CPU cores. Measured
in the same run on one frame of the cell (towel): the oracle provider (the simulator's GT
heatmap), the camera-side object mask, stage 1 (both streams), ICRF at several N x M, and the
whole ``--perception model`` call (mask + crop + stage 1 + ICRF 2 x 2 + paste) on a fresh frame.
Torch runs with 1 thread (``TRACER_TORCH_THREADS``): on the shared cores 2 were slower.
Wall medians, plus the process CPU time per call (``*_cpu_ms``) of the mask and the whole call:
on cores shared with other jobs wall time is mostly waiting for a core.

    python benchmarks/bench_perception.py [--checkpoint PATH] [--repeat 15] [--json out.json]
"""

from __future__ import annotations

import argparse
import dataclasses
import pathlib
import sys
import time

import numpy as np
from tracer_bt.robots.gl import headless_gl

headless_gl()

import torch  # noqa: E402
from tracer_bt.perception.mask import object_mask  # noqa: E402
from tracer_bt.perception.model import flow_state, icrf_integrate  # noqa: E402
from tracer_bt.perception.oracle import OracleAffordance  # noqa: E402
from tracer_bt.perception.provider import ModelAffordance  # noqa: E402
from tracer_bt.perception.trainset import to_input  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from _report import report  # noqa: E402  (one way to report, one timing helper)
from _timing import median_ms  # noqa: E402


def cpu_ms(fn, n: int) -> float:
    """Mean process CPU time [ms] of ``n`` calls of ``fn`` (one call first, not timed)."""
    fn()
    t = time.process_time()
    for _ in range(n):
        fn()
    return 1e3 * (time.process_time() - t) / n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--checkpoint", help="model.pt (default: the shipped one)")
    parser.add_argument("--repeat", type=int, default=15)
    parser.add_argument("--json", help="also write the results here")
    args = parser.parse_args()

    from tracer_bt.robots.models import cell_spec
    from tracer_bt.robots.mujoco import MujocoRobot
    from tracer_bt.robots.world import make_world

    spec = cell_spec()
    world = make_world(spec, "towel", seed=3, texture="plaid")
    robot = MujocoRobot(spec.compile(), hooks=[world], camera_size=(224, 224))
    world.settle(robot, 0.3)
    frame = robot.camera(segmentation=False)

    class Session:
        pass

    session = Session()
    session.world, session.robot = world, robot
    oracle = OracleAffordance(session)
    model = ModelAffordance(session, checkpoint=args.checkpoint)
    p = model.predictor
    box, rgb, cmask = model._prepare(frame)
    image, mask = to_input(rgb[None], cmask[None])
    aff, obj = torch.tensor([p.affordances.index("pick")]), torch.tensor([p.objects.index("towel")])

    def fresh_oracle():
        world._frame_cache = None
        oracle.predict(frame, "pick")

    def stage1():
        with torch.no_grad():
            p.net.streams(image, mask, aff, obj)

    with torch.no_grad():
        a, b, feats = p.net.streams(image, mask, aff, obj)
    x0 = flow_state(0.5 * (a + b), p.flow_space)
    res = {
        "frame": "224x224",
        "network_input": f"{p.size}x{p.size}",
        "torch_threads": torch.get_num_threads(),
        "oracle_ms": median_ms(fresh_oracle, args.repeat),
        "object_mask_ms": median_ms(lambda: object_mask(frame), args.repeat),
        "object_mask_cpu_ms": cpu_ms(lambda: object_mask(frame), args.repeat),
        "stage1_ms": median_ms(stage1, args.repeat),
    }
    for n, m in ((1, 1), (2, 2), (4, 2), (4, 4)):
        res[f"icrf_{n}x{m}_ms"] = median_ms(
            lambda n=n, m=m: icrf_integrate(p.refiner, x0, feats, n, m, noise=p.flow_noise),
            args.repeat,
        )
    res["stage1_plus_icrf_2x2_ms"] = res["stage1_ms"] + res["icrf_2x2_ms"]

    def whole():
        model.predict(dataclasses.replace(frame), "pick", "towel")  # a new frame: no cache

    res["provider_predict_ms"] = median_ms(whole, args.repeat)
    res["provider_predict_cpu_ms"] = cpu_ms(whole, args.repeat)
    res["provider_vs_oracle"] = res["provider_predict_ms"] / res["oracle_ms"]
    res["params_stage1"] = sum(q.numel() for q in p.net.parameters())
    res["params_refiner"] = sum(q.numel() for q in p.refiner.parameters())
    robot.close()
    report(res, args.json, digits=2)
    np.set_printoptions(precision=3)


if __name__ == "__main__":
    main()
