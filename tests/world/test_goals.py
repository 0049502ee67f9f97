"""Fold goals built analytically: reflections across fold lines, layers, composed steps."""

import numpy as np
import pytest
from tracer_bt.robots.world.goals import (
    FOLD_STEPS,
    LAYER,
    FoldMove,
    FoldStep,
    build_goals,
    goal_configuration,
)
from tracer_bt.robots.world.measures import MeasureInput, compute, fold_goal

from .conftest import build

GARMENTS = ["towel", "cloth_hat", "long_T-shirt", "short_T-shirt", "cloth_sleeveless", "dress"]
GARMENTS += ["pants", "shorts"]


def test_a_move_reflects_the_pick_side_across_the_bisector():
    # a 0.2 x 0.1 strip of 6 points; pick (0.2, 0) onto place (0, 0): fold line u = 0.1
    uv = np.array([[0, 0], [0.1, 0], [0.2, 0], [0, 0.1], [0.1, 0.1], [0.2, 0.1]], float)
    regions = {"end": np.array([2, 5]), "start": np.array([0, 3])}
    steps = (FoldStep("final_fold", (FoldMove("end", "start", v="pick"),)),)
    (goal,) = build_goals(uv, regions, {}, steps)
    # p' = p - 2((p - o).n) n with o = (0.1, 0.05), n = (1, 0): (0.2, v) -> (0, v)
    assert goal.uvh[:, :2] == pytest.approx(
        np.array([[0, 0], [0.1, 0], [0.0, 0], [0, 0.1], [0.1, 0.1], [0.0, 0.1]])
    )
    assert list(goal.moved) == [2, 5]
    assert goal.uvh[:, 2] == pytest.approx([0, 0, LAYER, 0, 0, LAYER])


def test_two_picks_on_one_edge_share_one_fold_line():
    # picks (0.08, 0.3) and (-0.1, 0.3) onto (0.1, 0) and (-0.1, 0): displacements (0.02, -0.3)
    # and (0, -0.3); their mean less its part along the edge (u) is (0, -0.3), so both picks go
    # straight down and the fold line is v = 0.15 (each move's own bisector tilts 1.9 degrees)
    uv = np.array([[0.08, 0.3], [-0.1, 0.3], [0.1, 0.0], [-0.1, 0.0], [0.05, 0.25], [0, 0.1]])
    keypoints = {"top_left": 0, "top_right": 1, "low_left": 2, "low_right": 3}
    moves = (FoldMove("top_left", "low_left"), FoldMove("top_right", "low_right"))
    (goal,) = build_goals(uv, {}, keypoints, (FoldStep("final_fold", moves, edge=True),))
    places = np.array([place for _, place in goal.places])
    assert places == pytest.approx(np.array([[0.08, 0], [-0.1, 0]]))
    assert goal.uvh[[0, 1, 4], :2] == pytest.approx(np.array([[0.08, 0], [-0.1, 0], [0.05, 0.05]]))
    assert sorted(goal.moved) == [0, 1, 4]
    (tilted,) = build_goals(uv, {}, keypoints, (FoldStep("final_fold", moves),))
    assert tilted.uvh[4, 0] != pytest.approx(0.05, abs=0.005)  # the left move's line turns it


def test_a_tops_shoulders_fold_straight_onto_its_hem():
    # the short T-shirt's shoulder keypoints lie 1.6 cm off symmetric: the fold is still one
    # line parallel to the shoulders (the shoulders land at the hem's height, straight below)
    world, _, _ = build("short_T-shirt")
    b = world.built
    final = build_goals(b.flat_uv, b.regions, b.keypoints, FOLD_STEPS["short_T-shirt"])[-1]
    shoulders = [b.keypoints["shoulder_left"], b.keypoints["shoulder_right"]]
    hem_v = b.flat_uv[b.keypoints["hem_left"], 1]
    assert final.uvh[shoulders, 1] == pytest.approx([hem_v, hem_v], abs=1e-9)
    assert final.uvh[shoulders, 0] == pytest.approx(b.flat_uv[shoulders, 0], abs=1e-9)


def test_towel_goal_is_the_far_half_on_the_near_half_one_layer_up():
    world, _, _ = build("towel")
    b = world.built
    (goal,) = build_goals(b.flat_uv, b.regions, b.keypoints, FOLD_STEPS["towel"])
    far = b.flat_uv[:, 1] > b.flat_uv[:, 1].max() / 2 + 0.01
    assert set(np.flatnonzero(far)) <= set(goal.moved)
    half = b.flat_uv[:, 1].max() / 2
    assert goal.uvh[:, 1].max() <= half + 0.02  # everything on the near half
    assert goal.uvh[goal.moved, 2] == pytest.approx(LAYER)
    placed = goal_configuration(goal.uvh, b.flat_uv, b.rest)
    unmoved = np.setdiff1d(np.arange(len(b.rest)), goal.moved)
    assert placed[unmoved] == pytest.approx(b.rest[unmoved])  # the near half stays where it lay


def test_hoodie_steps_compose_hood_sleeves_then_shoulders_to_hem():
    world, _, _ = build("cloth_hat")
    b = world.built
    hood, cuffs, final = build_goals(b.flat_uv, b.regions, b.keypoints, FOLD_STEPS["cloth_hat"])
    assert [g.measure for g in (hood, cuffs, final)] == [
        "hood_folded",
        "cuffs_at_hem",
        "final_fold",
    ]
    tip = b.regions["hood_tip"]
    assert set(tip) <= set(hood.moved)
    assert hood.uvh[tip, 1].max() < b.flat_uv[b.regions["body"], 1].max()  # onto the body
    assert set(b.regions["left_cuff"]) <= set(cuffs.moved)
    assert not set(b.regions["body"]) & set(cuffs.moved)  # the body stays
    assert hood.uvh[tip, 2] == pytest.approx(LAYER)  # one layer on the body
    # the final fold flips the upper stack: the body's top (bottom layer) lands a layer above
    # the hood that lay on it
    top_body = np.setdiff1d(final.moved, np.concatenate([hood.moved, cuffs.moved]))
    gap = np.linalg.norm(hood.uvh[top_body, :2] - hood.uvh[tip[0], :2], axis=1)
    near_tip = top_body[np.argmin(gap)]  # the body vertex the folded hood tip lay on
    assert final.uvh[near_tip, 2] == pytest.approx(final.uvh[tip[0], 2] + LAYER)
    assert final.uvh[:, 2].max() <= 4 * LAYER  # hood, body and sleeve: never more layers


@pytest.mark.parametrize("name", GARMENTS)
def test_flat_garment_fails_and_its_goal_passes_every_fold_measure(name):
    world, _, _ = build(name)
    b = world.built
    for measure in b.odef.measures:
        flat = compute(measure, MeasureInput(b.rest, b, world.placement.scale))
        assert not flat.passed, flat
        at_goal = compute(measure, MeasureInput(fold_goal(b, measure).goal, b, 1.0))
        assert at_goal.passed and at_goal.value == pytest.approx(0.0, abs=1e-9), at_goal
        assert at_goal.detail["iou"] == pytest.approx(1.0)


def test_goal_turned_and_shifted_on_the_table_still_passes():
    world, _, _ = build("short_T-shirt")
    b = world.built
    goal = fold_goal(b, "final_fold").goal
    a = np.radians(70.0)
    r = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    moved = goal.copy()
    moved[:, :2] = (goal[:, :2] - goal[:, :2].mean(0)) @ r.T + [0.5, 0.1]
    got = compute("final_fold", MeasureInput(moved, b, 1.0))
    assert got.passed and got.value == pytest.approx(0.0, abs=1e-9)
