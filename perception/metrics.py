"""Affordance-grounding metrics as the field computes them (OOAL's evaluation, reused by OS-AGDO
and TRACER), plus the two failure modes TRACER targets: overflow and fragmentation.

All take (H, W) arrays. The prediction is resized to 224 x 224 and min-max normalised (eps
1e-10); the GT is divided by 255 when it is stored as 0-255 grey, else taken as [0, 1], and
resized to 224 x 224. Numbers are then comparable with the published tables.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "EVAL_SIZE",
    "fragmentation",
    "kld",
    "metrics",
    "nss",
    "overflow",
    "prepare",
    "sim",
]

EVAL_SIZE = 224
_EPS_NORM = 1e-10
_EPS = 1e-12


def _resize(a: np.ndarray, size: int) -> np.ndarray:
    import cv2

    a = np.asarray(a, dtype=np.float32)
    if a.ndim != 2:
        raise ValueError(f"expected an (H, W) map, got shape {a.shape}")
    if a.shape == (size, size):
        return a
    return cv2.resize(a, (size, size), interpolation=cv2.INTER_LINEAR)


def prepare(pred: np.ndarray, gt: np.ndarray, size: int = EVAL_SIZE) -> tuple[np.ndarray, ...]:
    """(prediction, GT) as the metrics see them: both at ``size``, p min-max, g in [0, 1]."""
    p = _resize(pred, size).astype(np.float64)
    p = (p - p.min()) / (p.max() - p.min() + _EPS_NORM)
    g = np.asarray(gt)
    if g.dtype == np.uint8 or g.max() > 1.0:  # stored as 0-255 grey
        g = g.astype(np.float64) / 255.0
    g = _resize(g, size).astype(np.float64)
    return p, g


def _sum_normalised(a: np.ndarray) -> np.ndarray:
    return a / (a.sum() + _EPS)


def kld(pred: np.ndarray, gt: np.ndarray) -> float:
    """KL(GT || prediction) of the sum-normalised maps; lower is better."""
    p, g = prepare(pred, gt)
    p, g = _sum_normalised(p), _sum_normalised(g)
    return float(np.sum(g * np.log(g / (p + _EPS) + _EPS)))


def sim(pred: np.ndarray, gt: np.ndarray) -> float:
    """Histogram intersection of the sum-normalised maps, in [0, 1]; higher is better."""
    p, g = prepare(pred, gt)
    return float(np.minimum(_sum_normalised(p), _sum_normalised(g)).sum())


def nss(pred: np.ndarray, gt: np.ndarray) -> float:
    """Mean standardised prediction on the GT's support (GT min-max, then > 0.1); higher better."""
    p, g = prepare(pred, gt)
    p = (p - p.mean()) / (p.std() + _EPS)
    g = (g - g.min()) / (g.max() - g.min() + _EPS_NORM)
    g_bin = (g > 0.1).astype(np.float64)
    return float(np.sum(p * g_bin) / np.sum(g_bin + _EPS))


def overflow(pred: np.ndarray, object_mask: np.ndarray) -> float:
    """Fraction of the (min-max normalised) heat mass outside ``object_mask``; 0 is best."""
    p, _ = prepare(pred, np.zeros((2, 2)))
    m = _resize(np.asarray(object_mask, dtype=np.float32), EVAL_SIZE) >= 0.5
    total = p.sum()
    return float(p[~m].sum() / total) if total > 0 else 0.0


def fragmentation(pred: np.ndarray, threshold: float = 0.5) -> int:
    """Connected regions (8-connected) of the min-max normalised prediction above ``threshold``."""
    import cv2

    p, _ = prepare(pred, np.zeros((2, 2)))
    n, _ = cv2.connectedComponents((p > threshold).astype(np.uint8), connectivity=8)
    return int(n - 1)


def metrics(pred: np.ndarray, gt: np.ndarray, object_mask: np.ndarray | None = None) -> dict:
    """All five for one image: kld, sim, nss, fragmentation and (with a mask) overflow."""
    out = {
        "kld": kld(pred, gt),
        "sim": sim(pred, gt),
        "nss": nss(pred, gt),
        "fragmentation": float(fragmentation(pred)),
    }
    if object_mask is not None:
        out["overflow"] = overflow(pred, object_mask)
    return out
