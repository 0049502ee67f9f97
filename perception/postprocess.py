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
- ``expected`` regions (``region_counts``, the training GT's median per object and affordance,
  stored in the checkpoint): a pair whose second member the net sees faintly (one region at
  the half-way level where the GT has two) gets its heaviest other region above a quarter of
  the range stretched to the peak (``lift_second``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["gate", "lift_second", "main_regions", "postprocess", "region_counts"]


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
    margin: float = 0.8, expected: int | None = None, low: float = 0.25,
) -> np.ndarray:  # fmt: skip
    """``heat`` with only its main regions above the half-way ``threshold``: the one holding
    most heat and up to ``count - 1`` more holding at least ``share`` of that each; the others
    lowered to ``margin`` x that level (resizing lowers the peak: a map lowered to just under
    the level had regions pop back over it at 224).

    ``expected``: how many regions this (object, affordance) has in the training GT
    (:func:`region_counts`); 2, with a single region above the level, lifts the heaviest
    separate region above ``low`` x the range to the peak (:func:`lift_second`), and with two or
    more above the level keeps the two heaviest whatever their share (a second corner holding
    under half the first's heat was lowered, and the two-arm fold went one-armed: towel tuning
    seeds 1-10 7/10 -> 10/10). (A band split in two, a hem, keeps its two pieces as before: one
    per arm.)
    """
    import cv2

    heat = np.asarray(heat, np.float32)
    lo, hi = float(heat.min()), float(heat.max())
    if hi <= lo:
        return heat.copy()
    level = lo + threshold * (hi - lo)
    n, labels = cv2.connectedComponents((heat > level).astype(np.uint8), connectivity=8)
    if n == 2 and expected == 2:
        return lift_second(heat, labels == 1, lo + low * (hi - lo))
    if n <= 2:  # background + at most one region
        return heat.copy()
    mass = np.bincount(labels.ravel(), weights=heat.ravel(), minlength=n)
    mass[0] = -1.0
    order = np.argsort(mass)[::-1][:count]
    share = 0.0 if expected == 2 else share  # a known pair keeps its two heaviest
    chosen = [int(order[0])] + [int(i) for i in order[1:] if mass[i] >= share * mass[order[0]]]
    kept = np.isin(labels, chosen)
    cap = np.float32(lo + margin * threshold * (float(heat[kept].max()) - lo))
    out = heat.copy()
    out[~kept] = np.minimum(out[~kept], cap)
    return out


def lift_second(heat: np.ndarray, main: np.ndarray, floor: float) -> np.ndarray:
    """``heat`` with its heaviest region above ``floor`` apart from ``main`` (bool, the one
    region above the half-way level) stretched so its peak is the map's.

    Why: a paired affordance (a towel's two far corners, two sleeves) whose second member the
    net sees more faintly has one region at the skills' cut; the two-arm skill then splits that
    one corner in two, finds the halves too close and folds with one arm across the diagonal
    (towel tuning seed 2). The stretch is affine, from the map's minimum: the region's own
    shape (its half-way contour) is kept.
    """
    import cv2

    lo, hi = float(heat.min()), float(heat.max())
    n, labels = cv2.connectedComponents((heat > floor).astype(np.uint8), connectivity=8)
    touching = set(np.unique(labels[main]))
    others = [k for k in range(1, n) if k not in touching]
    if not others:
        return heat.copy()
    mass = np.bincount(labels.ravel(), weights=heat.ravel() - lo, minlength=n)
    best = max(others, key=lambda k: mass[k])
    sel = labels == best
    peak = float(heat[sel].max())
    out = heat.copy()
    out[sel] = lo + (heat[sel] - lo) * (hi - lo) / max(peak - lo, 1e-12)
    return out


def region_counts(objects: list[str], affordances: list[str], gts: np.ndarray) -> dict:
    """``{"object/affordance": n}``: the median count of the GT's regions above its half-way
    level (the fragmentation measure) over the training samples of each pair.
    """
    from tracer_bt.perception.metrics import fragmentation

    groups: dict[str, list[int]] = {}
    for o, a, g in zip(objects, affordances, gts):
        groups.setdefault(f"{o}/{a}", []).append(fragmentation(g))
    return {k: int(round(float(np.median(v)))) for k, v in sorted(groups.items())}


def postprocess(
    heat: np.ndarray, mask: np.ndarray, dilate: int = 0, regions: int = 2,
    expected: int | None = None,
) -> np.ndarray:  # fmt: skip
    """``main_regions(gate(heat, mask, dilate), regions, expected=expected)``: what the
    ``model`` provider hands the skills.
    """
    return main_regions(gate(heat, mask, dilate), regions, expected=expected)
