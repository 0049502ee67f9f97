"""The provider's post-steps: the map kept on the camera mask, one region above half-way."""

import numpy as np
import pytest
from tracer_bt.perception.metrics import fragmentation, overflow
from tracer_bt.perception.postprocess import gate, one_region, postprocess


def test_gate_keeps_the_dilated_mask():
    heat = np.ones((7, 7), np.float32)
    mask = np.zeros((7, 7), np.uint8)
    mask[3, 3] = 1
    out = gate(heat, mask, dilate=1)
    assert out.sum() == 9 and out[2:5, 2:5].all()
    assert gate(heat, mask, dilate=0).sum() == 1
    with pytest.raises(ValueError, match=r"heat \(7, 7\) and mask \(3, 3\)"):
        gate(heat, np.ones((3, 3)))


def _two_blobs():
    heat = np.full((20, 20), 0.05, np.float32)
    heat[2:6, 2:6] = 0.9  # 16 px: the hotter region by mass
    heat[12:14, 12:14] = 1.0  # 4 px: the peak, but less mass
    return heat


def test_one_region_keeps_the_region_holding_most_heat():
    heat = _two_blobs()
    assert fragmentation(heat) == 2
    out = one_region(heat)
    assert fragmentation(out) == 1
    # lowered to 0.8 x the kept region's half-way, min + 0.4 (0.9 - min): under the new map's cut
    cap = 0.05 + 0.4 * (0.9 - 0.05)
    assert np.allclose(out[12:14, 12:14], cap)
    untouched = np.ones_like(heat, bool)
    untouched[12:14, 12:14] = False
    assert np.array_equal(out[untouched], heat[untouched])  # the rest of the map as it was


def test_one_region_leaves_a_single_region_and_flat_maps_alone():
    heat = np.zeros((10, 10), np.float32)
    heat[3:6, 3:6] = 1.0
    assert np.array_equal(one_region(heat), heat)
    flat = np.full((4, 4), 0.3, np.float32)
    assert np.array_equal(one_region(flat), flat)


def test_postprocess_removes_heat_off_the_mask():
    heat = _two_blobs()
    mask = np.zeros((20, 20), np.uint8)
    mask[1:8, 1:8] = 1
    assert overflow(heat, mask) > 0.2
    out = postprocess(heat, mask)
    assert overflow(out, mask) < 0.02  # not 0: the metric's resize to 224 blurs the mask's edge
    assert fragmentation(out) == 1
