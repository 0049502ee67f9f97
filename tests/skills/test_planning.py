"""Pixels -> world points against hand-computed pinhole values, and the pick/place pairing.

The test camera (tests/skills/conftest.py) sits at (0.5, 0, 1.0) m looking straight down, f = 100
px, principal point (80, 60), depth 1.0 m everywhere: pixel (u, v) sees the table point
x = 0.5 - (v - 60) / 100, y = -(u - 80) / 100, z = 0.
"""

import numpy as np
import pytest
from tracer_bt.skills.planning import plan_pick_place
from tracer_bt.skills.targets import depth_at, pixel_to_world, tcp_pose_above

from tracer_bt.errors import PerceptionError


def test_depth_at_takes_the_median_of_valid_pixels():
    depth = np.zeros((10, 10), np.float32)
    depth[4:7, 4:7] = [[1.0, 1.1, 0.0], [1.2, 5.0, 1.0], [np.nan, 1.0, 1.3]]
    assert depth_at(depth, (5, 5), window_px=1) == pytest.approx(1.1)
    with pytest.raises(PerceptionError, match="no valid depth"):
        depth_at(depth, (1, 1), window_px=1)
    with pytest.raises(PerceptionError, match="outside"):
        depth_at(depth, (10, 2))


def test_pixel_to_world_matches_the_pinhole_model(down_frame, blobs):
    frame = down_frame()
    np.testing.assert_allclose(pixel_to_world(frame, (80, 60)), [0.5, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(pixel_to_world(frame, (130, 60)), [0.5, -0.5, 0.0], atol=1e-12)
    np.testing.assert_allclose(pixel_to_world(frame, (80, 20)), [0.9, 0.0, 0.0], atol=1e-12)


def test_tcp_pose_above_points_down_at_the_height():
    pose = tcp_pose_above(np.array([0.4, 0.1, 0.01]), 0.05)
    np.testing.assert_allclose(pose.position, [0.4, 0.1, 0.06])
    np.testing.assert_allclose(pose.rotation[:, 2], [0, 0, -1], atol=1e-12)
    assert tcp_pose_above(np.array([0.4, 0.1, 0.0]), -0.02, min_z_m=0.004).position[2] == 0.004


def test_two_arm_plan_maps_each_side_to_its_arm(down_frame, blobs):
    frame = down_frame()
    pick = blobs([(40, 60), (120, 60)])
    place = blobs([(40, 100), (120, 100)])
    plan = plan_pick_place(frame, pick, place, "both")
    assert plan.ok, plan.reason
    assert plan.pick_px == {"left": (40, 60), "right": (120, 60)}
    np.testing.assert_allclose(plan.pick_world["left"], [0.5, 0.4, 0.0], atol=1e-9)
    np.testing.assert_allclose(plan.place_world["left"], [0.1, 0.4, 0.0], atol=1e-9)
    np.testing.assert_allclose(plan.place_world["right"], [0.1, -0.4, 0.0], atol=1e-9)
    assert plan.carry_distance_m == pytest.approx(0.4)


def test_pairing_takes_the_shorter_total_path(down_frame, blobs):
    frame = down_frame()
    pick = blobs([(40, 20), (120, 100)])
    place = blobs([(50, 100), (110, 20)])
    plan = plan_pick_place(frame, pick, place, "both")
    assert plan.pick_px["left"] == (40, 20)
    assert plan.place_px["left"] == (110, 20)  # straight across, not diagonally past the other arm
    assert plan.place_px["right"] == (50, 100)


def test_auto_arm_is_the_one_on_the_pick_side(down_frame, blobs):
    frame = down_frame()
    plan = plan_pick_place(frame, blobs([(130, 60)]), blobs([(90, 60)]), "auto")
    assert plan.arms == ("right",)
    np.testing.assert_allclose(plan.pick_world["right"], [0.5, -0.5, 0.0], atol=1e-9)


def test_plan_failures_name_the_stage(down_frame, blobs):
    frame = down_frame()
    pick = blobs([(40, 60), (120, 60)])
    plan = plan_pick_place(frame, pick, np.zeros((120, 160), np.float32), "both")
    assert not plan.ok and plan.reason.startswith("place: no region found")
    plan = plan_pick_place(frame, np.zeros((120, 160), np.float32), pick, "left")
    assert plan.reason.startswith("pick: no region found")
    with pytest.raises(ValueError, match="'middle'"):
        plan_pick_place(frame, pick, pick, "middle")


def test_two_picks_that_came_together_become_one_arms(down_frame, blobs):
    frame = down_frame()
    pick = blobs([(120, 60), (134, 60)], radius=5)  # 14 px apart (< 30): one grasp now
    plan = plan_pick_place(frame, pick, blobs([(120, 100), (60, 100)]), "both")
    assert plan.ok and plan.arms == ("right",)  # both at y < 0: the right arm's side
    assert plan.note.startswith("one arm: the two arms' pixels are 14 px apart")


def band(u0, u1, v0, v1, shape=(120, 160)):
    out = np.zeros(shape, np.float32)
    out[v0 : v1 + 1, u0 : u1 + 1] = 1.0
    return out


def test_two_cuffs_go_to_their_own_rows_of_a_centre_band(down_frame, blobs):
    # cuffs either side at rows 40 and 70; one vertical band u 76..84 between them: no split
    # top / bottom (a diagonal drag), each cuff to the band's pixel nearest it
    frame = down_frame()
    plan = plan_pick_place(frame, blobs([(40, 40), (120, 70)]), band(76, 84, 20, 110), "both")
    assert plan.ok, plan.reason
    assert plan.place_px == {"left": (76, 40), "right": (84, 70)}
    # 0.01 m a pixel: u 76 -> y 0.4 - 0.36, v 40 -> x 0.5 + 0.2
    np.testing.assert_allclose(plan.place_world["left"], [0.7, 0.04, 0.0], atol=1e-9)
    np.testing.assert_allclose(plan.place_world["right"], [0.4, -0.04, 0.0], atol=1e-9)


def test_a_band_along_the_picks_still_splits_into_its_halves(down_frame, blobs):
    # a hem u 20..140 below two cuffs: each arm gets its half's middle (u 50 and 110)
    frame = down_frame()
    plan = plan_pick_place(frame, blobs([(40, 40), (120, 40)]), band(20, 140, 96, 104), "both")
    assert plan.ok, plan.reason
    left, right = plan.place_px["left"], plan.place_px["right"]
    assert 48 <= left[0] <= 52 and 108 <= right[0] <= 112
    assert left[1] == right[1] == 100


def test_across_places_move_each_pick_straight_onto_the_place_line():
    from tracer_bt.skills.planning import across_places

    picks = {"left": np.array([0.60, 0.05, 0.02]), "right": np.array([0.63, -0.05, 0.03])}
    places = {"left": np.array([0.30, 0.08, 0.006]), "right": np.array([0.30, -0.08, 0.006])}
    out = across_places(picks, places)  # the hem line x = 0.30: each keeps its own y
    np.testing.assert_allclose(out["left"], [0.30, 0.05, 0.006])
    np.testing.assert_allclose(out["right"], [0.30, -0.05, 0.006])
    one = {"left": picks["left"]}
    assert across_places(one, {"left": places["left"]})["left"] is places["left"]


def test_outer_picks_take_each_regions_outer_end(down_frame, blobs):
    # two straps 40 px apart, radius 10: at the middles the arms pass 0.40 m apart in this
    # camera; at the outer ends (the 0.9 quantile of each disc outwards, 7 px) 0.54 m
    frame = down_frame()
    pick, place = blobs([(60, 60), (100, 60)], radius=10), blobs([(60, 100), (100, 100)])
    centre = plan_pick_place(frame, pick, place, "both")
    outer = plan_pick_place(frame, pick, place, "both", pick_at="outer")
    assert set(centre.pick_px.values()) == {(60, 60), (100, 60)}
    assert set(outer.pick_px.values()) == {(53, 60), (107, 60)}
    gap = np.linalg.norm(outer.pick_world["left"] - outer.pick_world["right"])
    assert gap == pytest.approx(0.54)
    assert outer.place_px == centre.place_px  # the places stay the regions' own
    # one region for two arms (a hem): each its own half's outer end, not the far one
    halves = plan_pick_place(frame, band(40, 120, 55, 65), place, "both", pick_at="outer")
    us = sorted(u for u, _ in halves.pick_px.values())
    assert 44 <= us[0] <= 46 and 114 <= us[1] <= 116
    with pytest.raises(ValueError, match="pick_at must be 'centre' or 'outer', got 'edge'"):
        plan_pick_place(frame, pick, place, "both", pick_at="edge")
