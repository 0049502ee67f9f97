"""Rendering one dataset scene: frames of a randomised object, cropped, with the GT of each
affordance that applies.

A scene is an (object, seed, texture, state) drawn in the dual-arm cell. Its frames are the
settled object with the arms at home and, when drawn, with an arm reaching over the cloth (arms
in view, on its way and at rest: the GT is occlusion-aware, the camera mask paints the arms out
from their joints).
States: the scene's random corner fold and wrinkle, or an intermediate task state (a fold line
across the object as the tasks make them: hood or top folded down, a side or sleeve folded in,
half folded), applied isometrically before the cloth settles.

Each frame is cropped to a square around the camera-side object mask (15 % margin), as the
model sees it at run time: RGB and the camera mask at ``IMAGE_SIZE``, the GT heatmaps and the
simulator's object mask at 224 (the metrics' size). The GT is computed with the simulator's
true camera pose; the camera mask with the hand-eye pose (a jittered camera is a calibration
error the robot does not know about).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

__all__ = [
    "IMAGE_SIZE",
    "GT_SIZE",
    "SceneSpec",
    "crop_box",
    "crop",
    "frame_record",
    "render_scene",
    "write_frame",
]

IMAGE_SIZE = 128
GT_SIZE = 224
STATES = ("random", "top_folded", "side_folded", "half_folded")


@dataclass(frozen=True)
class SceneSpec:
    """What to render: object, seed, texture (a family or an image file), state, split."""

    object_name: str
    seed: int
    texture: str
    family: str
    state: str
    split: str
    arms_in_view: bool


def crop_box(mask: np.ndarray, margin: float = 0.15, min_size: int = 48) -> tuple[int, int, int]:
    """Square (x0, y0, size) [px] around ``mask``'s bounding box; the image centre if empty."""
    h, w = mask.shape
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        size = min(h, w) // 2
        return (w - size) // 2, (h - size) // 2, size
    cx, cy = (xs.min() + xs.max()) / 2, (ys.min() + ys.max()) / 2
    extent = max(xs.max() - xs.min() + 1, ys.max() - ys.min() + 1, min_size)
    size = int(round(extent * (1 + 2 * margin)))
    return int(round(cx - size / 2)), int(round(cy - size / 2)), size


def crop(image: np.ndarray, box: tuple[int, int, int], size: int, *, nearest=False) -> np.ndarray:
    """``image``'s square ``box`` (zero-padded where it leaves the image) resized to ``size``."""
    import cv2

    x0, y0, s = box
    h, w = image.shape[:2]
    out = np.zeros((s, s, *image.shape[2:]), image.dtype)
    sx0, sy0, sx1, sy1 = max(x0, 0), max(y0, 0), min(x0 + s, w), min(y0 + s, h)
    if sx1 > sx0 and sy1 > sy0:
        out[sy0 - y0 : sy1 - y0, sx0 - x0 : sx1 - x0] = image[sy0:sy1, sx0:sx1]
    interp = cv2.INTER_NEAREST if nearest else cv2.INTER_AREA
    return cv2.resize(out, (size, size), interpolation=interp)


def _task_fold(odef, state: str, rng: np.random.Generator):
    """An intermediate task state as an isometric fold line in the flat frame."""
    from tracer_bt.robots.world.randomise import Deformation

    ring = odef.rings[0]
    lo, hi = ring.min(axis=0), ring.max(axis=0)
    if state == "top_folded":  # hood / top / far edge folded towards the robot
        point, normal = (0.0, lo[1] + rng.uniform(0.6, 0.8) * (hi[1] - lo[1])), (0.0, 1.0)
    elif state == "side_folded":  # a sleeve or side folded in
        side = float(rng.choice([-1.0, 1.0]))
        u = (hi[0] if side > 0 else lo[0]) - side * rng.uniform(0.2, 0.35) * (hi[0] - lo[0])
        point, normal = (u, 0.0), (side, 0.0)
    else:  # half folded: far half onto the near half
        point, normal = (0.0, lo[1] + rng.uniform(0.45, 0.55) * (hi[1] - lo[1])), (0.0, 1.0)
    return Deformation(fold=(tuple(map(float, point)), normal), wrinkle=None)


