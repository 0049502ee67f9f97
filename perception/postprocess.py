"""Post-steps on a predicted heatmap: keep it on the object, keep its main regions.

Both are part of the mask-guided design, not of the network, and are reported separately
(``eval-affordance`` scores every model with and without them):

- ``gate``: the heat times the camera-side object mask (``perception.mask``, found from RGB-D,
  never the simulator's), optionally dilated by ``dilate`` px (default 0: at 64 px one pixel is
  3.5 px of the 224 map and left 6-8 % of the heat outside even on a towel). The second stream
  already sees only the masked image; the gate removes what the image stream puts on the table.
- ``main_regions``: of the regions above the map's half-way level (min + 0.5 (max - min), where
  the skills and the fragmentation metric cut), the one holding most heat is kept, and up to
  ``count - 1`` more holding at least ``share`` of its heat each (default: 2 regions, half: one
  per arm, as the GT of a pair of corners, sleeves or shoulders has two, and a region kept for
  one corner only turned a two-arm towel fold into a one-arm one that failed); every other
  pixel above 0.8 x the kept regions' own half-way level (min + 0.4 (their peak - min)) is
  lowered to it: the margin keeps them under the half-way once the map is resized (to the
  metrics' 224, to the frame), which lowers the peak a little. The rest is left as it is
  (zeroing it would make KLD punish every GT pixel it covers). ``count=1``: one region (the
  setting of the figures before this).
"""

from __future__ import annotations

import numpy as np

__all__ = ["gate", "main_regions", "postprocess"]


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


def main_regions(
    heat: np.ndarray, count: int = 2, share: float = 0.5, threshold: float = 0.5,
    margin: float = 0.8,
) -> np.ndarray:  # fmt: skip
    """``heat`` with only its main regions above the half-way ``threshold``: the one holding
    most heat and up to ``count - 1`` more holding at least ``share`` of that each; the others
    lowered to ``margin`` x that level (resizing lowers the peak: a map lowered to just under
    the level had regions pop back over it at 224).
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
    order = np.argsort(mass)[::-1][:count]
    chosen = [int(order[0])] + [int(i) for i in order[1:] if mass[i] >= share * mass[order[0]]]
    kept = np.isin(labels, chosen)
    cap = np.float32(lo + margin * threshold * (float(heat[kept].max()) - lo))
    out = heat.copy()
    out[~kept] = np.minimum(out[~kept], cap)
    return out


def postprocess(
    heat: np.ndarray, mask: np.ndarray, dilate: int = 0, regions: int = 2
) -> np.ndarray:
    """``main_regions(gate(heat, mask, dilate), regions)``: what the ``model`` provider hands
    the skills.
    """
    return main_regions(gate(heat, mask, dilate), regions)
