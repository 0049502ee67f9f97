"""Fold measures on real simulated folds: neat scripted folds pass, crumples and flat cloth fail.

Neat folds are the world's scripted folds (``scripted.fold_step``: mocap grippers with the real
grasp equalities, laying each pick point on its goal's place point along the laying arc).
Crumples: scrunched (both arms gather the extremes to the centre, twice), dropped (lifted by
the centre 0.35 m and let go) and dragged (a corner pulled 0.3 m along the table).
"""

import numpy as np
import pytest
from tracer_bt.robots.world.measures import MeasureInput, compute, coverage
from tracer_bt.robots.world.scripted import carry, fold_step, step_moves
from tracer_bt.skills.crease import crease_grasps

from .conftest import build


def _centre(world, region):
    return world.region_points(region).mean(axis=0)


def scrunch(world):
    """Both arms gather the cloth's extremes to its centre, across and then along."""
    c = world.positions().mean(axis=0)
    for axis, gap in ((1, [0.02, 0.02, 0]), (0, [0.0, 0.03, 0])):
        p = world.positions()
        far, near = p[np.argmax(p[:, axis])], p[np.argmin(p[:, axis])]
        carry(world, {"left": (far, c + gap), "right": (near, c - np.array(gap))})


def drop(world):
    """Lift the cloth by its centre vertex 0.35 m and let go."""
    p = world.positions()
    k = int(np.argmin(np.linalg.norm(p - p.mean(axis=0), axis=1)))
    carry(world, {"left": (p[k], p[k])}, height=0.35, settle=1.0)


def drag(world):
    """Pull the farthest vertex 0.3 m back and 0.1 m aside, 3 cm above the table."""
    p = world.positions()
    i = int(np.argmax(p[:, 0]))
    carry(world, {"left": (p[i], p[i] - [0.3, 0.1, 0])}, height=0.03, speed=0.3)


def test_coverage_of_a_flat_square_matches_its_area():
    # 0.2 x 0.1 m rectangle as two triangles: 0.02 m^2 within the 4 mm raster's edge error
    pts = np.array([[0, 0, 0], [0.2, 0, 0], [0.2, 0.1, 0], [0, 0.1, 0]], float)
    area = coverage(pts, np.array([[0, 1, 2], [0, 2, 3]]))
    assert area == pytest.approx(0.02, rel=0.08)


def test_towel_laid_half_fold_passes_final_fold():
    world, _, _ = build("towel")
    world.settle(None, 0.2)
    assert not world.measure("final_fold").passed
    assert fold_step(world, "final_fold", lay=True) == {"left": "grasped", "right": "grasped"}
    after = world.measure("final_fold")
    assert after.passed, after
    assert after.detail["error"] < 0.07 and after.detail["iou"] > 0.85
    assert 0.4 < after.detail["coverage"] < 0.55  # a half fold covers about half
    assert world.fact("final_fold") == "yes"


def test_towel_dropped_over_its_fold_line_passes_the_band_check_not_the_goal():
    # lift, carry, lower straight: the hanging half drags the lower one 4 cm along and lays
    # an S; the former coverage band + keypoint check passed it
    world, _, _ = build("towel")
    world.settle(None, 0.2)
    fold_step(world, "final_fold", lay=False)
    after = world.measure("final_fold")
    assert after.detail["band_pass"] == 1.0
    assert not after.passed and after.detail["error"] > 0.12, after


@pytest.mark.parametrize("crumple", [scrunch, drop, drag])
def test_a_crumpled_towel_fails_final_fold(crumple):
    world, _, _ = build("towel")
    world.settle(None, 0.2)
    crumple(world)
    got = world.measure("final_fold")
    assert not got.passed and got.detail["error"] > 0.13, got


@pytest.mark.slow
@pytest.mark.parametrize("crumple", [scrunch, drop, drag])
def test_a_crumpled_hoodie_fails_every_measure(crumple):
    world, _, _ = build("cloth_hat")
    world.settle(None, 0.2)
    crumple(world)
    for name in world.measures():
        got = world.measure(name)
        assert not got.passed, got


def test_short_sleeves_laid_in_pass_sleeves_at_center():
    world, _, _ = build("short_T-shirt")
    world.settle(None, 0.2)
    assert not world.measure("sleeves_at_center").passed
    fold_step(world, "sleeves_at_center", lay=True)
    after = world.measure("sleeves_at_center")
    assert after.passed, after
    assert world.fact("sleeves_at_center") == "yes"


# The hoodie's scripted final fold alone lands at error 0.058 but silhouette IoU 0.798 (bound
# 0.8): its crease stands as a loop about 4 cm tall, so the folded half covers less of the table
# than the goal's sharp reflection (docs/skills.md, "The hoodie's final fold"). The tree draws
# that crease out after the fold (pull_crease, the hoodie's final-fold gate), and so does the
# test, with the skill's own crease grasps on the vertices: 0.057-0.058 / 0.81-0.83 for pulls of
# 1-3 cm, grasps 8-12 cm either side.
_PULLS_ITS_CREASE = {"cloth_hat": "final_fold"}


def _pull_crease(world, measure, spacing=0.10, pull=0.02):
    """The pull_crease skill's grasps (skills.crease) on the cloth's vertices, drawn out low."""
    moves = step_moves(world, measure)
    carried = np.mean([g[:2] - s[:2] for s, g in moves.values()], axis=0)
    now = world.positions()
    found = crease_grasps(
        now[:, None, :],
        np.ones((len(now), 1), bool),
        -carried,
        ("left", "right"),
        spacing=spacing,
        band=0.03,
    )
    assert not isinstance(found, str), found
    pulls = {
        a: (p, np.array([*(p[:2] + pull * found.outward), 0.0])) for a, p in found.grasps.items()
    }
    return carry(world, pulls, height=0.02, speed=0.1, settle=0.6)


@pytest.mark.slow
@pytest.mark.parametrize(
    "name", ["cloth_hat", "short_T-shirt", "long_T-shirt", "pants", "shorts", "dress"]
)
def test_neat_scripted_folds_pass_each_step(name):
    world, _, _ = build(name)
    world.settle(None, 0.2)
    assert not any(world.measure(m).passed for m in world.measures())
    for measure in world.measures():  # long pants: the leg fold is the final fold already
        fold_step(world, measure, lay=True)
        if _PULLS_ITS_CREASE.get(name) == measure:
            assert _pull_crease(world, measure) == {"left": "grasped", "right": "grasped"}
        got = world.measure(measure)
        assert got.passed, got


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
    assert compute("final_fold", m).detail["keypoint"] == pytest.approx(expected / length, rel=1e-6)
    # flat: the straps are a body length from the hem and the whole garment covers the table
    flat = compute("final_fold", m)
    assert flat.detail["keypoint"] > 0.7 and flat.detail["band_pass"] == 0.0 and not flat.passed
    moved = rest.copy()
    for k in ("shoulder_left", "shoulder_right"):  # straps on a hem vertex, the neck still up
        moved[built.keypoints[k]] = rest[hem[0]]
    neck_up = compute("final_fold", MeasureInput(moved, built, 1.0)).detail["keypoint"]
    neck = np.linalg.norm(rest[hem, :2] - rest[built.keypoints["neck"], :2], axis=1).min()
    assert neck_up == pytest.approx(neck / length, rel=1e-6) and neck_up > 0.5  # the worst pair
    moved[built.keypoints["neck"]] = rest[hem[1]]
    assert compute("final_fold", MeasureInput(moved, built, 1.0)).detail[
        "keypoint"
    ] == pytest.approx(0.0)
