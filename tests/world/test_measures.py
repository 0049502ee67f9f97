"""Scripted folds (mocap grippers, real grasp equalities) move the measures the right way."""

import numpy as np
import pytest
from tracer_bt.robots.world.measures import MeasureInput, coverage, final_fold
from tracer_bt.robots.world.scripted import carry

from .conftest import build


def _centre(world, region):
    return world.region_points(region).mean(axis=0)


def test_coverage_of_a_flat_square_matches_its_area():
    # 0.2 x 0.1 m rectangle as two triangles: 0.02 m^2 within the 4 mm raster's edge error
    pts = np.array([[0, 0, 0], [0.2, 0, 0], [0.2, 0.1, 0], [0, 0.1, 0]], float)
    area = coverage(pts, np.array([[0, 1, 2], [0, 2, 3]]))
    assert area == pytest.approx(0.02, rel=0.08)


def test_towel_half_fold_passes_final_fold():
    world, _, _ = build("towel")
    world.settle(None, 0.2)
    before = world.measure("final_fold")
    assert not before.passed and before.value == pytest.approx(1.0, abs=0.05)
    moves = {
        "left": (_centre(world, "far_left"), _centre(world, "near_left")),
        "right": (_centre(world, "far_right"), _centre(world, "near_right")),
    }
    assert carry(world, moves, speed=0.3) == {"left": "grasped", "right": "grasped"}
    after = world.measure("final_fold")
    assert 0.4 < after.value < 0.7, after
    assert after.detail["keypoint"] < 0.15
    assert after.passed
    assert world.fact("final_fold") == "yes"


def test_short_sleeve_to_centre_passes_sleeves_at_center():
    world, _, _ = build("short_T-shirt")
    world.settle(None, 0.2)
    before = world.measure("sleeves_at_center")
    assert not before.passed
    centre = _centre(world, "body_center")
    moves = {
        arm: (_centre(world, f"{arm}_cuff"), centre + [0.0, 0.0, 0.0]) for arm in ("left", "right")
    }
    moves["right"] = (moves["right"][0], centre + [0.03, 0, 0])  # land side by side
    moves["left"] = (moves["left"][0], centre - [0.03, 0, 0])
    carry(world, moves)
    after = world.measure("sleeves_at_center")
    assert after.value < before.value * 0.5
    assert after.passed, after
    assert world.fact("sleeves_at_center") == "yes"


@pytest.mark.slow
def test_hoodie_hood_then_cuffs_then_final_fold():
    world, _, _ = build("cloth_hat")
    world.settle(None, 0.2)
    assert world.measure("hood_folded").value < 0.1
    carry(world, {"left": (_centre(world, "hood_tip"), _centre(world, "put_hood"))})
    hood = world.measure("hood_folded")
    assert hood.passed, hood
    before = world.measure("cuffs_at_hem")
    hem = world.region_points("hem")
    goals = {
        arm: hem[np.argmin(np.abs(hem[:, 1] - _centre(world, f"{arm}_cuff")[1]))]
        for arm in ("left", "right")
    }
    carry(
        world,
        {
            arm: (_centre(world, f"{arm}_cuff"), goals[arm] * [1, 0.5, 1] + [0.02, 0, 0])
            for arm in ("left", "right")
        },
    )
    cuffs = world.measure("cuffs_at_hem")
    assert cuffs.value < before.value and cuffs.passed, cuffs
    carry(
        world,
        {
            arm: (
                _centre(world, f"{arm}_shoulder"),
                _centre(world, "hem") * [1, 0, 1] + [0, _centre(world, f"{arm}_shoulder")[1], 0],
            )
            for arm in ("left", "right")
        },
    )
    final = world.measure("final_fold")
    assert final.passed, final


def test_pulling_the_tissue_tip_pulls_it_out():
    world, _, _ = build("tissue")
    world.settle(None, 0.3)
    before = world.measure("tissue_pulled")
    assert 0.2 < before.value < 0.8 and not before.passed  # tip out, the rest in the box
    tip = world.region_points("tip").mean(axis=0)
    carry(world, {"left": (tip, tip + [0, 0.2, 0])}, height=0.3, speed=0.3, settle=0.5)
    after = world.measure("tissue_pulled")
    assert after.passed, after


def test_pulling_the_curtain_edge_along_the_rod_opens_it():
    world, _, _ = build("curtains")
    world.settle(None, 0.3)
    assert world.measure("curtains_pulled").value < 0.05
    edge = world.region_points("leading_edge").mean(axis=0)
    carry(world, {"right": (edge, edge + [0, 0.2, 0])}, height=edge[2], speed=0.3)
    after = world.measure("curtains_pulled")
    assert after.passed and after.detail["ring_mean_shift"] > 0.1, after


def test_lifting_the_mask_by_a_strap_counts_as_lifted():
    import mujoco

    world, model, data = build("mask")
    world.settle(None, 0.2)
    strap = world.region_points("left_strap").mean(axis=0)
    mocap = model.body_mocapid[model.body("left_gripper").id]
    data.mocap_pos[mocap] = strap
    mujoco.mj_forward(model, data)
    assert world.on_gripper("left", True).kind == "grasped"
    assert not world.measure("lifted").passed
    for k in range(1, 501):
        data.mocap_pos[mocap] = strap + [0, 0, 0.3 * min(1.0, k / 300)]
        mujoco.mj_step(model, data)
        world.after_step()
    assert world.measure("lifted").passed


