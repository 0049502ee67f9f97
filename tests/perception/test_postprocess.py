"""The provider's post-steps: the map kept on the camera mask, its main regions above half-way."""

import numpy as np
import pytest
from tracer_bt.perception.metrics import fragmentation, overflow
from tracer_bt.perception.postprocess import gate, main_regions, postprocess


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
    out = main_regions(heat, count=1)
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
    assert np.array_equal(main_regions(heat, count=1), heat)
    flat = np.full((4, 4), 0.3, np.float32)
    assert np.array_equal(main_regions(flat), flat)


def test_two_regions_keep_a_pair_and_drop_a_fragment():
    # two corners of 16 px each (a towel's far corners: the GT has two regions) and a 4 px
    # fragment: the pair is kept for the two arms, the fragment (1/4 of the top mass) lowered
    heat = np.full((20, 20), 0.05, np.float32)
    heat[2:6, 2:6] = 0.9
    heat[2:6, 14:18] = 0.85
    heat[14:16, 8:10] = 1.0
    assert fragmentation(heat) == 3
    out = main_regions(heat)
    assert fragmentation(out) == 2
    assert np.array_equal(out[2:6, 2:6], heat[2:6, 2:6]) and np.array_equal(
        out[2:6, 14:18], heat[2:6, 14:18]
    )
    assert out[14:16, 8:10].max() < 0.05 + 0.5 * (0.9 - 0.05)
    # a second region under half the top one's heat is not a pair: one region, as count=1
    heat[2:6, 14:18] = 0.55
    heat[3:5, 15:17] = 0.0
    assert fragmentation(main_regions(heat)) == 1


def test_postprocess_removes_heat_off_the_mask():
    heat = _two_blobs()
    mask = np.zeros((20, 20), np.uint8)
    mask[1:8, 1:8] = 1
    assert overflow(heat, mask) > 0.2
    out = postprocess(heat, mask)
    assert overflow(out, mask) < 0.02  # not 0: the metric's resize to 224 blurs the mask's edge
    assert fragmentation(out) == 1
