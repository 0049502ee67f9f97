"""The flatten skill: flatness from depth, the move that lays a flap back, and real flattening.

The unit tests build a depth image by hand: a camera 1 m above the table looking straight down
(1 px = 2 mm at the table), a 0.30 x 0.20 m cloth one layer up (6 mm) whose corner beyond a
known crease line is folded over (12 mm). The simulated tests flatten corner-folded and
dragged cloth on the world's fixture (the skill's planned move carried by the mocap grippers
with the real grasp) and run the skill itself in the dual-arm cell.
"""

import re

import numpy as np
import py_trees
import pytest
from tracer_bt.skills.flatness import cloth_view, unfold_move
from tracer_bt.skills.flatten import Flatten

from tracer_bt.errors import SkillError
from tracer_bt.geometry import Pose
from tracer_bt.protocols import CameraFrame, CameraIntrinsics

F = 500.0  # px per unit depth: 2 mm per px at 1 m
H, W = 300, 400
CENTRE = np.array([0.5, 0.0])
CAMERA = Pose(np.array([0.5, 0.0, 1.0]), np.array([0.0, 1.0, 0.0, 0.0]))  # z down, x along x


def _frame(heights):
    """A frame whose pixel (u, v) sees the cloth or table below it, ``heights(x, y)`` [m] high."""
    u, v = np.meshgrid(np.arange(W), np.arange(H))
    k = CameraIntrinsics(F, F, W / 2, H / 2, W, H)
    depth = np.ones((H, W))
    for _ in range(3):  # the point seen at depth d: x = 0.5 + (u - cx) d / f, y = -(v - cy) d / f
        x = CENTRE[0] + (u - k.cx) / F * depth
        y = CENTRE[1] - (v - k.cy) / F * depth
        depth = 1.0 - heights(x, y)
    return CameraFrame(np.zeros((H, W, 3), np.uint8), depth.astype(np.float32), k, CAMERA)


def _flat(x, y):
    return np.where((np.abs(x - 0.5) <= 0.15) & (np.abs(y) <= 0.10), 0.006, 0.0)


# The randomiser's corner fold: the far-left corner C = (0.65, 0.10) of the 0.30 x 0.20 m cloth,
# folded across the line whose normal N points along the diagonal to C, 30 % of the way in
C = np.array([0.65, 0.10])
N = np.array([0.15, 0.10]) / np.hypot(0.15, 0.10)
ON_CREASE = C - N * np.hypot(0.15, 0.10) * 0.3
TIP = C - 2 * ((C - ON_CREASE) @ N) * N  # where the corner lies after the fold: (0.560, 0.040)
# the triangle beyond the line: legs 0.065 m (along the top edge) and 0.0975 m (the side)
FLAP_AREA = 0.5 * 0.065 * 0.0975


def _folded(x, y):
    inside = (np.abs(x - 0.5) <= 0.15) & (np.abs(y) <= 0.10)
    d = (x - ON_CREASE[0]) * N[0] + (y - ON_CREASE[1]) * N[1]
    mx, my = x - 2 * d * N[0], y - 2 * d * N[1]  # the mirror image across the crease
    flap = inside & (d < 0) & (np.abs(mx - 0.5) <= 0.15) & (np.abs(my) <= 0.10)
    z = np.where(inside & (d <= 0), 0.006, 0.0)  # the corner beyond the crease is gone
    return np.where(flap, 0.012, z)


@pytest.mark.parametrize("layers", [1, 2])
def test_a_flat_cloth_has_its_area_and_nothing_raised(layers):
    view = cloth_view(_frame(lambda x, y: layers * _flat(x, y)))
    assert view.flatness.area_m2 == pytest.approx(0.06, rel=0.05)  # 0.30 x 0.20 m
    assert view.flatness.raised_fraction == 0.0
    assert unfold_move(view) is None