def test_rolled_tie_against_hand_values():
    from tracer_bt.robots.world.measures import MeasureInput, rolled

    world, _, _ = build("tie")
    rest = world.built.rest
    axis_centre = rest.mean(axis=0)
    flat = MeasureInput(rest, world.built, world.placement.scale)
    assert rolled(flat).value == pytest.approx(1.0)
    half = MeasureInput(axis_centre + 0.5 * (rest - axis_centre), world.built, 1.0)
    assert rolled(half).value == pytest.approx(0.5) and rolled(half).passed


def test_pants_leg_ends_to_the_waist_passes_legs_folded():
    world, _, _ = build("pants")
    world.settle(None, 0.2)
    before = world.measure("legs_folded")
    assert not before.passed and not world.measure("final_fold").passed
    waist = world.region_points("waist_band")
    moves = {}
    for arm in ("left", "right"):
        end = world.region_points(f"{arm}_leg_end").mean(axis=0)
        goal = waist[np.argmin(np.abs(waist[:, 1] - end[1]))] - [0.03, 0, 0]
        moves[arm] = (end, goal)
    carry(world, moves, speed=0.3)
    after = world.measure("legs_folded")
    assert after.value < 0.5 * before.value and after.passed, after
    # legs onto the waist is the pants' canonical fold: in half, leg ends at the waist corners
    final = world.measure("final_fold")
    assert final.passed and 0.35 < final.value < 0.65, final


def test_straps_to_centre_one_at_a_time_passes_for_a_tank_top():
    world, _, _ = build("cloth_sleeveless")
    world.settle(None, 0.2)
    before = world.measure("sleeves_at_center")
    assert before.threshold == 0.15 and 0.2 < before.value < 0.35 and not before.passed
    for arm, side in (("left", 1.0), ("right", -1.0)):
        centre = _centre(world, "body_center")
        carry(world, {arm: (_centre(world, f"{arm}_strap"), centre + [0.06, side * 0.01, 0])})
    after = world.measure("sleeves_at_center")
    assert after.passed, after


def test_final_fold_pair_to_a_region_is_the_distance_to_its_nearest_vertex():
    world, _, _ = build("cloth_sleeveless")
    built = world.built
    rest = built.rest.copy()
    m = MeasureInput(rest, built, 1.0)
    hem = built.regions["hem"]
    expected = np.max(
        [
            np.linalg.norm(rest[hem, :2] - rest[built.keypoints[k], :2], axis=1).min()
            for k in ("shoulder_left", "shoulder_right", "neck")
        ]
    )
    length = built.odef.extent[1]
    assert final_fold(m).detail["keypoint"] == pytest.approx(expected / length, rel=1e-6)
    # flat: the straps are a body length from the hem and the whole garment covers the table
    assert final_fold(m).detail["keypoint"] > 0.7 and not final_fold(m).passed
    moved = rest.copy()
    for k in ("shoulder_left", "shoulder_right"):  # straps on a hem vertex, the neck still up
        moved[built.keypoints[k]] = rest[hem[0]]
    neck_up = final_fold(MeasureInput(moved, built, 1.0)).detail["keypoint"]
    neck = np.linalg.norm(rest[hem, :2] - rest[built.keypoints["neck"], :2], axis=1).min()
    assert neck_up == pytest.approx(neck / length, rel=1e-6) and neck_up > 0.5  # the worst pair
    moved[built.keypoints["neck"]] = rest[hem[1]]
    assert final_fold(MeasureInput(moved, built, 1.0)).detail["keypoint"] == pytest.approx(0.0)


@pytest.mark.slow
def test_tank_top_straps_in_then_shoulders_to_hem_passes_final_fold():
    world, _, _ = build("cloth_sleeveless")
    world.settle(None, 0.2)
    before = world.measure("final_fold")
    assert not before.passed and before.value > 0.9
    top = _centre(world, "strap_center")
    for arm, side in (("left", 1.0), ("right", -1.0)):  # straps in, one arm at a time
        carry(world, {arm: (_centre(world, f"{arm}_strap"), top + [0.0, side * 0.035, 0])})
    straps_in = world.measure("final_fold")
    assert world.measure("sleeves_at_center").passed and not straps_in.passed, straps_in
    hem = world.region_points("hem")
    moves = {}
    for arm in ("left", "right"):
        strap = _centre(world, f"{arm}_strap")
        goal = hem[np.argmin(np.abs(hem[:, 1] - strap[1]))] + [0.02, 0, 0]
        moves[arm] = (strap, goal)
    carry(world, moves, speed=0.3)
    after = world.measure("final_fold")
    assert after.passed, after
    assert 0.35 < after.value < 0.62 and after.detail["keypoint"] < 0.15


@pytest.mark.parametrize(
    "name",
    [
        "towel",
        "cloth_hat",
        "long_T-shirt",
        "short_T-shirt",
        "cloth_sleeveless",
        "dress",
        "pants",
        "shorts",
    ],
)
def test_flat_garment_fails_final_fold_on_both_criteria(name):
    world, _, _ = build(name)
    m = MeasureInput(world.built.rest, world.built, world.placement.scale)
    got = final_fold(m)
    assert not got.passed
    assert got.value > got.detail["band_high"], got  # covers its whole flat area
    assert got.detail["keypoint"] > 0.5, got  # the pairs lie more than half a length apart
