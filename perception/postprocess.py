"""Post-steps on a predicted heatmap: keep it on the object, keep one region.

Both are part of the mask-guided design, not of the network, and are reported separately
(``eval-affordance`` scores every model with and without them):

- ``gate``: the heat times the camera-side object mask (``perception.mask``, found from RGB-D,
  never the simulator's), optionally dilated by ``dilate`` px (default 0: at 64 px one pixel is
  3.5 px of the 224 map and left 6-8 % of the heat outside even on a towel). The second stream
  already sees only the masked image; the gate removes what the image stream puts on the table.
- ``one_region``: of the regions above the map's half-way level (min + 0.5 (max - min), where
  the skills and the fragmentation metric cut), the one holding most heat is kept; every other
  pixel above 0.8 x the kept region's own half-way level (min + 0.4 (its peak - min)) is lowered
  to it: the margin keeps them under the half-way once the map is resized (to the metrics' 224,
  to the frame), which lowers the peak a little. The rest is left as it is (zeroing it would
  make KLD punish every GT pixel it covers), so a skill taking the region above the half-way
  sees exactly one.
"""

from __future__ import annotations

import numpy as np

__all__ = ["gate", "one_region", "postprocess"]


def gate(heat: np.ndarray, mask: np.ndarray, dilate: int = 0) -> np.ndarray:
    """``heat`` (H, W) times the 0/1 ``mask`` (same shape) dilated by ``dilate`` px."""
    import cv2

    heat = np.asarray(heat, np.float32)
    m = (np.asarray(mask) > 0).astype(np.uint8)
    if heat.shape != m.shape:
        raise ValueError(f"heat {heat.shape} and mask {m.shape} differ in shape")
    if dilate > 0:
        m = cv2.dilate(m, np.ones((2 * dilate + 1, 2 * dilate + 1), np.uint8))
    return heat * m


def one_region(heat: np.ndarray, threshold: float = 0.5, margin: float = 0.8) -> np.ndarray:
    """``heat`` with only the hottest region (by heat mass) above the half-way ``threshold``;
    the others lowered to ``margin`` x that level (resizing lowers the peak: a map lowered to
    just under the level had regions pop back over it at 224).
    """
    import cv2

    heat = np.asarray(heat, np.float32)
    lo, hi = float(heat.min()), float(heat.max())
    if hi <= lo:
        return heat.copy()
    level = lo + threshold * (hi - lo)
    n, labels = cv2.connectedComponents((heat > level).astype(np.uint8), connectivity=8)
    if n <= 2:  # background + at most one region
        return heat.copy()
    mass = np.bincount(labels.ravel(), weights=heat.ravel(), minlength=n)
    mass[0] = -1.0
    kept = labels == int(np.argmax(mass))
    cap = np.float32(lo + margin * threshold * (float(heat[kept].max()) - lo))
    out = heat.copy()
    out[~kept] = np.minimum(out[~kept], cap)
    return out


def postprocess(heat: np.ndarray, mask: np.ndarray, dilate: int = 0) -> np.ndarray:
    """``one_region(gate(heat, mask, dilate))``: what the ``model`` provider hands the skills."""
    return one_region(gate(heat, mask, dilate))
