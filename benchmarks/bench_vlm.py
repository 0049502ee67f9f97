"""Benchmark of ``--vlm vision``: time per question (torch on ``--threads``, default 1).

Target (issue 11): a question answered in at most 30 ms on 2 CPU cores. Measured on 640 x 480
RGB-D frames of the world's test cell (hoodie, towel, tissue, mask): the first question about a
new frame (mask, height map, network), a further question about the same frame (the pass is
kept per observation), and the parts alone. Baseline in the same run: rendering the frame
(what the robot's camera costs per ask), so the ratio says how many renders a question costs.

    python benchmarks/bench_vlm.py [--n 20] [--json out.json]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import pathlib
import sys
import time

from tracer_bt.robots.gl import headless_gl

headless_gl()

import numpy as np  # noqa: E402
import torch  # noqa: E402
from tracer_bt.perception.mask import object_mask  # noqa: E402
from tracer_bt.perception.vlm.scenes import scene_states  # noqa: E402
from tracer_bt.perception.vlm.vision import VisionVLM  # noqa: E402
from tracer_bt.perception.vlm.vision_features import features, subsample  # noqa: E402

from tracer_bt.protocols import VLMQuery  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from _timing import median_ms  # noqa: E402  (one timing helper for the benchmarks)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=20, help="repetitions per figure")
    parser.add_argument("--json", help="write the results here")
    parser.add_argument("--threads", type=int, default=1, help="torch threads (1, as the backend)")
    args = parser.parse_args()
    vlm = VisionVLM()
    torch.set_num_threads(args.threads)
    rows = {}
    for name in ("cloth_hat", "towel", "tissue", "mask"):
        state = next(scene_states([name], [3], textures=["plaid"], size=(640, 480)))
        frame = state.frame
        counter = iter(range(10**9))

        def fresh_question(frame=frame, counter=counter) -> None:
            # a new observation each time: a pixel of the image changes, so nothing is reused
            rgb = frame.rgb.copy()
            rgb[0, 0, 0] = next(counter) % 256
            f = dataclasses.replace(frame, rgb=rgb)
            vlm.ask(VLMQuery("Is it folded?", ("yes", "no"), "final_fold", rgb, {}, f))

        query = VLMQuery("Which object?", ("towel", "tissue"), "category", frame.rgb, {}, frame)
        vlm.ask(query)
        small = subsample(frame)
        grid = features(frame)
        with torch.no_grad():
            net_ms = median_ms(
                lambda g=grid: vlm.net(
                    torch.as_tensor(g.grid[None]), torch.as_tensor(g.scalars[None])
                ),
                args.n,
            )
        cpu = time.process_time()
        for _ in range(args.n):
            fresh_question()
        rows[name] = {
            # CPU time is what carries over between loads of a shared machine; wall is not
            "first_question_cpu_ms": (time.process_time() - cpu) / args.n * 1000,
            "first_question_ms": median_ms(fresh_question, args.n),
            "cached_question_ms": median_ms(lambda q=query: vlm.ask(q), args.n),
            "mask_ms": median_ms(lambda s=small: object_mask(s), args.n),
            "features_ms": median_ms(lambda f=frame: features(f), args.n),
            "network_ms": net_ms,
        }
    import mujoco
    from tracer_bt.robots.mujoco import MujocoCamera
    from tracer_bt.robots.world import fixture_spec, make_world, render_frame

    spec = fixture_spec()
    world = make_world(spec, "towel", seed=0)
    model = spec.compile()
    data = mujoco.MjData(model)
    world.bind(model, data)
    camera = MujocoCamera(model)
    render_ms = median_ms(lambda: render_frame(camera, data), args.n)
    camera.close()
    first = float(np.mean([r["first_question_ms"] for r in rows.values()]))
    out = {
        "threads": torch.get_num_threads(),
        "objects": rows,
        "first_question_ms_mean": first,
        "baseline_render_640_ms": render_ms,
        "first_question_over_render": first / render_ms,
        "target_ms": 30.0,
    }
    print(json.dumps(out, indent=1))
    print(
        f"\n{'object':<12}{'first q':>9}{'CPU':>7}{'cached q':>10}{'mask':>8}{'features':>10}"
        f"{'net':>7}  [ms]"
    )
    for name, r in rows.items():
        print(
            f"{name:<12}{r['first_question_ms']:9.1f}{r['first_question_cpu_ms']:7.1f}"
            f"{r['cached_question_ms']:10.2f}"
            f"{r['mask_ms']:8.1f}{r['features_ms']:10.1f}{r['network_ms']:7.2f}"
        )
    print(
        f"render 640x480 (baseline) {render_ms:.1f} ms; a first question costs "
        f"{first / render_ms:.2f} renders; target {out['target_ms']:.0f} ms"
    )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
