"""Running a trained checkpoint: crops in, heatmaps out, with or without ICRF.

``Predictor.load(path)`` reads a ``model.pt`` written by ``perception.train`` (float16 weights
back to float32). ``heatmaps(rgb, cmask, affordances, objects, icrf=(N, M))`` returns
probabilities at the network's size: stage 1 is the mean of the image stream's and the
mask-guided stream's logits; with ``icrf`` the refiner integrates those logits N x M times
(``icrf=None`` or ``(0, 0)``: stage 1 alone); ``post=True`` adds the post-steps of
``perception.postprocess`` (the map kept on the camera mask, its main regions above half-way).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from tracer_bt.perception.icrf_crossfit import condition_planes, refiner_condition
from tracer_bt.perception.model import AffordanceNet, Refiner, flow_heat, flow_state, icrf_integrate
from tracer_bt.perception.postprocess import postprocess
from tracer_bt.perception.trainset import to_input

__all__ = ["DEFAULT_ICRF", "Predictor"]

DEFAULT_ICRF = (2, 2)


class Predictor:
    """A loaded affordance model (stage 1 net and ICRF refiner) in eval mode."""

    def __init__(self, net: AffordanceNet, refiner: Refiner, ck: dict):
        self.net, self.refiner = net.eval(), refiner.eval()
        self.size = int(ck["config"]["size"])
        self.affordances: list[str] = list(ck["affordances"])
        self.objects: list[str] = list(ck["objects"])
        self.info = ck.get("info", {})
        #: "object/affordance" -> regions of the training GT (postprocess.region_counts)
        self.regions: dict[str, int] = dict(self.info.get("regions", {}))
        self.has_refiner = int(ck["config"].get("stage2_steps", 0)) > 0
        # checkpoints from before these keys flowed in logit space with v0 ~ 0.1 N(0, 1)
        self.flow_space: str = ck["config"].get("flow_space", "logit")
        self.flow_noise = float(ck["config"].get("flow_noise", 0.1))
        #: the refiner's conditioning: decoder features, or camera mask and x0 (cross-fitted)
        self.refiner_input: str = ck["config"].get("refiner_input", "features")

    @classmethod
    def load(cls, path: str | Path) -> Predictor:
        """Load ``path``; a clear error when it is missing or not a model checkpoint."""
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(
                f"{path}: no checkpoint (train one with `tracer-bt train-affordance`)"
            )
        ck = torch.load(path, map_location="cpu", weights_only=False)
        if not isinstance(ck, dict) or "net" not in ck or "config" not in ck:
            raise ValueError(f"{path}: not an affordance model checkpoint (no 'net' / 'config')")
        widths = tuple(ck["config"]["widths"])
        net = AffordanceNet(len(ck["affordances"]), len(ck["objects"]), widths)
        net.load_state_dict(
            {k: v.float() if v.is_floating_point() else v for k, v in ck["net"].items()}
        )
        form = ck["config"].get("flow_form", "accel")
        planes = condition_planes(ck["config"].get("refiner_input", "features"), widths[0])
        refiner = Refiner(planes, skip="skip.weight" in ck["refiner"], form=form)
        refiner.load_state_dict({k: v.float() for k, v in ck["refiner"].items()})
        return cls(net, refiner, ck)

    def expected(self, affordances: np.ndarray, objects: np.ndarray) -> list[int | None]:
        """Per sample, the training GT's region count of its (object, affordance), if known."""
        return [self.regions.get(f"{self.objects[int(o)]}/{self.affordances[int(a)]}")
                for a, o in zip(np.asarray(affordances), np.asarray(objects))]  # fmt: skip

    @torch.no_grad()
    def heatmaps(
        self,
        rgb: np.ndarray,
        cmask: np.ndarray,
        affordances: np.ndarray,
        objects: np.ndarray,
        icrf: tuple[int, int] | None = DEFAULT_ICRF,
        stream: str = "fused",
        noise: float | None = None,
        post: bool = False,
    ) -> np.ndarray:
        """Probabilities (B, S, S) float32 for uint8 RGB (B, S, S, 3) and 0/1 masks (B, S, S).

        ``affordances`` / ``objects`` are indices into ``self.affordances`` / ``self.objects``;
        ``stream``: ``fused`` (the mean of both streams' logits), ``img`` or ``sem`` alone;
        ``noise``: the scale of ICRF's initial velocity v_0 (None: the training's); ``post``:
        gate by the camera mask and keep the main regions (``perception.postprocess``).
        """
        image, mask = to_input(rgb, cmask)
        aff = torch.as_tensor(np.asarray(affordances)).long()
        obj = torch.as_tensor(np.asarray(objects)).long()
        p_img, p_sem, feats = self.net.streams(image, mask, aff, obj)
        logits = {"fused": 0.5 * (p_img + p_sem), "img": p_img, "sem": p_sem}[stream]
        if icrf and icrf[0] > 0 and icrf[1] > 0 and self.has_refiner:
            x = flow_state(logits, self.flow_space)
            noise = self.flow_noise if noise is None else noise
            cond = refiner_condition(self.refiner_input, feats, mask, x)
            x = icrf_integrate(self.refiner, x, cond, icrf[0], icrf[1], noise=noise)
            heat = flow_heat(x, self.flow_space)[:, 0].numpy()
        else:
            heat = torch.sigmoid(logits)[:, 0].numpy()
        if post:
            want = self.expected(affordances, objects)
            heat = np.stack([postprocess(h, m, expected=w)
                             for h, m, w in zip(heat, np.asarray(cmask), want)])  # fmt: skip
        return heat
