"""Scripted folds (mocap grippers, real grasp equalities) move the measures the right way."""

import numpy as np
import pytest

from robots.world.measures import coverage
from robots.world.scripted import carry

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
