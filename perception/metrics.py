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
    "zone_fragmentation",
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


def zone_fragmentation(pred: np.ndarray, gt: np.ndarray, threshold: float = 0.5) -> float:
    """Regions of the prediction per functional zone of the GT: the fragmentation the paper means
    (one zone split into several responses), where ``fragmentation`` counts a paired
    affordance's two correct zones (two shoulders, two corners) as two.

    The GT's zones are its 8-connected regions above ``threshold`` (min-max normalised, the cut
    of ``fragmentation``); each region of the prediction above it goes to its nearest zone
    (least pixel distance, overlap 0; ties to the larger overlap), and the figure is the number
    of prediction regions over the number of zones that received one: 1.0 for the GT itself, a
    zone split in two scores 2, a stray region beside a correct one 2 (it joins its nearest
    zone). Zones no region reached are misses, which KLD / SIM / NSS score, not fragments. A GT
    without a zone counts the whole map as one; a prediction without a region scores 0.
    """
    import cv2

    p, _ = prepare(pred, np.zeros((2, 2)))
    g, _ = prepare(gt, np.zeros((2, 2)))
    n_pred, pred_labels = cv2.connectedComponents((p > threshold).astype(np.uint8), connectivity=8)
    n_gt, gt_labels = cv2.connectedComponents((g > threshold).astype(np.uint8), connectivity=8)
    n_pred, n_gt = n_pred - 1, n_gt - 1
    if n_pred == 0:
        return 0.0
    if n_gt <= 1:
        return float(n_pred)
    region = pred_labels.ravel()
    on = region > 0
    dist = np.empty((n_gt, n_pred))
    overlap = np.empty((n_gt, n_pred))
    for z in range(n_gt):
        zone = gt_labels == z + 1
        d = cv2.distanceTransform((~zone).astype(np.uint8), cv2.DIST_L2, 5).ravel()
        near = np.full(n_pred + 1, np.inf)
        np.minimum.at(near, region[on], d[on])
        dist[z] = near[1:]
        overlap[z] = np.bincount(region[on & zone.ravel()], minlength=n_pred + 1)[1:]
    best = np.lexsort((-overlap, dist), axis=0)[0]  # per region: nearest zone, then most overlap
    return float(n_pred / len(np.unique(best)))


def metrics(pred: np.ndarray, gt: np.ndarray, object_mask: np.ndarray | None = None) -> dict:
    """All for one image: kld, sim, nss, fragmentation, zone_fragmentation and (with a mask)
    overflow.
    """
    out = {
        "kld": kld(pred, gt),
        "sim": sim(pred, gt),
        "nss": nss(pred, gt),
        "fragmentation": float(fragmentation(pred)),
        "zone_fragmentation": zone_fragmentation(pred, gt),
    }
    if object_mask is not None:
        out["overflow"] = overflow(pred, object_mask)
    return out
