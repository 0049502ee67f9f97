"""The metrics against values worked out by hand on maps with two hot pixels."""

import math

import numpy as np
import pytest
from tracer_bt.perception import (
    fragmentation,
    kld,
    metrics,
    nss,
    overflow,
    sim,
    zone_fragmentation,
)

N = 224 * 224


def _two_pixels(a: float, b: float) -> np.ndarray:
    m = np.zeros((224, 224), np.float32)
    m[10, 10], m[10, 11] = a, b
    return m


def test_kld_sim_nss_by_hand():
    pred, gt = _two_pixels(1.0, 0.5), _two_pixels(1.0, 1.0)
    # p sums to 1.5 -> (2/3, 1/3); g -> (1/2, 1/2)
    assert kld(pred, gt) == pytest.approx(0.5 * math.log(0.75) + 0.5 * math.log(1.5), abs=1e-6)
    assert sim(pred, gt) == pytest.approx(0.5 + 1 / 3, abs=1e-6)
    mean = 1.5 / N
    std = math.sqrt(1.25 / N - mean**2)
    assert nss(pred, gt) == pytest.approx(((1 - mean) + (0.5 - mean)) / std / 2, rel=1e-4)


def test_perfect_prediction_and_scale_invariance():
    gt = _two_pixels(1.0, 0.25)
    assert kld(gt * 7.0 + 3.0, gt) == pytest.approx(0.0, abs=1e-6)  # min-max removes the affine
    assert sim(gt, gt) == pytest.approx(1.0, abs=1e-6)


def test_uint8_gt_is_grey_over_255():
    gt = _two_pixels(1.0, 0.2)
    grey = np.round(gt * 255).astype(np.uint8)  # 255, 51: exact
    pred = _two_pixels(0.3, 1.0)
    assert kld(pred, grey) == pytest.approx(kld(pred, gt), abs=1e-6)


def test_nss_binarises_gt_above_a_tenth():
    gt = _two_pixels(1.0, 0.05)  # the second pixel is under 0.1 after min-max: not support
    pred = _two_pixels(1.0, 0.0)
    mean, std = 1.0 / N, math.sqrt(1.0 / N - (1.0 / N) ** 2)
    assert nss(pred, gt) == pytest.approx((1 - mean) / std, rel=1e-4)


def test_resized_to_224():
    small = np.zeros((8, 8), np.float32)
    small[2:6, 2:6] = 1.0
    assert sim(small, small) == pytest.approx(1.0, abs=1e-6)
    with pytest.raises(ValueError, match=r"\(H, W\)"):
        kld(np.zeros((4, 4, 3)), small)


def test_overflow_and_fragmentation():
    pred = np.zeros((224, 224), np.float32)
    pred[20:30, 20:30] = 1.0  # inside the mask
    pred[100:110, 100:110] = 1.0  # outside
    mask = np.zeros((224, 224), bool)
    mask[0:60, 0:60] = True
    assert overflow(pred, mask) == pytest.approx(0.5, abs=1e-6)
    assert fragmentation(pred) == 2
    pred[25:105, 25:105] = 1.0  # joins them
    assert fragmentation(pred) == 1
    assert set(metrics(pred, pred, mask)) == {
        "kld", "sim", "nss", "fragmentation", "zone_fragmentation", "overflow"
    }  # fmt: skip


def _boxes(*boxes) -> np.ndarray:
    m = np.zeros((224, 224), np.float32)
    for y0, y1, x0, x1 in boxes:
        m[y0:y1, x0:x1] = 1.0
    return m


def test_zone_fragmentation_counts_regions_per_gt_zone():
    blob = _boxes((20, 60, 20, 60))
    assert zone_fragmentation(blob, blob) == 1.0  # one blob on one zone
    split = _boxes((20, 60, 20, 36), (20, 60, 44, 60))
    assert fragmentation(split) == 2
    assert zone_fragmentation(split, blob) == 2.0  # one zone, two responses
    pair = _boxes((20, 60, 20, 60), (20, 60, 150, 190))  # two shoulders
    inner = _boxes((25, 55, 25, 55), (25, 55, 155, 185))
    assert fragmentation(inner) == 2 and fragmentation(pair) == 2
    assert zone_fragmentation(inner, pair) == 1.0  # a pair against a pair: no fragment
    assert zone_fragmentation(pair, pair) == 1.0  # the GT itself
    # a stray region near the left zone joins it: 3 regions over 2 zones
    stray = _boxes((25, 55, 25, 55), (25, 55, 155, 185), (100, 110, 30, 40))
    assert zone_fragmentation(stray, pair) == pytest.approx(1.5)
    # one response covering only one of the pair: a miss (KLD's), not a fragment
    assert zone_fragmentation(_boxes((25, 55, 25, 55)), pair) == 1.0


def test_zone_fragmentation_ties_edges():
    pair = _boxes((20, 60, 20, 60), (20, 60, 150, 190))
    # one region bridging both zones, most of it on the right: it is the right zone's, and a
    # small region inside the left zone is the left's -> 2 regions, 2 zones
    bridge = _boxes((30, 40, 55, 190), (45, 55, 25, 35))
    assert fragmentation(bridge) == 2
    assert zone_fragmentation(bridge, pair) == 1.0
    # a constant prediction has no region; a GT without a zone counts the map as one
    assert zone_fragmentation(np.zeros((224, 224)), pair) == 0.0
    split = _boxes((20, 60, 20, 36), (20, 60, 44, 60))
    assert zone_fragmentation(split, np.zeros((224, 224))) == 2.0
