"""The laying place: the arc's points and the rigid edge of two arms, against hand values."""

import numpy as np
import pytest
from tracer_bt.robots.world.laying import lay_path
from tracer_bt.skills.motions import beyond, edge_places, laying_points


def test_lay_path_is_a_half_ellipse_over_the_fold_line():
    start, goal = np.array([0.5, 0.0, 0.0]), np.array([0.3, 0.0, 0.0])
    path = lay_path(start, goal, points=4)
    assert path[0] == pytest.approx(start) and path[-1] == pytest.approx(goal)
    # top at the middle (over the fold line), 0.3 x the 0.2 m reach by default
    assert path[2] == pytest.approx([0.4, 0.0, 0.06])
    # at 45 deg: 14.6 % of the way forward, sin 45 of the height: it rises while moving forward
    assert path[1] == pytest.approx(
        [0.5 - 0.2 * (0.5 - 0.5 * np.cos(np.pi / 4)), 0, 0.06 * 0.7071], abs=1e-4
    )
    assert np.all(np.diff(path[:, 0]) < 0)  # always forward, never back


def test_laying_points_lift_carry_lower():
    lift, carry, lower = laying_points(np.zeros(3), np.array([0.2, 0.0, 0.02]), top=0.08)
    assert lift == pytest.approx([0.05, 0.0, 0.005 + 0.08 * np.sin(np.pi / 3)])
    assert carry == pytest.approx([0.15, 0.0, 0.015 + 0.08 * np.sin(np.pi / 3)])
    assert lower == pytest.approx([0.2, 0.0, 0.02])


def test_two_arms_on_one_edge_move_it_rigidly_across_itself():
    # shoulders 0.228 m apart folded onto a hem whose visible halves pull them 8 and 1.6 cm in
    picks = {"left": np.array([0.5, 0.077, 0.03]), "right": np.array([0.5, -0.151, 0.02])}
    places = {"left": np.array([0.28, -0.003, 0.006]), "right": np.array([0.28, -0.167, 0.006])}
    out = edge_places(picks, places)
    # mean displacement (-0.22, -0.048); the edge lies along y, so its -0.048 m along the edge
    # goes: both move 0.22 m straight across the edge
    assert out["left"][:2] == pytest.approx([0.28, 0.077])
    assert out["right"][:2] == pytest.approx([0.28, -0.151])
    assert out["left"][2] == 0.006  # heights stay the chosen ones


def test_a_slanted_edge_moves_along_its_normal():
    # edge from (0.5, -0.1) to (0.6, 0.1): direction (1, 2)/sqrt(5); mean shift (-0.2, 0)
    picks = {"left": np.array([0.6, 0.1, 0.0]), "right": np.array([0.5, -0.1, 0.0])}
    places = {"left": np.array([0.4, 0.1, 0.0]), "right": np.array([0.3, -0.1, 0.0])}
    out = edge_places(picks, places)
    # along part: (-0.2 * 1/sqrt5) * (1, 2)/sqrt5 = (-0.04, -0.08); the rest (-0.16, 0.08)
    assert out["left"][:2] == pytest.approx([0.44, 0.18])
    assert out["right"][:2] == pytest.approx([0.34, -0.02])
    assert np.linalg.norm(out["left"][:2] - out["right"][:2]) == pytest.approx(np.sqrt(0.05))


def test_arms_moving_different_ways_keep_their_points():
    # two cuffs folded in from both sides: displacements opposite
    picks = {"left": np.array([0.34, 0.28, 0.0]), "right": np.array([0.32, -0.36, 0.0])}
    places = {"left": np.array([0.28, 0.04, 0.0]), "right": np.array([0.28, -0.11, 0.0])}
    out = edge_places(picks, places)
    assert all(out[a] == pytest.approx(places[a]) for a in places)
    one = {"left": picks["left"]}
    assert edge_places(one, {"left": places["left"]})["left"] == pytest.approx(places["left"])


def test_a_redo_across_the_edge_moves_both_arms_straight_across():
    # a nearly met fold's re-do: the left shoulder goes 3 cm straight across the edge, the
    # visible strip of the hem sends the right one 10 cm along it for 1 cm across (cosine 0.1)
    picks = {"left": np.array([0.35, 0.10, 0.03]), "right": np.array([0.35, -0.10, 0.03])}
    places = {"left": np.array([0.32, 0.10, 0.006]), "right": np.array([0.34, -0.20, 0.006])}
    out = edge_places(picks, places)
    # mean displacement (-0.02, -0.05); the edge lies along y: both move 2 cm across it
    assert out["left"] == pytest.approx([0.33, 0.10, 0.006])
    assert out["right"] == pytest.approx([0.33, -0.10, 0.006])


def test_beyond_extends_the_carry_in_the_table_plane():
    # carry (0.5, 0.1) -> (0.2, 0.5): 0.5 m along (-0.6, 0.8); 5 cm further, height kept
    out = beyond(np.array([0.5, 0.1, 0.03]), np.array([0.2, 0.5, 0.006]), 0.05)
    assert out == pytest.approx([0.2 - 0.03, 0.5 + 0.04, 0.006])
    same = np.array([0.2, 0.5, 0.0])
    assert beyond(same, same, 0.05) == pytest.approx(same)
