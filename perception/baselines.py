"""Heatmaps without a learned affordance head, for the ablation: a classical baseline and the
OS-AGDO-style ORB keypoint prior.

- ``distance_peak``: a Gaussian at the peak of the object mask's distance transform (the point
  deepest inside the object), cut to the mask, the same for every affordance: what a mask
  alone gives.
- ``orb_prior``: up to 600 ORB keypoints (scale factor 1.2, 8 levels) stamped as 9 x 9
  Gaussians and min-max normalised; OS-AGDO multiplies its prediction by (1 + prior) and clips
  to [0, 1] (``apply_orb_prior``). Texture corners are keypoints too, which is the point of the
  comparison on patterned cloth.
"""

from __future__ import annotations

import numpy as np

__all__ = ["apply_orb_prior", "distance_peak", "orb_prior"]


def distance_peak(mask: np.ndarray, sigma_fraction: float = 0.12) -> np.ndarray:
    """Gaussian (H, W) float32 at the mask's deepest point (sigma: a fraction of the width)."""
    import cv2

    m = (np.asarray(mask) > 0).astype(np.uint8)
    h, w = m.shape
    if not m.any():
        return np.zeros((h, w), np.float32)
    dist = cv2.distanceTransform(m, cv2.DIST_L2, 3)
    y, x = np.unravel_index(int(np.argmax(dist)), dist.shape)
    yy, xx = np.mgrid[0:h, 0:w]
    s = sigma_fraction * w
    return (np.exp(-((xx - x) ** 2 + (yy - y) ** 2) / (2 * s * s)) * m).astype(np.float32)


def orb_prior(rgb: np.ndarray, n_features: int = 600) -> np.ndarray:
    """ORB keypoints of an RGB image as a min-max normalised map (H, W) float32 of 9x9 stamps."""
    import cv2

    grey = cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2GRAY)
    orb = cv2.ORB_create(
        nfeatures=n_features, scaleFactor=1.2, nlevels=8, edgeThreshold=8, patchSize=15
    )
    out = np.zeros(grey.shape, np.float32)
    for kp in orb.detect(grey, None):
        x, y = int(round(kp.pt[0])), int(round(kp.pt[1]))
        if 0 <= x < out.shape[1] and 0 <= y < out.shape[0]:
            out[y, x] += 1.0
    out = cv2.GaussianBlur(out, (9, 9), 1.5)
    return (out - out.min()) / (out.max() - out.min() + 1e-10)


def apply_orb_prior(pred: np.ndarray, prior: np.ndarray) -> np.ndarray:
    """OS-AGDO's use of the prior: ``clip(pred * (1 + prior), 0, 1)`` (prior resized to pred)."""
    import cv2

    if prior.shape != pred.shape:
        prior = cv2.resize(prior, pred.shape[::-1], interpolation=cv2.INTER_LINEAR)
    return np.clip(pred * (1.0 + prior), 0.0, 1.0).astype(np.float32)
