"""The metrics against values worked out by hand on maps with two hot pixels."""

import math

import numpy as np
import pytest
from tracer_bt.perception import fragmentation, kld, metrics, nss, overflow, sim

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
    assert set(metrics(pred, pred, mask)) == {"kld", "sim", "nss", "fragmentation", "overflow"}
