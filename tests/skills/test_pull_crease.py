"""The pull_crease skill: the crease found from depth, the carry it is drawn against, real pulls.

The unit tests build a depth image by hand, as test_flatten.py does: a camera 1 m above the
table looking straight down (1 px = 2 mm at the table) over a 0.30 x 0.20 m cloth centred at
(0.5, 0), 12 mm high (a folded bundle), its crease standing 3 cm along one edge. The simulated
test folds a towel on the world's fixture (the scripted neat fold), then draws its crease out
with the fixture's mocap grippers at the skill's planned points (the world's real grasp).
"""

import numpy as np
import py_trees
import pytest
from tracer_bt.skills.crease import crease_grasps
from tracer_bt.skills.flatness import cloth_view
from tracer_bt.skills.pull_crease import LAST_PLAN, PullCrease, crease_carry, last_carry

from tracer_bt.errors import SkillError
from tracer_bt.geometry import Pose
from tracer_bt.protocols import CameraFrame, CameraIntrinsics

F = 500.0
H, W = 300, 400
CAMERA = Pose(np.array([0.5, 0.0, 1.0]), np.array([0.0, 1.0, 0.0, 0.0]))  # z down, x along x


def _frame(heights):
    """A frame whose pixel (u, v) sees the cloth or table below it, ``heights(x, y)`` [m] high."""
    u, v = np.meshgrid(np.arange(W), np.arange(H))
    k = CameraIntrinsics(F, F, W / 2, H / 2, W, H)
    depth = np.ones((H, W))
    for _ in range(3):
        x = 0.5 + (u - k.cx) / F * depth
        y = -(v - k.cy) / F * depth
        depth = 1.0 - heights(x, y)
    return CameraFrame(np.zeros((H, W, 3), np.uint8), depth.astype(np.float32), k, CAMERA)


def _bundle(x, y):
    inside = (np.abs(x - 0.5) <= 0.15) & (np.abs(y) <= 0.10)
    loop = inside & (x > 0.63)  # the crease's loop along the far edge, x = 0.65
    return np.where(loop, 0.03, np.where(inside, 0.012, 0.0))


def _view():
    return cloth_view(_frame(_bundle), max_z=0.08)


def test_the_grasps_lie_on_the_crease_either_side_of_its_middle():
    view = _view()
    found = crease_grasps(
        view.points, view.cloth, np.array([1.0, 0.0]), ("left", "right"), spacing=0.06
    )
    assert not isinstance(found, str), found
    # the outermost cloth pixel of each strip: the edge at x = 0.65, a few px in (the hand-made
    # depth image converges slowly at the loop's 3 cm step)
    for arm, y in (("left", 0.06), ("right", -0.06)):
        assert found.grasps[arm][0] == pytest.approx(0.65, abs=0.008)
        assert found.grasps[arm][1] == pytest.approx(y, abs=0.016)  # within the strip (band)
    assert found.outward == pytest.approx([1.0, 0.0])
    # the 20 cm edge, 1.5 cm deep, at ~1.9 mm a px 3 cm up: ~105 x 8 px
    assert 650 <= found.crease_px <= 950


def test_the_far_side_and_one_arm():
    view = _view()
    found = crease_grasps(view.points, view.cloth, np.array([-2.0, 0.0]), ("right",), spacing=0.06)
    assert not isinstance(found, str), found
    assert set(found.grasps) == {"right"}
    assert found.grasps["right"][:2] == pytest.approx([0.35, 0.0], abs=0.016)


def test_no_cloth_or_no_direction_is_a_reason():
    empty = cloth_view(_frame(lambda x, y: 0.0 * x))
    assert crease_grasps(empty.points, empty.cloth, np.array([1.0, 0]), ("left",), spacing=0.1) == (
        "no cloth seen on the table"
    )
    view = _view()
    reason = crease_grasps(view.points, view.cloth, np.zeros(2), ("left",), spacing=0.1)
    assert reason.startswith("no fold direction")


def test_the_carry_is_the_last_folds_across_its_edge():
    bb = py_trees.blackboard.Blackboard
    bb.set(
        LAST_PLAN,
        {
            "pick_world": {"left": [0.6, 0.1, 0], "right": [0.6, -0.1, 0]},
            "place_world": {"left": [0.4, 0.12, 0], "right": [0.4, -0.08, 0]},
        },
    )
    # each moves (-0.2, +0.02): the 2 cm along the edge (the picks' line, y) is dropped
    assert last_carry() == pytest.approx([-0.2, 0.0])
    bb.set(
        LAST_PLAN, {"pick_world": {"left": [0.6, 0.1, 0]}, "place_world": {"left": [0.59, 0.1, 0]}}
    )
    assert "no crease side" in last_carry()
    bb.set(LAST_PLAN, {"pick_world": {}, "place_world": {}, "reason": "no region"})
    assert last_carry().startswith("no fold's carry")
    bb.unset(LAST_PLAN)
    assert LAST_PLAN in last_carry()


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"distance": 0.0}, "distance > 0"),
        ({"band": -1.0}, "band > 0"),
        ({"grasp_z": 0.03, "lift_z": 0.02}, "0 < grasp_z <= lift_z"),
    ],
)
def test_bad_params_are_refused_with_the_value(params, message):
    with pytest.raises(SkillError, match=message):
        PullCrease.Params(**params)