def frame_record(world, robot, frame, spec: SceneSpec, index: int) -> dict:
    """One dataset frame of ``world`` as ``frame`` shows it: crops, GT per affordance, meta."""
    import mujoco
    from tracer_bt.perception.mask import arm_capsules_world, mask_iou, object_mask
    from tracer_bt.robots.mujoco.camera import camera_in_world

    truth = dataclasses.replace(frame, camera_in_world=camera_in_world(world.model, world.data))
    joints = {a: s.q for a, s in robot.state().arms.items()}
    cmask = object_mask(frame, arm_capsules_world(joints))
    flex = mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_FLEX, world.built.flex_name)
    seg = frame.segmentation == world.model.ngeom + flex
    box = crop_box(cmask)
    heat = {}
    for aff, regions in sorted(world.built.odef.affordances.items()):
        if regions:
            g = crop(world.affordance_map(truth, aff), box, GT_SIZE)
            if g.max() > 0.05:  # the region is in view
                heat[aff] = np.round(np.clip(g, 0, 1) * 255).astype(np.uint8)
    return {
        "rgb": crop(frame.rgb, box, IMAGE_SIZE),
        "cmask": crop(cmask.astype(np.uint8), box, IMAGE_SIZE, nearest=True),
        "gt_mask": crop(world.object_mask(truth).astype(np.uint8), box, GT_SIZE, nearest=True),
        "heat": heat,
        "meta": {
            **dataclasses.asdict(spec),
            "frame": index,
            "box": list(box),
            "mask_iou": round(mask_iou(cmask, seg), 4),
        },
    }


def write_frame(out, spec: SceneSpec, rec: dict) -> dict:
    """Write ``rec`` (a :func:`frame_record`) as ``out/<object>_<seed>_<frame>.npz``; its meta."""
    from pathlib import Path

    meta = rec["meta"]
    name = f"{spec.object_name}_{spec.seed}_{meta['frame']}.npz"
    heat = {f"heat_{a}": h for a, h in rec["heat"].items()}
    np.savez_compressed(
        Path(out) / name, rgb=rec["rgb"], cmask=rec["cmask"], gt_mask=rec["gt_mask"], **heat
    )
    return {**meta, "file": name, "affordances": sorted(rec["heat"])}


def render_scene(spec: SceneSpec, settle: float = 0.3) -> list[dict]:
    """Render ``spec``'s frames; each a dict of rgb, cmask, gt_mask, heat {aff: uint8}, meta."""
    from tracer_bt.robots.kinematics import top_down_pose
    from tracer_bt.robots.models import cell_spec
    from tracer_bt.robots.mujoco import MujocoRobot
    from tracer_bt.robots.world import WorldOptions, make_world
    from tracer_bt.robots.world.objects import object_def

    rng = np.random.default_rng([spec.seed, 7])
    options = WorldOptions(
        max_yaw_deg=25.0,
        fold_probability=0.3,
        wrinkle_probability=0.6,
        light_jitter=0.4,
        camera_jitter=0.015,
    )
    spec_m = cell_spec()
    world = make_world(
        spec_m, spec.object_name, seed=spec.seed, texture=spec.texture, options=options
    )
    if spec.state != "random" and object_def(spec.object_name).mount == "table":
        world.deformation = _task_fold(world.built.odef, spec.state, rng)
    robot = MujocoRobot(spec_m.compile(), hooks=[world])
    try:
        world.settle(robot, settle)
        records = [frame_record(world, robot, robot.camera(), spec, 0)]
        if spec.arms_in_view:
            pos = world.positions()
            target = pos[rng.integers(len(pos))] + [0.0, 0.0, rng.uniform(0.06, 0.2)]
            arm = "left" if target[1] > 0 else "right"
            try:
                handle = robot.move_poses({arm: top_down_pose(target, float(rng.uniform(-1, 1)))})
            except Exception:  # an unreachable pose (IK): the scene keeps its first frame
                return records
            for k in range(100):
                if handle.done:
                    break
                robot.spin(0.05)
                if k == 8:  # on its way: the arm elsewhere in view, for one render more
                    records.append(frame_record(world, robot, robot.camera(), spec, 2))
            if handle.done and not handle.error:
                records.append(frame_record(world, robot, robot.camera(), spec, 1))
        return records
    finally:
        robot.close()
