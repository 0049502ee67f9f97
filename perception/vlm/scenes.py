"""Randomised scenes in the states the universal tree asks about, with every question's truth.

The vision backend learns, and ``tracer-bt eval-cot`` scores, on frames of objects not only
lying as dropped but half-way through their task: a hood folded or not quite, cuffs brought
part of the way to the hem, a tissue pulled partly out, a mask lifted a little or clear of the
table. :func:`scene_states` builds a scene on the world's test cell (table, camera, mocap
grippers), settles it, then moves the regions that the tree's skills would move (hood tip to
the body, cuffs to the hem, ...), each move going a random fraction (0.4 .. 1.15) of the way:
garment folds as kinematic folds (folds.py; or carried, ``physics=True``), the tissue, the
curtain and lifted objects carried with the world's real grasp. A frame is taken in the
initial state and after every move, and the truth of each question comes from the world's
own facts and measures (what the oracle answers). The camera stands anywhere between the test
cell's and the dual-arm cell's (``CAMERAS``). The frames carry RGB and depth only:
segmentation is dropped here.
"""

from __future__ import annotations

import dataclasses
import os
import zlib
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass

import numpy as np

from tracer_bt.protocols import CameraFrame

__all__ = ["PLANS", "SceneState", "TOPICS", "scene_states", "truths"]

#: Every topic the universal tree asks, in the tree's order.
TOPICS = (
    "category",
    "tissue_pulled",
    "curtains_pulled",
    "lifted",
    "rolled",
    "hood",
    "hood_folded",
    "sleeve",
    "sleeves_at_center",
    "cuffs_at_hem",
    "leg",
    "legs_folded",
    "final_fold",
)

Moves = dict[str, tuple[np.ndarray, np.ndarray]]  # arm -> (start, goal) world [m]


@dataclass(frozen=True)
class SceneState:
    """One frame of a scene and the truth of every topic (None where it does not apply)."""

    object_name: str
    seed: int
    texture: str
    step: str  # "initial" or the move just made, with its fraction ("hood 0.72")
    frame: CameraFrame
    truth: dict[str, str | None]
    grippers: dict[str, list[float]]  # arm -> mocap gripper position [m] (what the robot knows)
    capsules: tuple = ()  # the robot's arms in view as (p0, p1, radius) [m]: painted out too


def _c(world, region: str) -> np.ndarray:
    return world.region_points(region).mean(axis=0)


def _near_y(world, region: str, point: np.ndarray) -> np.ndarray:
    pts = world.region_points(region)
    return pts[np.argmin(np.abs(pts[:, 1] - point[1]))]


def _hood(w) -> Moves:
    return {"left": (_c(w, "hood_tip"), _c(w, "put_hood"))}


def _cuffs_hem(w) -> Moves:
    return {
        a: (_c(w, f"{a}_cuff"), _near_y(w, "hem", _c(w, f"{a}_cuff")) * [1, 0.5, 1] + [0.02, 0, 0])
        for a in ("left", "right")
    }


def _cuffs_centre(w) -> Moves:
    centre = _c(w, "body_center")
    return {
        "left": (_c(w, "left_cuff"), centre - [0.03, 0, 0]),
        "right": (_c(w, "right_cuff"), centre + [0.03, 0, 0]),
    }


def _strap(arm: str, side: float) -> Callable:
    return lambda w: {arm: (_c(w, f"{arm}_strap"), _c(w, "body_center") + [0.06, side * 0.01, 0])}


def _top_final(w) -> Moves:
    hem = _c(w, "hem")
    return {
        a: (_c(w, f"{a}_shoulder"), [hem[0], _c(w, f"{a}_shoulder")[1], hem[2]])
        for a in ("left", "right")
    }


def _straps_final(w) -> Moves:
    return {
        a: (_c(w, f"{a}_strap"), _near_y(w, "hem", _c(w, f"{a}_strap")) + [0.02, 0, 0])
        for a in ("left", "right")
    }


