"""Pictures of the fold goals: each step's goal drawn over the flat garment (and the cloth now).

Top-down, in the flat frame's table placement: the flat garment in light grey, the step's goal
in blue (darker where layers stack), the cloth as it lies now (aligned onto the goal, as the
measure fits it) outlined in red when given. For checking a goal by eye and for the docs::

    python -m tracer_bt.robots.world.goal_images towel cloth_hat --out goals/
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from tracer_bt.robots.world.alignment import silhouette
from tracer_bt.robots.world.build import BuiltObject

__all__ = ["draw_goal", "main", "save_goal_images"]

_CELL = 0.002  # [m] per pixel


def draw_goal(
    built: BuiltObject, measure: str, current: np.ndarray | None = None, cell: float = _CELL
) -> np.ndarray:
    """RGB image (H, W, 3) uint8 of ``measure``'s goal over the flat garment (module doc)."""
    import cv2
    from tracer_bt.robots.world.alignment import align, mesh_area
    from tracer_bt.robots.world.measures import fold_goal

    goal = fold_goal(built, measure)
    tris = built.mesh.triangles
    layers = [built.rest, goal.goal]
    fitted = None
    if current is not None:
        area = mesh_area(built.flat_uv, built.mesh.front_triangles)  # a two-layer outline once
        fitted = align(current, goal.goal, area, goal.mirror).aligned
        layers.append(fitted)
    both = np.vstack([p[:, :2] for p in layers])
    lo = both.min(axis=0) - 10 * cell
    size = np.ceil((both.max(axis=0) - lo) / cell).astype(int) + 20
    shape = (int(size[1]), int(size[0]))
    img = np.full((*shape, 3), 255, np.uint8)
    img[silhouette(built.rest[:, :2], tris, lo, shape, cell)] = (215, 215, 215)
    top = goal.goal[:, 2] - built.rest[:, 2]
    stacked = top[tris].mean(axis=1) > 0.004  # triangles lifted onto a layer below
    img[silhouette(goal.goal[:, :2], tris[~stacked], lo, shape, cell)] = (120, 160, 230)
    img[silhouette(goal.goal[:, :2], tris[stacked], lo, shape, cell)] = (40, 70, 170)
    if fitted is not None:
        mask = silhouette(fitted[:, :2], tris, lo, shape, cell).astype(np.uint8)
        contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        cv2.drawContours(img, contours, -1, (220, 30, 30), 2)
    # world x (away from the robot) up, world y to the left, as the overhead camera shows it
    img = np.ascontiguousarray(np.flip(np.transpose(img, (1, 0, 2)), axis=(0, 1)))
    label = f"{built.odef.name}: {measure}"
    cv2.putText(img, label, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    return img


def save_goal_images(
    built: BuiltObject, out_dir: Path, current: np.ndarray | None = None
) -> list[Path]:
    """One PNG per fold measure of the object, ``<object>-<measure>.png``; their paths."""
    import cv2
    from tracer_bt.robots.world.goals import FOLD_STEPS

    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for measure in dict.fromkeys(s.measure for s in FOLD_STEPS.get(built.odef.name, ())):
        path = out_dir / f"{built.odef.name}-{measure}.png"
        cv2.imwrite(str(path), cv2.cvtColor(draw_goal(built, measure, current), cv2.COLOR_RGB2BGR))
        paths.append(path)
    return paths


def main(argv: list[str] | None = None) -> int:
    """Save the goal images of the named objects (flat, default pose); 0, or 2 on a bad name."""
    from tracer_bt.robots.world import WorldOptions, fixture_spec, make_world
    from tracer_bt.robots.world.goals import FOLD_STEPS

    parser = argparse.ArgumentParser(description="Draw each fold step's goal over the garment.")
    parser.add_argument("names", nargs="+", help=f"objects: {', '.join(FOLD_STEPS)}")
    parser.add_argument("--out", type=Path, default=Path("goals"), help="folder (goals/)")
    args = parser.parse_args(argv)
    flat = WorldOptions(fold_probability=0.0, wrinkle_probability=0.0, max_yaw_deg=0.0, jitter=0.0)
    for name in args.names:
        if name not in FOLD_STEPS:
            from tracer_bt.errors import did_you_mean

            print(f"goal_images: no fold goals for {name!r} {did_you_mean(name, FOLD_STEPS)}")
            return 2
        world = make_world(fixture_spec(), name, seed=0, texture="solid", options=flat)
        for path in save_goal_images(world.built, args.out):
            print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
