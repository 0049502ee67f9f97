"""The vision backend's data: rendered scene states saved as compact RGB-D arrays.

``python -m tracer_bt.perception.vlm.vision_data --out DIR --seeds 0:16`` renders every
object's scene states (:mod:`tracer_bt.perception.vlm.scenes`) and saves one ``.npz`` per
(object, seed): depth and RGB at half the rendered size, the intrinsics and camera pose, and
the truth of each topic. Training (:mod:`~tracer_bt.perception.vlm.vision_train`) and
evaluation read these files, so features can change without re-simulating.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from tracer_bt.geometry import Pose
from tracer_bt.protocols import CameraFrame, CameraIntrinsics

__all__ = ["load_states", "main", "parse_seeds", "save_states"]


def parse_seeds(text: str) -> list[int]:
    """``0:16`` (a range) or ``1,4,9`` (a list) -> seeds."""
    if ":" in text:
        lo, hi = text.split(":", 1)
        return list(range(int(lo), int(hi)))
    return [int(s) for s in text.split(",") if s.strip()]


def _half(frame: CameraFrame) -> CameraFrame:
    k = frame.intrinsics
    small = CameraIntrinsics(k.fx / 2, k.fy / 2, k.cx / 2, k.cy / 2, k.width // 2, k.height // 2)
    return CameraFrame(
        frame.rgb[::2, ::2].copy(), frame.depth[::2, ::2].copy(), small, frame.camera_in_world
    )


def _lists(capsules: Sequence) -> list:
    """Capsules (p0, p1, radius) as JSON lists."""
    return [
        [np.asarray(p0, float).tolist(), np.asarray(p1, float).tolist(), float(r)]
        for p0, p1, r in capsules
    ]


def save_states(states: Sequence, path: Path, halve: bool = True) -> None:
    """Save scene states (one object and seed) to ``path`` (.npz), their frames at half size
    (``halve``; else as they are: frames already at the working size).
    """
    frames = [_half(s.frame) if halve else s.frame for s in states]
    k = frames[0].intrinsics
    np.savez_compressed(
        path,
        depth=np.stack([f.depth for f in frames]).astype(np.float32),
        rgb=np.stack([f.rgb for f in frames]),
        pose=np.stack([f.camera_in_world.as_matrix() for f in frames]),
        intrinsics=np.array([k.fx, k.fy, k.cx, k.cy, k.width, k.height], float),
        meta=json.dumps(
            [
                {
                    "object": s.object_name,
                    "seed": s.seed,
                    "texture": s.texture,
                    "step": s.step,
                    "grippers": s.grippers,
                    **({"capsules": _lists(s.capsules)} if getattr(s, "capsules", ()) else {}),
                }
                for s in states
            ]
        ),
        truth=json.dumps([s.truth for s in states]),
    )


def load_states(folder: Path | str) -> list[tuple[CameraFrame, dict, dict]]:
    """Every saved state under ``folder``: (frame, truth, meta), in file-name order."""
    out = []
    for path in sorted(Path(folder).glob("*-*.npz")):
        if path.name.startswith("features"):  # the feature tables cached beside the states
            continue
        z = np.load(path)
        fx, fy, cx, cy, w, h = z["intrinsics"]
        k = CameraIntrinsics(fx, fy, cx, cy, int(w), int(h))
        for depth, rgb, pose, meta, truth in zip(
            z["depth"], z["rgb"], z["pose"], json.loads(str(z["meta"])), json.loads(str(z["truth"]))
        ):
            out.append((CameraFrame(rgb, depth, k, Pose.from_matrix(pose)), truth, meta))
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: render and save scene states."""
    from tracer_bt.perception.vlm.scenes import PLANS, scene_states

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="folder for the .npz files")
    parser.add_argument("--seeds", default="0:16", help="a range 0:16 or a list 1,4,9")
    parser.add_argument("--objects", nargs="*", default=list(PLANS), help="object names")
    parser.add_argument("--textures", nargs="*", default=[], help="texture kinds, cycled")
    parser.add_argument(
        "--physics", action="store_true", help="carry garment folds with the grippers (slow)"
    )
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    for seed in parse_seeds(args.seeds):  # seeds outermost: a stopped run covers every object
        for name in args.objects:
            path = args.out / f"{name}-{seed:04d}.npz"
            if path.exists():
                continue
            textures = [args.textures[seed % len(args.textures)]] if args.textures else [None]
            states = list(scene_states([name], [seed], textures=textures, physics=args.physics))
            save_states(states, path)
            print(f"{time.perf_counter() - start:7.1f} s  {path.name}: {len(states)}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
