"""The provider's post-steps: the map kept on the camera mask, its main regions above half-way."""

import numpy as np
import pytest
from tracer_bt.perception.metrics import fragmentation, overflow
from tracer_bt.perception.postprocess import gate, main_regions, postprocess, region_counts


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


def _two_corners(second_peak: float) -> np.ndarray:
    """A 64 x 64 map: a 6 x 6 corner at 1.0, a second at ``second_peak``, background 0.05."""
    heat = np.full((64, 64), 0.05, np.float32)
    heat[4:10, 4:10] = 1.0
    heat[4:10, 54:60] = second_peak
    heat[6:8, 56:58] = second_peak + 0.02  # its own peak, inside it
    return heat


def test_a_faint_second_member_of_a_pair_is_lifted_to_the_cut():
    heat = _two_corners(0.35)  # one region at the half-way level (0.525)
    assert fragmentation(heat) == 1
    out = main_regions(heat, expected=2)
    assert fragmentation(out) == 2
    # affine from the minimum: its peak to the map's, the rest of it in proportion
    assert out[7, 57] == pytest.approx(1.0, abs=1e-6)
    assert out[4, 54] == pytest.approx(0.05 + 0.30 * 0.95 / 0.32, abs=1e-5)
    assert np.array_equal(out[:, :40], heat[:, :40])  # the first corner and the rest untouched


def test_the_lift_needs_a_pair_and_a_second_region_above_a_quarter():
    heat = _two_corners(0.35)
    assert np.array_equal(main_regions(heat), heat)  # unknown count: as before
    assert np.array_equal(main_regions(heat, expected=1), heat)
    faint = _two_corners(0.2)  # below 0.05 + 0.25 x 0.95 = 0.2875: noise, not a corner
    assert np.array_equal(main_regions(faint, expected=2), faint)


def test_region_counts_take_the_median_per_object_and_affordance():
    pair, one = _two_corners(1.0), _two_corners(0.05)
    counts = region_counts(["towel"] * 3 + ["tie"], ["pick"] * 3 + ["pick"], [pair, pair, one, one])
    assert counts == {"tie/pick": 1, "towel/pick": 2}


def test_a_known_pair_keeps_its_second_member_whatever_its_share():
    heat = _two_corners(0.6)  # both above the cut (0.525); the second holds less than half
    heat[4:10, 54:57] = 0.05  # (a narrower corner: 6 x 3 px against 6 x 6)
    assert fragmentation(main_regions(heat)) == 1  # the share rule lowers it
    out = main_regions(heat, expected=2)
    assert fragmentation(out) == 2 and np.array_equal(out, heat)