def test_pull_crease_needs_no_perception_model():
    skill = PullCrease("pull")
    assert skill.affordances() == () and PullCrease.providers == ()


@pytest.mark.slow
def test_a_folded_towels_crease_drawn_out_lies_closer_to_its_goal():
    """Scripted neat towel fold on the fixture, then the same time settled or the crease drawn."""
    pytest.importorskip("mujoco")
    import mujoco
    from tracer_bt.robots.mujoco import MujocoCamera
    from tracer_bt.robots.world import WorldOptions, fixture_spec, make_world, render_frame
    from tracer_bt.robots.world.scripted import carry, fold_step

    flat = WorldOptions(fold_probability=0.0, wrinkle_probability=0.0, max_yaw_deg=0.0, jitter=0.0)
    spec = fixture_spec()
    world = make_world(spec, "towel", seed=0, texture="solid", options=flat)
    model = spec.compile()
    data = mujoco.MjData(model)
    world.bind(model, data)
    world.settle(data, 0.3)
    camera = MujocoCamera(model)
    try:
        far = world.built.regions["far_left"]
        before = world.positions()[far].mean(axis=0)
        fold_step(world, "final_fold", lay=True)
        moved = world.positions()[far].mean(axis=0) - before  # the fold's carry
        kind = mujoco.mjtState.mjSTATE_INTEGRATION
        folded = np.empty(mujoco.mj_stateSize(model, kind))
        mujoco.mj_getState(model, data, folded, kind)
        world.settle(data, 1.2)  # about the pull's time
        left = world.measure("final_fold").detail
        mujoco.mj_setState(model, data, folded, kind)
        mujoco.mj_forward(model, data)
        p = PullCrease.Params()
        view = cloth_view(render_frame(camera, data), cloth_z=p.cloth_z, max_z=p.max_z)
        found = crease_grasps(
            view.points, view.cloth, -moved[:2], ("left", "right"), spacing=p.spacing, band=p.band
        )
        assert not isinstance(found, str), found
        out = np.array([*found.outward, 0.0]) * p.distance
        moves = {
            a: (g * [1, 1, 0] + [0, 0, p.grasp_z], g * [1, 1, 0] + out)
            for a, g in found.grasps.items()
        }
        kinds = carry(world, moves, height=p.lift_z, speed=0.1, settle=1.0)
        drawn = world.measure("final_fold").detail
    finally:
        camera.close()
    assert set(kinds.values()) == {"grasped"}
    assert found.outward @ -moved[:2] > 0.95 * np.linalg.norm(moved[:2])  # behind the carry
    # measured: error 0.0455 -> 0.0438, IoU 0.928 -> 0.934
    assert drawn["iou"] > left["iou"] + 0.003 and drawn["error"] < left["error"]


def test_a_redo_that_only_shifts_the_bundle_draws_against_the_first_folds_carry():
    bb = py_trees.blackboard.Blackboard
    fold = {"pick_world": {"left": [0.53, 0.15, 0], "right": [0.55, -0.08, 0]},
            "place_world": {"left": [0.29, 0.03, 0], "right": [0.32, -0.12, 0]}}  # fmt: skip
    bb.set(LAST_PLAN, fold)
    carry, source = crease_carry(None)
    assert source == "the last fold's" and np.linalg.norm(carry) > 0.2
    # the re-do (bench episode solid e5): both arms moved ~4 cm along the edge, 4 mm across it
    redo = {"pick_world": {"left": [0.2814, 0.0972, 0], "right": [0.3156, -0.1135, 0]},
            "place_world": {"left": [0.2773, 0.0508, 0], "right": [0.3244, -0.148, 0]}}  # fmt: skip
    bb.set(LAST_PLAN, redo)
    assert "no crease side" in crease_carry(None)[0]  # nothing remembered: no side to draw to
    again, source = crease_carry(carry)
    assert again is carry and source.startswith("an earlier fold's (the last fold's carry is")
    bb.unset(LAST_PLAN)
