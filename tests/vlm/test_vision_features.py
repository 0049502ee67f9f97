"""The vision backend's height map from depth, against a synthetic frame worked out by hand."""

import numpy as np
import pytest
from tracer_bt.perception.vlm.vision_features import CELL, features, subsample

from tracer_bt.geometry import Pose, matrix_to_quat
from tracer_bt.protocols import CameraFrame, CameraIntrinsics

# A camera 1 m above the table looking straight down: optical x = world -y, y = world -x.
R = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
POSE = Pose(np.array([0.5, 0.0, 1.0]), matrix_to_quat(R))
K = CameraIntrinsics(200.0, 200.0, 159.5, 119.5, 320, 240)  # 1 px = 5 mm on the table


def frame_with(slabs):
    """Depth of the table (z = 0) with boxes (x0, x1, y0, y1, height) [m] standing on it."""
    v, u = np.mgrid[0:240, 0:320]
    x = 0.5 - (v - K.cy) / K.fy * 1.0  # world x, y of each pixel's ray at the table
    y = 0.0 - (u - K.cx) / K.fx * 1.0
    depth = np.ones((240, 320), np.float32)
    for x0, x1, y0, y1, h in slabs:
        # a pixel sees the box top where its ray at height h lands inside the box
        xs, ys = 0.5 + (x - 0.5) * (1 - h), (y - 0.0) * (1 - h)
        inside = (xs >= x0) & (xs <= x1) & (ys >= y0) & (ys <= y1)
        depth[inside] = 1.0 - h
    return CameraFrame(np.zeros((240, 320, 3), np.uint8), depth, K, POSE)


def test_subsample_keeps_the_geometry():
    small = subsample(frame_with([]))
    assert small.depth.shape == (120, 160)
    assert small.intrinsics.fx == pytest.approx(100.0) and small.intrinsics.cx == pytest.approx(
        79.75
    )


def test_a_slab_gives_its_area_extent_and_height():
    f = features(frame_with([(0.4, 0.7, -0.1, 0.1, 0.01)]))  # 30 x 20 cm, 1 cm high
    area = f.grid[0].sum() * CELL * CELL
    assert area == pytest.approx(0.06, rel=0.15)
    assert f.scalars[0] == pytest.approx(area * 10)
    assert f.scalars[1] / 2 == pytest.approx(0.3, abs=0.03)  # x extent [m]
    assert f.scalars[2] / 2 == pytest.approx(0.2, abs=0.03)  # y extent [m]
    tops = f.grid[1][f.grid[0] > 0]
    assert np.median(tops) == pytest.approx(0.1, abs=0.02)  # 1 cm / 0.1 m scale
    assert f.scalars[9] < 0.05  # one layer


def test_a_second_layer_and_a_lifted_part_show():
    f = features(frame_with([(0.4, 0.7, -0.1, 0.1, 0.01), (0.4, 0.55, -0.1, 0.1, 0.02)]))
    assert f.scalars[9] == pytest.approx(0.5, abs=0.12)  # half the footprint doubled
    high = features(frame_with([(0.45, 0.55, -0.05, 0.05, 0.2)]))
    assert high.scalars[8] > 0.9  # points above 15 cm


def test_no_depth_is_refused():
    import dataclasses

    with pytest.raises(ValueError, match="needs a depth image"):
        features(dataclasses.replace(frame_with([]), depth=None))
