"""Heatmap clustering into regions and the choice of one pixel per arm."""

import numpy as np
import pytest
from tracer_bt.skills.grasp_points import (
    ChoiceProblem,
    find_regions,
    left_arm_image_side,
    pixels_per_arm,
    split_region,
)

from tracer_bt.geometry import Pose


def blob(shape, centre_uv, radius, value=1.0):
    h, w = shape
    vv, uu = np.mgrid[0:h, 0:w]
    m = (uu - centre_uv[0]) ** 2 + (vv - centre_uv[1]) ** 2 <= radius**2
    out = np.zeros(shape, np.float32)
    out[m] = value
    return out


def test_two_blobs_give_two_regions_with_their_centres():
    heat = blob((100, 200), (40, 50), 8) + blob((100, 200), (150, 30), 12) * 0.8
    regions = find_regions(heat, threshold=0.5)
    assert len(regions) == 2
    # sorted by mass: the larger blob (r=12, heat 0.8: 0.8*~450) before the r=8 one (~200)
    assert regions[0].pixel == (150, 30)
    assert regions[1].pixel == (40, 50)
    assert regions[1].area == pytest.approx(np.pi * 64, rel=0.1)


def test_small_specks_and_masked_pixels_are_dropped():
    heat = blob((60, 60), (30, 30), 10)
    heat[2, 2] = 1.0  # one-pixel speck
    assert len(find_regions(heat, min_area_px=20)) == 1
    mask = np.zeros((60, 60), bool)
    assert find_regions(heat, mask=mask) == []


def test_pixel_lies_inside_a_bent_region():
    heat = np.zeros((80, 80), np.float32)
    heat[10:70, 10:16] = 1.0  # an L: vertical bar ...
    heat[64:70, 10:70] = 1.0  # ... and horizontal bar; its centroid is outside
    (region,) = find_regions(heat)
    u, v = region.pixel
    assert heat[v, u] == 1.0
    cu, cv = region.centroid
    assert heat[int(round(cv)), int(round(cu))] == 0.0


def test_split_region_cuts_a_bar_into_its_halves():
    heat = np.zeros((40, 200), np.float32)
    heat[15:25, 20:180] = 1.0
    (region,) = find_regions(heat)
    halves = sorted(split_region(region, 2), key=lambda r: r.pixel[0])
    assert len(halves) == 2
    assert halves[0].pixel[0] == pytest.approx(60, abs=3)
    assert halves[1].pixel[0] == pytest.approx(140, abs=3)
    assert halves[0].area + halves[1].area == region.area


def test_both_arms_get_their_image_side():
    heat = blob((100, 200), (40, 50), 10) + blob((100, 200), (160, 50), 10)
    left_on_left = pixels_per_arm(heat, ("left", "right"), left_side="left")
    assert left_on_left.ok
    assert left_on_left.pixels == {"left": (40, 50), "right": (160, 50)}
    left_on_right = pixels_per_arm(heat, ("left", "right"), left_side="right")
    assert left_on_right.pixels == {"left": (160, 50), "right": (40, 50)}


def test_one_region_for_two_arms_is_split():
    heat = np.zeros((60, 200), np.float32)
    heat[20:40, 20:180] = 1.0
    choice = pixels_per_arm(heat, ("left", "right"))
    assert choice.ok
    assert choice.pixels["left"][0] < 100 < choice.pixels["right"][0]


def test_failures_carry_reasons():
    empty = np.zeros((50, 50), np.float32)
    empty[5, 5] = 0.3
    choice = pixels_per_arm(empty, ("left",))
    assert not choice.ok and "no region found" in choice.reason and "0.30" in choice.reason
    assert choice.problem is ChoiceProblem.NO_REGION
    tiny = blob((50, 50), (25, 25), 3)  # ~29 px: kept, but too small to split for two arms
    choice = pixels_per_arm(tiny, ("left", "right"))
    assert "too small to split" in choice.reason and choice.problem is ChoiceProblem.TOO_SMALL
    close = blob((50, 100), (40, 25), 5) + blob((50, 100), (55, 25), 5)
    choice = pixels_per_arm(close, ("left", "right"), min_separation_px=30)
    assert "apart" in choice.reason and choice.pixels == {}
    assert choice.problem is ChoiceProblem.TOO_CLOSE
    assert pixels_per_arm(close, ("left",)).problem is ChoiceProblem.NONE


def test_bad_arguments_name_the_value():
    with pytest.raises(ValueError, match="'middle'"):
        pixels_per_arm(np.zeros((5, 5)), ("middle",))


def test_left_arm_image_side_follows_the_camera_pose():
    # optical x along world -y: image right is the robot's right -> left arm on image left
    r = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    t = np.eye(4)
    t[:3, :3] = r
    assert left_arm_image_side(Pose.from_matrix(t)) == "left"
    t[:3, :3] = r @ np.diag([-1.0, -1.0, 1.0])  # camera turned half a turn about its axis
    assert left_arm_image_side(Pose.from_matrix(t)) == "right"