@pytest.mark.parametrize("layers", [1, 2])
def test_a_folded_corner_is_raised_and_laid_back_across_its_crease(layers):
    # a two-layer garment lies 12 mm high, its folded corner 24 mm: raised is relative
    view = cloth_view(_frame(lambda x, y: layers * _folded(x, y)))
    # the corner triangle is gone from the outline and lies on the cloth, two layers up; the
    # 4 mm cells its 28 cm outline cuts count whole (+12 % on its 0.0032 m^2)
    assert view.flatness.area_m2 == pytest.approx(0.06 - FLAP_AREA, rel=0.05)
    assert view.flatness.raised_fraction == pytest.approx(FLAP_AREA / (0.06 - FLAP_AREA), rel=0.15)
    move = unfold_move(view, inset=0.0, overshoot=0.0)
    assert move is not None
    assert move.normal == pytest.approx(N, abs=0.03)
    assert move.crease is not None and abs((move.crease - ON_CREASE) @ N) < 0.006  # on the crease
    # grasped at the folded corner's tip, on the flap's top, and laid back where it was
    assert move.grasp[:2] == pytest.approx(TIP, abs=0.006)
    assert move.grasp[2] == pytest.approx(layers * 0.012, abs=0.001)
    assert move.place[:2] == pytest.approx(C, abs=0.012)
    assert move.place[2] == 0.0


# A cuff folded back along its sleeve: a 0.30 x 0.08 m sleeve off a 0.15 x 0.24 m body, its end
# folded back across a crease 10 deg off square, 10 cm from the cuff. The flap is as wide as the
# sleeve it lies on, so its long sides meet bare table (10 cm each) as its crease does (8 cm);
# the fold's rounded edge lies 5 mm beyond the crease, one layer high (cloth, not raised)
S_CREASE = np.array([0.55, 0.0])
S_N = np.array([np.cos(np.radians(10)), np.sin(np.radians(10))])
S_TIP = np.array([0.65, 0.04])  # the cuff corner farthest beyond the crease


def _sleeve_folded(x, y):
    body = (x >= 0.20) & (x < 0.35) & (np.abs(y) <= 0.12)
    sleeve = (x >= 0.35) & (x <= 0.65) & (np.abs(y) <= 0.04)
    d = (x - S_CREASE[0]) * S_N[0] + (y - S_CREASE[1]) * S_N[1]
    mx, my = x - 2 * d * S_N[0], y - 2 * d * S_N[1]
    flap = (d < 0) & (mx <= 0.65) & (np.abs(my) <= 0.04)  # the cuff's end, mirrored
    under = body | (sleeve & (d <= 0))
    bend = sleeve & (d > 0) & (d <= 0.005)
    flap = flap | bend
    return np.where(flap & under, 0.012, np.where(under | flap, 0.006, 0.0))


def test_a_cuff_folded_back_along_its_sleeve_is_laid_back_outward_not_along_the_sleeve():
    view = cloth_view(_frame(_sleeve_folded))
    assert view.flatness.raised_fraction > 0.1
    move = unfold_move(view, inset=0.0, overshoot=0.0)
    assert move is not None
    # the crease, not a long side of the flap (whose normal would be across the sleeve)
    assert move.normal == pytest.approx(S_N, abs=0.05)
    assert abs((move.crease - S_CREASE) @ S_N) < 0.006
    # the cuff's far corner grasped where it lies and laid back where it was
    assert move.grasp[:2] == pytest.approx(S_TIP - 2 * ((S_TIP - S_CREASE) @ S_N) * S_N, abs=0.008)
    assert move.place[:2] == pytest.approx(S_TIP, abs=0.012)


