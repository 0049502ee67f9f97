"""``tracer-bt eval-affordance``: score checkpoints on a held-out split, with overlays.

Example: ``tracer-bt eval-affordance --data data/aff --bce-checkpoint runs/bce/model.pt
--json eval.json --overlays eval/`` prints KLD / SIM / NSS / overflow / fragmentation (regions
over the whole map, and per GT zone) of every
variant (BCE, BCE + ORB prior, SCBR, SCBR + ICRF, each also with the provider's post-steps,
``+post``; distance peak) on the ``test_texture`` split, then per object, affordance and texture
family for SCBR + ICRF with and without them. ``--texture FILE...`` renders a
few scenes with those images as textures and scores them too (family ``file:<name>``).
"""

from __future__ import annotations

import argparse
import json
import tempfile

__all__ = ["EXAMPLES", "HELP", "add_arguments", "main"]

HELP = "evaluate affordance checkpoints (KLD/SIM/NSS/overflow/fragmentation, overlays)"
EXAMPLES = """examples:
  tracer-bt eval-affordance --data data/aff                     the shipped model, held-out splits
  tracer-bt eval-affordance --data data/aff --checkpoint runs/scbr/model.pt --json out.json
  tracer-bt eval-affordance --data data/aff --sweep 1x1 2x2 4x4  ICRF steps against time"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of the ``eval-affordance`` verb."""
    parser.add_argument("--data", nargs="+", help="dataset folder(s) (tracer-bt dataset --out)")
    parser.add_argument("--checkpoint", help="SCBR + ICRF model (default: the shipped one)")
    parser.add_argument("--bce-checkpoint", help="a BCE-only model for the ablation rows")
    parser.add_argument(
        "--split",
        default="test_texture",
        choices=("train", "test_seed", "test_texture"),
        help="the dataset split scored",
    )
    parser.add_argument("--texture", nargs="+", default=[], metavar="FILE",
                        help="image textures: render and score scenes with them too")  # fmt: skip
    parser.add_argument("--texture-scenes", type=int, default=15, help="scenes per --texture run")
    parser.add_argument(
        "--icrf", nargs=2, type=int, default=(2, 2), metavar=("N", "M"), help="ICRF N x M steps"
    )
    parser.add_argument("--sweep", nargs="*", default=[], metavar="NxM",
                        help="also score ICRF at these N x M, e.g. 1x1 4x2")  # fmt: skip
    parser.add_argument("--icrf-zero-v0", action="store_true",
                        help="also score ICRF from v0 = 0 (not 0.1 randn)")  # fmt: skip
    parser.add_argument("--streams", action="store_true",
                        help="also score each stream alone (image, mask-guided)")  # fmt: skip
    parser.add_argument("--limit", type=int, default=0, help="score at most this many samples")
    parser.add_argument("--json", help="write all results to this JSON file")
    parser.add_argument("--overlays", help="folder for overlays.png")


def _table(results: dict) -> str:
    lines = [
        f"{'variant':<20} {'KLD':>7} {'SIM':>7} {'NSS':>7} {'overflow':>9} {'frag':>6} "
        f"{'extra':>6} {'zone':>6} {'n':>5}"
    ]
    for name, r in results.items():
        m = r["mean"]
        lines.append(
            f"{name:<20} {m['kld']:7.3f} {m['sim']:7.3f} {m['nss']:7.3f} "
            f"{m['overflow']:9.3f} {m['fragmentation']:6.2f} {m.get('extra_regions', 0):6.2f} "
            f"{m.get('zone_fragmentation', 0):6.2f} {m['n']:5d}"
        )
    return "\n".join(lines)


def main(args: argparse.Namespace) -> int:
    """Evaluate; 0 on success, 2 on bad arguments or files."""
    import numpy as np
    import torch
    from tracer_bt.perception.dataset import build
    from tracer_bt.perception.evaluate import evaluate, model_variant, overlays, variants
    from tracer_bt.perception.predict import Predictor
    from tracer_bt.perception.provider import checkpoint_path
    from tracer_bt.perception.trainset import load_samples

    torch.set_num_threads(1)  # on 2 shared, busy cores a second thread is several x slower
    if not args.data and not args.texture:
        print("tracer-bt eval-affordance: give --data DIR and/or --texture FILE...")
        return 2
    try:
        scbr = Predictor.load(args.checkpoint or checkpoint_path())
        bce = Predictor.load(args.bce_checkpoint) if args.bce_checkpoint else None
        sweep = [tuple(int(x) for x in s.lower().split("x")) for s in args.sweep]
        sets = {}
        if args.data:
            sets[args.split] = load_samples(args.data, [args.split], scbr.size)
        if args.texture:
            tmp = tempfile.mkdtemp(prefix="tracer-eval-")
            build(tmp, args.texture_scenes * len(args.texture), textures=args.texture, seed=9,
                  quiet=True, texture_only=True)  # fmt: skip
            sets["texture files"] = load_samples(tmp, ["test_texture"], scbr.size)
    except (FileNotFoundError, ValueError) as e:
        print(f"tracer-bt eval-affordance: {e}")
        return 2
    out = {}
    for label, samples in sets.items():
        if args.limit and len(samples) > args.limit:
            keep = np.sort(np.random.default_rng(0).choice(len(samples), args.limit, False))
            samples = samples.subset(keep)
        runs = variants(bce, scbr, tuple(args.icrf))
        for n, m in sweep:
            runs[f"scbr+icrf {n}x{m}"] = model_variant(scbr, (n, m))
        if args.icrf_zero_v0:
            n, m = args.icrf
            runs[f"scbr+icrf {n}x{m} v0=0"] = model_variant(scbr, (n, m), noise=0.0)
        if args.streams:
            for name, p in (("bce", bce), ("scbr", scbr)):
                for stream in ("img", "sem") if p is not None else ():
                    runs[f"{name} {stream} stream"] = model_variant(p, None, stream=stream)
        results = evaluate(samples, runs)
        out[label] = results
        gt_frag = next(iter(results.values()))["gt_fragmentation"]
        print(f"== {label}: {len(samples)} samples (the GT's own fragmentation {gt_frag:.2f}; "
              "extra: regions beyond the GT's; zone: regions per GT zone, the GT's 1.00)"
              )  # fmt: skip
        print(_table(results))
        main_name = f"scbr+icrf {args.icrf[0]}x{args.icrf[1]}"
        for group in ("object", "affordance", "family"):
            for name in (main_name, f"{main_name} +post"):
                print(f"-- {name} per {group}")
                print(_table({k: {"mean": v} for k, v in results[name][group].items()}))
        if args.overlays:
            paths = overlays(samples, runs, f"{args.overlays}/{label.replace(' ', '_')}")
            print("overlays:", ", ".join(map(str, paths)))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(out, f, indent=1)
    return 0