def _legs(w) -> Moves:
    out = {}
    for a in ("left", "right"):
        end = _c(w, f"{a}_leg_end")
        out[a] = (end, _near_y(w, "waist_band", end) - [0.03, 0, 0])
    return out


def _shorts_final(w) -> Moves:
    return {a: (_c(w, f"{a}_waist"), _c(w, f"{a}_leg_end")) for a in ("left", "right")}


def _towel(w) -> Moves:
    return {
        "left": (_c(w, "far_left"), _c(w, "near_left")),
        "right": (_c(w, "far_right"), _c(w, "near_right")),
    }


def _tissue(w) -> Moves:
    tip = _c(w, "tip")
    return {"left": (tip, tip + [0, 0.2, 0])}


def _curtain(w) -> Moves:
    edge = _c(w, "leading_edge")
    return {"right": (edge, edge + [0, 0.2, 0])}


#: Per object: the moves of its task in the tree's order, as (name, moves(world)).
#: ``lift`` is special: the hang region is raised and held (not released) for the frame.
PLANS: dict[str, tuple[tuple[str, Callable | None], ...]] = {
    "cloth_hat": (("hood", _hood), ("cuffs_hem", _cuffs_hem), ("final", _top_final)),
    "long_T-shirt": (("cuffs_hem", _cuffs_hem), ("final", _top_final)),
    "short_T-shirt": (("cuffs_centre", _cuffs_centre), ("final", _top_final)),
    "cloth_sleeveless": (
        ("strap_left", _strap("left", 1.0)),
        ("strap_right", _strap("right", -1.0)),
        ("final", _straps_final),
    ),
    "dress": (
        ("strap_left", _strap("left", 1.0)),
        ("strap_right", _strap("right", -1.0)),
        ("final", _straps_final),
    ),
    "pants": (("legs", _legs),),
    "shorts": (("final", _shorts_final),),
    "towel": (("final", _towel),),
    "tissue": (("pull", _tissue),),
    "curtains": (("pull", _curtain),),
    "mask": (("lift", None),),
    "hat": (("lift", None),),
    "bag": (("lift", None),),
    "socks": (("lift", None),),
    "tie": (),
}


def truths(world) -> dict[str, str | None]:
    """Each topic's truth: the object's facts, its measures (yes / no); None elsewhere."""
    facts, measures = world.built.odef.facts, world.measures()
    return {t: world.fact(t) if t in facts or t in measures else None for t in TOPICS}


def _partial(moves: Moves, fraction: float) -> Moves:
    return {a: (s, s + fraction * (np.asarray(g) - s)) for a, (s, g) in moves.items()}


def _lift(world, model, data, fraction: float) -> None:
    """Grasp the hang region with the left mocap gripper and raise it, held, by 0.32 m x f."""
    import mujoco

    region = world.built.odef.affordances["hang"][0]
    start = _c(world, region)
    mocap = model.body_mocapid[model.body("left_gripper").id]
    data.mocap_pos[mocap] = start
    mujoco.mj_forward(model, data)
    world.on_gripper("left", True)
    steps = max(1, int(0.32 * fraction / 0.3 / model.opt.timestep))
    for k in range(1, steps + 1):
        data.mocap_pos[mocap] = start + [0, 0, 0.32 * fraction * k / steps]
        mujoco.mj_step(model, data)
        world.after_step()
    world.settle(None, 0.3)


PARKED = {"left": (0.0, 0.6, 1.5), "right": (0.0, -0.6, 1.5)}  # above and behind the camera


def _park(model, data, arms: Iterable[str] = ("left", "right")) -> None:
    """Move released mocap grippers out of view (a robot's arms retract before it looks)."""
    for arm in arms:
        data.mocap_pos[model.body_mocapid[model.body(f"{arm}_gripper").id]] = PARKED[arm]


def _grippers(model, data) -> dict[str, list[float]]:
    return {
        arm: [float(v) for v in data.mocap_pos[model.body_mocapid[model.body(f"{arm}_gripper").id]]]
        for arm in ("left", "right")
    }