def test_the_overshoot_and_inset_move_the_points_along_the_crease_normal():
    view = cloth_view(_frame(_folded))
    plain = unfold_move(view, inset=0.0, overshoot=0.0)
    moved = unfold_move(view, inset=0.01, overshoot=0.02)
    # inset: grasp 1 cm nearer the crease, its mirror 1 cm nearer too; overshoot 2 cm beyond
    assert (moved.grasp - plain.grasp)[:2] @ N == pytest.approx(0.01, abs=0.004)
    assert (moved.place - plain.place)[:2] @ N == pytest.approx(-0.01 + 0.02, abs=0.004)


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"target": 1.5}, "target must be in [0, 1)"),
        ({"max_moves": 0}, "max_moves must be >= 1"),
        ({"layer": 0.0}, "layer > 0, got 0.003, 0.0"),
    ],
)
def test_bad_params_are_refused_with_the_value(params, message):
    with pytest.raises(SkillError, match=re.escape(message)):
        Flatten.Params(**params)


def test_flatten_needs_no_perception_model():
    assert Flatten.providers == ()
    assert Flatten("f").affordances() == ()


def _fixture(name, seed, options):
    """(world, camera, data) of ``name`` on the world's fixture cell, settled."""
    import mujoco
    from tracer_bt.robots.mujoco import MujocoCamera
    from tracer_bt.robots.world import fixture_spec, make_world

    spec = fixture_spec()
    world = make_world(spec, name, seed=seed, texture="solid", options=options)
    model = spec.compile()
    data = mujoco.MjData(model)
    world.bind(model, data)
    world.settle(data, 0.5)
    return world, MujocoCamera(model), data


def _flat_error(world):
    """Goal-aligned error against the flat cloth and table coverage / flat coverage."""
    from tracer_bt.robots.world.alignment import align, mesh_area
    from tracer_bt.robots.world.measures import coverage

    b = world.built
    tris = b.mesh.triangles
    error = align(world.positions(), b.rest, mesh_area(b.flat_uv, tris)).error
    return error, coverage(world.positions(), tris) / coverage(b.rest, tris)


def _lay_back(world, camera, data, grasp_height=None):
    """Look, plan the flatten move and make it with the fixture's mocap gripper (real grasp)."""
    from tracer_bt.robots.world import render_frame
    from tracer_bt.robots.world.scripted import carry

    if grasp_height is None:  # the skill's
        grasp_height = Flatten.Params().grasp_height
    view = cloth_view(render_frame(camera, data))
    move = unfold_move(view)
    assert move is not None, view.flatness
    arm = "left" if move.grasp[1] >= 0 else "right"
    carry(world, {arm: (move.grasp + [0, 0, grasp_height], move.place)}, lay=True)
    return view.flatness


def _one_move_on_a_fold(name, seed):
    """(flat error, coverage, flatness) before and after one planned move; a fold for certain."""
    from tracer_bt.robots.world import WorldOptions, render_frame

    world, camera, data = _fixture(name, seed, WorldOptions(fold_probability=1.0))
    try:
        error0, cover0 = _flat_error(world)
        before = _lay_back(world, camera, data)
        error1, cover1 = _flat_error(world)
        after = cloth_view(render_frame(camera, data)).flatness
    finally:
        camera.close()
    return (error0, cover0, before), (error1, cover1, after)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "seed"), [("towel", 22), ("pants", 22), ("shorts", 22), ("towel", 32)]
)
def test_a_corner_folded_garment_lies_flat_after_one_move(name, seed):
    pytest.importorskip("mujoco")

    # a fold drawn for certain: a corner 25-40 % folded over (towel 32: closing 2 cm above the
    # flap took a point of the layer below too, and the move left 30 % raised)
    (error0, cover0, before), (error1, cover1, after) = _one_move_on_a_fold(name, seed)
    # measured: error 0.020-0.024 -> 0.004-0.005, coverage 0.93 -> 0.99-1.0, raised 5-7 % -> <2 %
    assert error0 > 0.015 and cover0 < 0.95 and before.raised_fraction > 0.04
    assert error1 < 0.4 * error0 and error1 < 0.008
    assert cover1 > 0.98 and after.raised_fraction <= 0.03


