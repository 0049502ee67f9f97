"""A rendered dataset in memory as (image, camera mask, affordance, object, GT) tensors.

Frames are loaded once (a few hundred at 128 x 128 fit in tens of MB); a sample is one
(frame, affordance in view) pair. ``batch`` draws a random batch with horizontal flips (the
affordances are left/right symmetric: a map holds both sleeves), a random swap of the colour
channels and a brightness / contrast jitter (colours are the texture's, not the affordance's);
``gt224`` keeps the metric-size GT and object mask for evaluation.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tracer_bt.perception.dataset import load_frame, load_manifest

from tracer_bt.vocabulary import AFFORDANCES, OBJECT_NAMES

__all__ = ["Samples", "load_samples", "to_input"]


def to_input(rgb: np.ndarray, cmask: np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
    """Network inputs from uint8 RGB (B, H, W, 3) and 0/1 masks (B, H, W): (B,3,H,W), (B,1,H,W)."""
    image = torch.from_numpy(np.ascontiguousarray(rgb)).permute(0, 3, 1, 2).float() / 255.0
    image = (image - 0.5) / 0.25
    mask = torch.from_numpy(np.ascontiguousarray(cmask)).float()[:, None]
    return image, mask


@dataclass
class Samples:
    """All (frame, affordance) samples of some splits."""

    rgb: np.ndarray  # (F, S, S, 3) uint8
    cmask: np.ndarray  # (F, S, S) uint8
    frame: np.ndarray  # (N,) frame index of each sample
    affordance: np.ndarray  # (N,) index into AFFORDANCES
    obj: np.ndarray  # (N,) index into OBJECT_NAMES
    gt: np.ndarray  # (N, S, S) float32 in [0, 1] at the network's size
    gt224: np.ndarray  # (N, 224, 224) uint8
    gt_mask: np.ndarray  # (F, 224, 224) uint8, the simulator's object mask (scoring only)
    meta: list[dict]  # per frame

    def __len__(self) -> int:
        return len(self.frame)

    def subset(self, keep: np.ndarray) -> Samples:
        """The samples ``keep`` (indices), on the same frames."""
        import dataclasses

        keep = np.asarray(keep)
        return dataclasses.replace(
            self, frame=self.frame[keep], affordance=self.affordance[keep], obj=self.obj[keep],
            gt=self.gt[keep], gt224=self.gt224[keep],
        )  # fmt: skip

    def batch(
        self, idx: np.ndarray, rng: np.random.Generator | None = None
    ) -> tuple[torch.Tensor, ...]:
        """(image, mask, affordance, object, gt) of samples ``idx``; augmented when ``rng``."""
        f = self.frame[idx]
        rgb, cmask, gt = self.rgb[f], self.cmask[f], self.gt[idx]
        if rng is not None:
            flip = rng.random(len(idx)) < 0.5
            rgb = np.where(flip[:, None, None, None], rgb[:, :, ::-1], rgb)
            cmask = np.where(flip[:, None, None], cmask[:, :, ::-1], cmask)
            gt = np.where(flip[:, None, None], gt[:, :, ::-1], gt)
            perm = rng.permuted(np.tile(np.arange(3), (len(idx), 1)), axis=1)  # colour swap
            rgb = np.take_along_axis(rgb, perm[:, None, None, :], axis=3)
        image, mask = to_input(rgb, cmask)
        if rng is not None:
            gain = torch.from_numpy(rng.uniform(0.75, 1.25, (len(idx), 1, 1, 1))).float()
            bias = torch.from_numpy(rng.uniform(-0.3, 0.3, (len(idx), 3, 1, 1))).float()
            image = image * gain + bias
        return (
            image,
            mask,
            torch.from_numpy(self.affordance[idx]).long(),
            torch.from_numpy(self.obj[idx]).long(),
            torch.from_numpy(np.ascontiguousarray(gt))[:, None].float(),
        )


def load_samples(
    root: str | Path | Sequence[str | Path], splits: Iterable[str], size: int = 128
) -> Samples:
    """The samples of ``splits`` (train, test_seed, test_texture) of the dataset at ``root``
    (or of several datasets, e.g. the random scenes and the snapshots of task runs).
    """
    import cv2

    roots = [root] if isinstance(root, (str, Path)) else list(root)
    splits = set(splits)
    pairs = [(r, m) for r in roots for m in load_manifest(r)["frames_list"] if m["split"] in splits]
    if not pairs:
        raise ValueError(f"{', '.join(map(str, roots))}: no frames in splits {sorted(splits)}")
    metas = [m for _, m in pairs]
    rgb, cmask, gt_mask, frame, aff, obj, gt, gt224 = [], [], [], [], [], [], [], []
    for i, (where, meta) in enumerate(pairs):
        arrays = load_frame(where, meta)
        rgb.append(cv2.resize(arrays["rgb"], (size, size), interpolation=cv2.INTER_AREA))
        cmask.append(cv2.resize(arrays["cmask"], (size, size), interpolation=cv2.INTER_NEAREST))
        gt_mask.append(arrays["gt_mask"])
        for a in meta["affordances"]:
            g = arrays[f"heat_{a}"]
            frame.append(i)
            aff.append(AFFORDANCES.index(a))
            obj.append(OBJECT_NAMES.index(meta["object_name"]))
            gt224.append(g)
            gt.append(cv2.resize(g, (size, size), interpolation=cv2.INTER_AREA) / 255.0)
    return Samples(
        np.stack(rgb), np.stack(cmask), np.array(frame), np.array(aff), np.array(obj),
        np.stack(gt).astype(np.float32), np.stack(gt224), np.stack(gt_mask), metas,
    )  # fmt: skip