#: The test cell's camera and the dual-arm cell's (both look at the workspace centre): scenes
#: are seen from anywhere between them, so what is learnt on one holds on the other.
CAMERAS = ((0.05, 0.0, 0.95), (-0.1, 0.0, 1.1))


def _place_camera(spec, rng: np.random.Generator) -> None:
    from tracer_bt.robots.world.fixture import CAMERA_TARGET, look_at_quat

    u = float(rng.uniform(0.0, 1.0))
    pos = (1 - u) * np.asarray(CAMERAS[0]) + u * np.asarray(CAMERAS[1])
    camera = spec.camera("ego_camera")
    camera.pos = pos
    camera.quat = look_at_quat(pos, CAMERA_TARGET)


def _shot(world, model, data, camera, seed: int, step: str) -> SceneState:
    from tracer_bt.robots.world import render_frame

    frame = dataclasses.replace(render_frame(camera, data), segmentation=None)
    truth, grippers = truths(world), _grippers(model, data)
    return SceneState(world.object_name, seed, world.texture, step, frame, truth, grippers)


def scene_states(
    objects: Iterable[str],
    seeds: Iterable[int],
    *,
    textures: Iterable[str | None] = (None,),
    size: tuple[int, int] = (320, 240),
    max_steps: int | None = None,
    physics: bool = False,
    fractions: tuple[float, float] = (0.4, 1.15),
) -> Iterator[SceneState]:
    """Yield the frames of each (object, seed, texture) scene: initial, then after each move.

    Args:
        objects: object names.
        seeds: scene seeds (placement, deformation, texture colours, fractions).
        textures: texture kinds or image files, cycled over the seeds (None: drawn).
        size: rendered (width, height) [px].
        max_steps: stop each scene after this many moves (None: the whole plan).
        fractions: range of the fraction of the way each move goes (uniform).
        physics: carry the garments' folds with the grippers (seconds per move) instead of
            the kinematic fold of :mod:`~tracer_bt.perception.vlm.folds` (tissue, curtain and
            lifts are always carried).
    """
    os.environ.setdefault("MUJOCO_GL", "egl")
    import mujoco
    from tracer_bt.perception.vlm.folds import fold_over
    from tracer_bt.robots.mujoco import MujocoCamera
    from tracer_bt.robots.world import WorldOptions, fixture_spec, make_world
    from tracer_bt.robots.world.scripted import carry

    textures = list(textures) or [None]
    options = WorldOptions(camera_jitter=0.01)
    for name in objects:
        for i, seed in enumerate(seeds):
            texture = textures[i % len(textures)]
            spec = fixture_spec()
            _place_camera(spec, np.random.default_rng([seed, 11]))
            for arm in ("left", "right"):  # a robot paints its own gripper out of the mask
                for geom in spec.body(f"{arm}_gripper").geoms:
                    geom.rgba = [0.2, 0.2, 0.2, 0.0]
            world = make_world(spec, name, seed=seed, texture=texture, options=options)
            model = spec.compile()
            data = mujoco.MjData(model)
            world.bind(model, data)
            _park(model, data)
            world.settle(data, 0.3)
            camera = MujocoCamera(model, width=size[0], height=size[1])
            rng = np.random.default_rng([seed, zlib.crc32(name.encode())])
            try:
                yield _shot(world, model, data, camera, seed, "initial")
                for k, (step, moves) in enumerate(PLANS[name]):
                    if max_steps is not None and k >= max_steps:
                        break
                    fraction = float(rng.uniform(*fractions))
                    if moves is None:
                        _lift(world, model, data, fraction)
                        _park(model, data, ["right"])
                    else:
                        planned = _partial(moves(world), fraction)
                        if world.built.odef.mount == "table" and not physics:
                            fold_over(world, data, planned)
                        else:
                            height = 0.3 if name == "tissue" else None
                            if name == "curtains":
                                height = float(_c(world, "leading_edge")[2])
                            carry(world, planned, height=height, speed=0.5)
                            _park(model, data)
                            mujoco.mj_forward(model, data)
                    yield _shot(world, model, data, camera, seed, f"{step} {fraction:.2f}")
            finally:
                camera.close()
