"""Rigid alignment, goal error and silhouette IoU against hand-computed values."""

import numpy as np
import pytest
from tracer_bt.robots.world.alignment import align, kabsch_2d, mesh_area, silhouette_iou

SQUARE = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float) * 0.1
TRIS = np.array([[0, 1, 2], [0, 2, 3]])


def _turn(points, deg, shift):
    a = np.radians(deg)
    r = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    out = points.copy()
    out[:, :2] = points[:, :2] @ r.T + shift
    return out


def test_kabsch_recovers_a_turn_and_a_shift():
    moved = _turn(SQUARE, 30.0, [0.2, -0.1])
    r, t = kabsch_2d(SQUARE[:, :2], moved[:, :2])
    a = np.radians(30.0)
    assert r == pytest.approx(np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]))
    assert SQUARE[:, :2] @ r.T + t == pytest.approx(moved[:, :2])
    assert np.linalg.det(r) == pytest.approx(1.0)  # never a reflection


def test_error_is_the_mean_distance_over_sqrt_area_after_the_fit():
    goal = SQUARE.copy()
    now = _turn(SQUARE, -75.0, [0.3, 0.4])
    now[:, 2] = [0.01, 0.01, 0.03, 0.03]  # heights are not fitted away: mean 0.02 m
    fit = align(now, goal, area=0.01)
    assert fit.error == pytest.approx(0.02 / 0.1)
    assert fit.region_error(np.array([0, 1])) == pytest.approx(0.01 / 0.1)
    # inliers are within 0.3 sqrt(A) = 0.03 m in 3D: the two raised 3 cm are not
    assert not fit.mirrored and fit.inliers == 0.5


def test_the_mirror_counts_when_it_fits_better():
    # an L of 4 points: its mirror image is no turn of it
    ell = np.array([[0, 0, 0], [0.2, 0, 0], [0, 0.1, 0], [0, 0.2, 0]])
    mirror = ell * [-1, 1, 1]
    assert align(mirror, ell, 0.04).error > 0.1  # no rigid motion maps it
    fit = align(mirror, ell, 0.04, mirror=mirror)
    assert fit.mirrored and fit.error == pytest.approx(0.0, abs=1e-12)


def test_outliers_are_refitted_away():
    # 20 points on a line and one far off: the refit on inliers puts the line back on its goal
    goal = np.column_stack([np.linspace(0, 0.19, 20), np.zeros(20), np.zeros(20)])
    goal = np.vstack([goal, [0.1, 0.05, 0]])
    now = goal.copy()
    now[-1] = [0.1, 0.5, 0]  # 0.45 m from its goal, beyond 0.3 sqrt(A) = 0.03 m
    fit = align(now, goal, area=0.01)
    assert fit.aligned[:20] == pytest.approx(goal[:20], abs=1e-9)
    assert fit.error == pytest.approx(0.45 / 21 / 0.1)
    assert fit.inliers == pytest.approx(20 / 21)


def test_area_and_silhouette_iou_of_squares():
    assert mesh_area(SQUARE[:, :2], TRIS) == pytest.approx(0.01)
    assert silhouette_iou(SQUARE, SQUARE, TRIS) == pytest.approx(1.0)
    half = SQUARE + [0.05, 0, 0]  # overlap 0.005, union 0.015: 1/3 (4 mm raster)
    assert silhouette_iou(SQUARE, half, TRIS) == pytest.approx(1 / 3, abs=0.05)
    apart = SQUARE + [0.5, 0, 0]
    assert silhouette_iou(SQUARE, apart, TRIS) == 0.0
