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
  tracer-bt dataset --out data/tiny --n 4 --quiet         a tiny set for tests
  tracer-bt dataset --out data/task --task fold_towel --seeds 1-30 --per-seed 2
                                   frames of oracle runs at each perception call (train)"""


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
    parser.add_argument(
        "--task", default=None, metavar="TREE",
        help="record oracle runs of this tree instead (snapshots at each perception call)",
    )  # fmt: skip
    parser.add_argument("--seeds", default="1-30", help="--task: run seeds, A-B or A,B,C (1-30)")
    parser.add_argument("--per-seed", type=int, default=1, help="--task: runs per seed (1)")
    parser.add_argument(
        "--start-only", action="store_true",
        help="--task: only each scene's first frame, without running the tree (seconds each)",
    )  # fmt: skip
    parser.add_argument(
        "--families", nargs="+", default=None, metavar="NAME",
        help="--task: texture families taken in turn (the training ones)",
    )  # fmt: skip
    parser.add_argument(
        "--split", choices=("train", "test_texture"), default="train",
        help="--task: train (training families) or test_texture (held-out families: plaid, print)",
    )  # fmt: skip
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def parse_seeds(text: str) -> list[int]:
    """``"1-30"`` or ``"1,4,9"`` (or both, comma separated) as a list of seeds."""
    seeds = []
    for part in text.split(","):
        lo, dash, hi = part.strip().partition("-")
        try:
            seeds += list(range(int(lo), int(hi) + 1)) if dash else [int(lo)]
        except ValueError:
            raise ValueError(f"--seeds {text!r}: expected A-B or A,B,C of integers") from None
    return seeds


def _snapshots(args: argparse.Namespace) -> int:
    from tracer_bt.perception.dataset import HELD_OUT_FAMILIES
    from tracer_bt.perception.snapshots import TRAIN_FAMILIES, record

    try:
        manifest = record(
            args.out, args.task, parse_seeds(args.seeds), args.families
            or (TRAIN_FAMILIES if args.split == "train" else HELD_OUT_FAMILIES),
            per_seed=args.per_seed, start_only=args.start_only, split=args.split,
            quiet=args.quiet,
        )  # fmt: skip
    except ValueError as e:
        print(f"tracer-bt dataset: {e}")
        return 2
    print(
        f"{manifest['frames']} frames, {manifest['samples']} samples from {manifest['scenes']} "
        f"runs of {args.task}; {len(manifest['errors'])} failed; manifest {args.out}/manifest.json"
    )
    return 0 if manifest["frames"] else 1


def main(args: argparse.Namespace) -> int:
    """Render; 0 on success, 2 on bad arguments, 1 when no frame could be rendered."""
    from tracer_bt.perception.dataset import build

    if args.task:
        return _snapshots(args)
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
