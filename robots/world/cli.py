"""``tracer-bt scene NAME``: build a simulated scene and save it with its GT overlays.

Example: ``tracer-bt scene cloth_hat --texture plaid --seed 3 --out scene.png`` writes a contact
sheet (RGB, mask + semantic regions, one heatmap per affordance) and prints the scene's
description (object, seed, texture, scale, pose) and its measures as JSON.
"""

from __future__ import annotations

import argparse
import json

__all__ = ["EXAMPLES", "HELP", "add_arguments", "main"]

HELP = "build a simulated scene and save its images"
EXAMPLES = """examples:
  tracer-bt scene towel                           scene.png: camera image, depth, masks
  tracer-bt scene long_T-shirt --seed 4 --texture plaid --out shirt.png
  tracer-bt scene hat --cell fixture --rgb-only   table, camera and mocap grippers only"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of the ``scene`` verb."""
    from tracer_bt.robots.world.objects import OBJECTS

    parser.add_argument("name", help=f"AGDDO15 object: {', '.join(sorted(OBJECTS))}")
    parser.add_argument(
        "--texture",
        default=None,
        help="solid, stripes, plaid, dots, print, noise, or an image FILE "
        "(default: drawn from the seed)",
    )
    parser.add_argument("--seed", type=int, default=0, help="scene seed (default 0)")
    parser.add_argument("--out", default="scene.png", help="output PNG (default scene.png)")
    parser.add_argument(
        "--cell",
        choices=("gofa", "fixture"),
        default="gofa",
        help="gofa: the dual-arm cell (default); fixture: table, camera and mocap grippers only",
    )
    parser.add_argument("--settle", type=float, default=0.5, help="seconds to settle (0.5)")
    parser.add_argument("--rgb-only", action="store_true", help="save only the camera image")


def main(args: argparse.Namespace) -> int:
    """Run the verb; 0 on success, 2 on a bad object or texture name."""
    import cv2
    from tracer_bt.robots.world.overlay import overlay_sheet
    from tracer_bt.robots.world.samples import build_scene

    try:
        world, frame, close = build_scene(
            args.name, seed=args.seed, texture=args.texture, cell=args.cell, settle=args.settle
        )
    except (KeyError, ValueError) as e:
        print(f"tracer-bt scene: {e.args[0] if e.args else e}")
        return 2
    try:
        image = frame.rgb if args.rgb_only else overlay_sheet(world, frame)
        if not cv2.imwrite(args.out, image[..., ::-1]):
            print(f"tracer-bt scene: cannot write {args.out!r}")
            return 2
        measures = {
            m: {"value": round(r.value, 4), "passed": r.passed, "threshold": r.threshold}
            for m in world.measures()
            for r in [world.measure(m)]
        }
        print(json.dumps({**world.describe(), "measures": measures, "out": args.out}, indent=1))
    finally:
        close()
    return 0
