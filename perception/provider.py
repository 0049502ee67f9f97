"""``--perception model``: the trained affordance model on camera frames, simulated or real.

Per frame (cached across the affordances asked of it): the object mask from RGB-D
(``perception.mask.object_mask``, the arms painted out from the robot's joint state), a square
crop around it, stage 1 on the image and mask-guided streams, ICRF (default 2 x 2), the post-steps
(``perception.postprocess``: the heat kept on the camera mask, and only its main regions left
above the half-way level: the one holding most heat and a second holding at least half as
much, one per arm); the crop's
heatmap is pasted back into a full-frame (H, W) map, zero outside the crop. Nothing here reads
the simulator: the same provider runs on the ABB backend given its camera frames.

The checkpoint is ``tracer_bt/perception/weights/affordance.pt`` (``tracer-bt train-affordance
--ship`` writes it) or the file named by the ``TRACER_AFFORDANCE_CHECKPOINT`` environment
variable.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from tracer_bt.errors import PerceptionError, did_you_mean
from tracer_bt.protocols import CameraFrame

__all__ = ["SHIPPED", "ModelAffordance", "checkpoint_path"]

SHIPPED: Path = Path(__file__).with_name("weights") / "affordance.pt"


def checkpoint_path() -> Path:
    """The checkpoint the provider loads: ``$TRACER_AFFORDANCE_CHECKPOINT`` or the shipped one."""
    return Path(os.environ.get("TRACER_AFFORDANCE_CHECKPOINT") or SHIPPED)


class ModelAffordance:
    """The learned provider; ``factory(session)`` of the provider seam (session may be None)."""

    #: Imported before a backend opens (tracer_bt.launch): torch's import would stall a live
    #: EGM link for seconds.
    PRELOAD = ("torch", "tracer_bt.perception.predict")

    def __init__(self, session: object = None, *, checkpoint: str | Path | None = None,
                 icrf: tuple[int, int] = (2, 2)):  # fmt: skip
        import torch
        from tracer_bt.perception.predict import Predictor

        # 1 thread: on 2 shared, busy cores torch's second thread made inference several x slower
        torch.set_num_threads(int(os.environ.get("TRACER_TORCH_THREADS", "1")))
        path = Path(checkpoint) if checkpoint else checkpoint_path()
        try:
            self.predictor = Predictor.load(path)
        except (FileNotFoundError, ValueError) as e:
            raise PerceptionError(f"perception 'model': {e}") from None
        self.robot = getattr(session, "robot", None)
        self.icrf = icrf
        self._cache: tuple | None = None  # (frame id, crop box, rgb crop, mask crop, frame)

    def _prepare(self, frame: CameraFrame) -> tuple:
        from tracer_bt.perception.mask import arm_capsules_world, object_mask
        from tracer_bt.perception.samples import crop, crop_box

        if self._cache is not None and self._cache[0] == id(frame):
            return self._cache[1:4]
        capsules = []
        if self.robot is not None:
            joints = {a: s.q for a, s in self.robot.state().arms.items()}
            capsules = arm_capsules_world(joints)
        try:
            mask = object_mask(frame, capsules)
        except ValueError as e:
            raise PerceptionError(f"perception 'model': no object mask: {e}") from None
        box = crop_box(mask)
        size = self.predictor.size
        rgb = crop(frame.rgb, box, size)
        cmask = crop(mask.astype(np.uint8), box, size, nearest=True)
        self._cache = (id(frame), box, rgb, cmask, frame)
        return box, rgb, cmask

    def predict(
        self, frame: CameraFrame, affordance: str, object_name: str | None = None
    ) -> np.ndarray:
        """Heatmap (H, W) float32 in [0, 1] of ``affordance`` on the object ``object_name``.

        Raises:
            PerceptionError: unknown affordance or object (with "did you mean"), no object
                name, or no table / object found in the frame's depth.
        """
        p = self.predictor
        for value, names, what in ((affordance, p.affordances, "affordance"),
                                   (object_name, p.objects, "object")):  # fmt: skip
            if value is None:
                raise PerceptionError(
                    "perception 'model' needs the object's class (the VLM's category answer)"
                )
            if value not in names:
                hint = did_you_mean(value, names)
                raise PerceptionError(f"unknown {what} {value!r}{'; ' + hint if hint else ''}")
        box, rgb, cmask = self._prepare(frame)
        heat = p.heatmaps(rgb[None], cmask[None], [p.affordances.index(affordance)],
                          [p.objects.index(object_name)], self.icrf, post=True)[0]  # fmt: skip
        # The skills threshold at 0.5 (the GT's half-way); the net's probabilities are low
        # everywhere on unseen looks, so the map is scaled to peak 1, as the metrics' min-max.
        heat = heat / max(float(heat.max()), 1e-6)
        return _paste(heat, box, frame.rgb.shape[:2])


def _paste(heat: np.ndarray, box: tuple[int, int, int], shape: tuple[int, int]) -> np.ndarray:
    """The crop's heatmap resized to its box and placed in a zero (H, W) map."""
    import cv2

    x0, y0, s = box
    big = cv2.resize(heat.astype(np.float32), (s, s), interpolation=cv2.INTER_LINEAR)
    out = np.zeros(shape, np.float32)
    h, w = shape
    sx0, sy0, sx1, sy1 = max(x0, 0), max(y0, 0), min(x0 + s, w), min(y0 + s, h)
    if sx1 > sx0 and sy1 > sy0:
        out[sy0:sy1, sx0:sx1] = big[sy0 - y0 : sy1 - y0, sx0 - x0 : sx1 - x0]
    return np.clip(out, 0.0, 1.0)