@pytest.mark.slow
@pytest.mark.parametrize("seed", [2, 5])
def test_a_hoodie_cuff_folded_back_along_its_sleeve_lies_flat_after_one_move(seed):
    pytest.importorskip("mujoco")

    # seed 2: the left cuff's end folded back onto its sleeve, 5: the right one's (with a corner
    # of the hem); the crease once fitted along the sleeve's sides left them at 0.020 / 0.022
    (error0, _, before), (error1, _, after) = _one_move_on_a_fold("cloth_hat", seed)
    # measured: error 0.026 / 0.036 -> 0.007 / 0.006, raised 5.3 / 6.5 % -> 2.7 / 2.4 %
    assert error0 > 0.02 and before.raised_fraction > 0.04
    assert error1 < 0.35 * error0 and error1 < 0.01
    assert after.raised_fraction <= Flatten.Params().target


@pytest.mark.slow
def test_a_flat_hoodie_is_left_alone():
    pytest.importorskip("mujoco")
    from tracer_bt.robots.world import WorldOptions, render_frame

    world, camera, data = _fixture("cloth_hat", 1, WorldOptions(fold_probability=0.0))
    try:
        view = cloth_view(render_frame(camera, data))
    finally:
        camera.close()
    # the hood, sleeves and body lie one layer high: nothing raised, no move
    assert view.flatness.area_m2 > 0.1
    assert view.flatness.raised_fraction <= 0.005
    assert unfold_move(view) is None


@pytest.mark.slow
def test_a_dragged_towel_is_much_flatter_after_one_move():
    pytest.importorskip("mujoco")
    from tracer_bt.robots.world import WorldOptions
    from tracer_bt.robots.world.scripted import carry

    flat = WorldOptions(fold_probability=0.0, wrinkle_probability=0.0, max_yaw_deg=0.0, jitter=0.0)
    world, camera, data = _fixture("towel", 0, flat)
    try:
        p = world.positions()
        far = p[int(np.argmax(p[:, 0]))]  # the far edge dragged back 0.3 m, 3 cm up
        carry(world, {"left": (far, far - [0.3, 0.1, 0])}, height=0.03, speed=0.3)
        error0, cover0 = _flat_error(world)
        # closing 2 cm above the heap: from the skill's 2.5 cm no cloth point is within reach
        # (the move leaves it as it was, error 0.228); 2.5 cm is for flaps (module doc)
        _lay_back(world, camera, data, grasp_height=0.02)
        error1, cover1 = _flat_error(world)
    finally:
        camera.close()
    # measured: error 0.228 -> 0.030, coverage 0.57 -> 0.92
    assert error0 > 0.15 and cover0 < 0.7
    assert error1 < 0.3 * error0 and cover1 > cover0 + 0.2


@pytest.mark.slow
def test_the_skill_flattens_a_folded_towel_in_the_dual_arm_cell():
    pytest.importorskip("mujoco")
    from tracer_bt.robots.mujoco.session import open_sim

    from tracer_bt.context import RunContext
    from tracer_bt.loader import TaskInfo
    from tracer_bt.providers import RunOptions

    session = open_sim(TaskInfo("t", "towel", "final_fold"), RunOptions(seed=22))  # a fold
    log = []

    class Journal:
        def event(self, name, **data):
            log.append((name, data))

    try:
        error0, _ = _flat_error(session.world)
        context = RunContext(robot=session.robot, world=session.world, journal=Journal())
        skill = Flatten("flatten")
        skill.setup(context=context)
        for _ in range(3000):
            skill.tick_once()
            if skill.status != py_trees.common.Status.RUNNING:
                break
            session.robot.spin(0.02)
        error1, cover1 = _flat_error(session.world)
    finally:
        session.close()
    assert skill.status == py_trees.common.Status.SUCCESS, skill.reason
    plans = [d for n, d in log if n == "flatten_plan"]
    done = next(d for n, d in log if n == "flatten_done")
    assert plans[0]["raised_fraction"] > 0.03 and "move" in plans[0]
    assert plans[-1].get("flat") and done["after"]["raised_fraction"] <= 0.03
    assert done["moves"] == len(plans) - 1 >= 1
    assert error1 < 0.5 * error0 and cover1 > 0.97
