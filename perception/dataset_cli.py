"""``tracer-bt dataset --out DIR --n N --workers K``: render a perception dataset.

Example: ``tracer-bt dataset --out data/aff --n 600 --workers 2`` renders 600 randomised scenes
of the 15 objects (about 1.5 frames each) with the GT heatmap of every affordance in view, and
writes ``DIR/manifest.json`` with the train / test_seed / test_texture splits.
"""

from __future__ import annotations

import argparse

__all__ = ["EXAMPLES", "HELP", "add_arguments", "main"]

HELP = "render an affordance dataset (RGB-D crops, GT heatmaps, camera masks, splits)"
EXAMPLES = """examples:
  tracer-bt dataset --out data/aff --n 60                 60 scenes, one process
  tracer-bt dataset --out data/aff --n 400 --workers 2    the shipped model's data (resumes)
  tracer-bt dataset --out data/tiny --n 4 --quiet         a tiny set for tests"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of the ``dataset`` verb."""
    parser.add_argument("--out", required=True, help="output folder (created)")
    parser.add_argument("--n", type=int, default=60, help="scenes to render (default 60)")
    parser.add_argument("--workers", type=int, default=1, help="render processes (default 1)")
    parser.add_argument("--seed", type=int, default=0, help="plan seed (default 0)")
    parser.add_argument(
        "--texture", nargs="+", default=[], metavar="FILE",
        help="image files added as texture families (held out: test_texture split)",
    )  # fmt: skip
    parser.add_argument(
        "--objects", nargs="+", default=None, metavar="NAME", help="only these objects"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def main(args: argparse.Namespace) -> int:
    """Render; 0 on success, 2 on bad arguments, 1 when no frame could be rendered."""
    from tracer_bt.perception.dataset import build

    if args.n < 1 or args.workers < 1:
        print("tracer-bt dataset: --n and --workers must be at least 1")
        return 2
    try:
        manifest = build(
            args.out, args.n, workers=args.workers, seed=args.seed, textures=args.texture,
            objects=args.objects, quiet=args.quiet,
        )  # fmt: skip
    except ValueError as e:
        print(f"tracer-bt dataset: {e}")
        return 2
    print(
        f"{manifest['frames']} frames, {manifest['samples']} (frame, affordance) samples from "
        f"{manifest['scenes']} scenes in {manifest['seconds']} s; splits {manifest['splits']}; "
        f"{len(manifest['errors'])} scenes failed; manifest {args.out}/manifest.json"
    )
    return 0 if manifest["frames"] else 1
