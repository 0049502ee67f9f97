"""The affordance network: a compact conditioned UNet run on two streams, and the ICRF refiner.

Why a compact net trained here rather than a frozen ImageNet backbone: on 2 CPU cores the whole
stage 1 must run twice per frame (image stream and mask-guided stream) and the refiner N x M
times within ~50 ms; a 0.3 M-parameter UNet at 128 x 128 takes a few ms per stream and trains
in minutes on the rendered data, while a frozen pretrained encoder's early blocks alone cost
about as much as the whole budget at this size (docs/perception.md has the figures).

``AffordanceNet`` maps an image (3, 128, 128) to heatmap logits (1, 128, 128), conditioned on
the affordance and the object class (embeddings that scale and shift the bottleneck and each
decoder stage, FiLM). Stage 1 runs it on the image (``P_img``) and on the image times the camera
mask (``P_sem``, the mask-guided stream) with shared weights; the output is the mean of the
two logits. ``Refiner`` is ICRF's acceleration field a_theta(v_tau, tau, x_t, t, features).
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

__all__ = ["AffordanceNet", "Refiner", "flow_heat", "flow_state", "icrf_integrate", "icrf_unroll"]


def _block(cin: int, cout: int) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, padding=1, bias=False),
        nn.BatchNorm2d(cout),
        nn.ReLU(inplace=True),
        nn.Conv2d(cout, cout, 3, padding=1, bias=False),
        nn.BatchNorm2d(cout),
        nn.ReLU(inplace=True),
    )


class AffordanceNet(nn.Module):
    """Conditioned UNet (channels ``widths``), shared by the image and mask-guided streams."""

    def __init__(
        self, n_affordances: int, n_objects: int, widths: tuple[int, ...] = (16, 32, 64, 96)
    ):
        super().__init__()
        self.widths = widths
        self.enc = nn.ModuleList(
            _block(cin, cout) for cin, cout in zip((3, *widths[:-1]), widths, strict=True)
        )
        self.up = nn.ModuleList(
            nn.Conv2d(widths[i + 1], widths[i], 1) for i in range(len(widths) - 1)
        )
        self.dec = nn.ModuleList(_block(2 * widths[i], widths[i]) for i in range(len(widths) - 1))
        cond = 32
        self.aff = nn.Embedding(n_affordances, cond)
        self.obj = nn.Embedding(n_objects, cond)
        self.film = nn.ModuleList(nn.Linear(cond, 2 * w) for w in widths)
        self.head = nn.Conv2d(widths[0], 1, 1)

    def _cond(self, h: torch.Tensor, c: torch.Tensor, level: int) -> torch.Tensor:
        gamma, beta = self.film[level](c).chunk(2, dim=1)
        return h * (1 + gamma[..., None, None]) + beta[..., None, None]

    def forward(
        self, image: torch.Tensor, affordance: torch.Tensor, obj: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """(logits (B, 1, H, W), last decoder features (B, widths[0], H, W))."""
        c = self.aff(affordance) + self.obj(obj)
        skips, h = [], image
        for i, block in enumerate(self.enc):
            h = block(h if i == 0 else F.max_pool2d(h, 2))
            skips.append(h)
        h = self._cond(h, c, len(self.widths) - 1)
        for i in reversed(range(len(self.dec))):
            h = F.interpolate(self.up[i](h), scale_factor=2, mode="bilinear", align_corners=False)
            h = self._cond(self.dec[i](torch.cat([h, skips[i]], 1)), c, i)
        return self.head(h), h

    def streams(
        self, image: torch.Tensor, mask: torch.Tensor, affordance: torch.Tensor, obj: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """(P_img logits, P_sem logits, features of the fused map): both streams in one batch."""
        b = image.shape[0]
        logits, feats = self(torch.cat([image, image * mask]), affordance.repeat(2), obj.repeat(2))
        return logits[:b], logits[b:], 0.5 * (feats[:b] + feats[b:])


class Refiner(nn.Module):
    """ICRF's acceleration a_theta(v_tau, tau, x_t, t, features), at half resolution.

    ``skip``: plus a per-pixel linear term in (v_tau, x_t) at full resolution. The target
    a = (x1 - x0) - v0 holds -v0, per-pixel noise that a field computed at half resolution cannot
    reproduce, so without it the integration leaves most of v0 in the map (what broke the
    thresholded maps into regions); one 1 x 1 convolution (3 weights) can cancel it exactly.

    ``form``: ``accel``, the network's output is a_theta; ``exact``, it is the guided velocity
    u_theta (an estimate of x1 - x0) and a_theta = (u_theta - v_tau) / (1 - tau). That is the
    field the target itself has: v_tau = (1 - tau) v0 + tau (x1 - x0) gives
    (x1 - x0) - v0 = ((x1 - x0) - v_tau) / (1 - tau) identically, so the MSE-optimal a_theta
    has this form and only x1 - x0 is left to learn. The inner Euler loop then lands on
    v_{tau=1} = u_theta at its last step for any M and any v0: no trace of v0 stays in the map,
    which a fixed-weight skip cannot give (v0's share of v_tau changes with tau). Trained with
    tau below 1 (``TAU_MAX``) so that 1 / (1 - tau) stays bounded.
    """

    TAU_MAX = 0.75  # exact form: the largest tau an M <= 4 inner loop evaluates, (M - 1) / M

    def __init__(
        self, feature_channels: int = 16, width: int = 24, skip: bool = True, form: str = "accel"
    ):
        super().__init__()
        if form not in ("accel", "exact"):
            raise ValueError(f"Refiner: form must be 'accel' or 'exact', got {form!r}")
        self.form = form
        self.skip = nn.Conv2d(2, 1, 1) if skip else None
        self.net = nn.Sequential(
            nn.Conv2d(4 + feature_channels, width, 3, padding=1),
            nn.ReLU(inplace=True),
            nn.Conv2d(width, width, 3, padding=2, dilation=2),
            nn.ReLU(inplace=True),
            nn.Conv2d(width, width, 3, padding=4, dilation=4),
            nn.ReLU(inplace=True),
            nn.Conv2d(width, 1, 3, padding=1),
        )

    def forward(
        self,
        v: torch.Tensor,
        tau: torch.Tensor,
        x: torch.Tensor,
        t: torch.Tensor,
        features: torch.Tensor,
    ) -> torch.Tensor:
        """Acceleration (B, 1, H, W); ``tau``, ``t`` (B,) in [0, 1], the rest (B, C, H, W)."""
        size = x.shape[-2:]
        half = (size[0] // 2, size[1] // 2)
        planes = [
            F.interpolate(v, half, mode="bilinear", align_corners=False),
            F.interpolate(x, half, mode="bilinear", align_corners=False),
            tau[:, None, None, None].expand(-1, 1, *half),
            t[:, None, None, None].expand(-1, 1, *half),
            F.interpolate(features, half, mode="bilinear", align_corners=False),
        ]
        a = self.net(torch.cat(planes, 1))
        a = F.interpolate(a, size, mode="bilinear", align_corners=False)
        a = a if self.skip is None else a + self.skip(torch.cat([v, x], 1))
        if self.form == "exact":  # a is u_theta, the estimate of x1 - x0
            return (a - v) / (1.0 - tau)[:, None, None, None]
        return a


def icrf_unroll(
    refiner: Refiner, x0: torch.Tensor, features: torch.Tensor, v0: torch.Tensor,
    outer: int = 2, inner: int = 2,
) -> torch.Tensor:  # fmt: skip
    """The nested Euler integration of ICRF (``outer`` N x ``inner`` M) from ``v0``, with grad.

    Per outer step i (t = i / N) the inner loop integrates dv/dtau = a_theta from v0 over M
    Euler steps (tau = j / M; the intention correction), then x += v_{tau=1} / N (the state
    update). Stage 2 with an output loss backpropagates through it; inference runs it in
    ``icrf_integrate`` without grad.
    """
    x = x0
    b = x0.shape[0]
    for i in range(outer):
        t = torch.full((b,), i / outer)
        v = v0
        for j in range(inner):
            v = v + refiner(v, torch.full((b,), j / inner), x, t, features) / inner
        x = x + v / outer
    return x


@torch.no_grad()
def icrf_integrate(
    refiner: Refiner,
    x0: torch.Tensor,
    features: torch.Tensor,
    outer: int = 2,
    inner: int = 2,
    seed: int = 0,
    noise: float = 0.1,
) -> torch.Tensor:
    """Refined logits: ``icrf_unroll`` from v_0 = ``noise`` randn (0.1 as in training and the
    public code; ``seed`` fixes it), without grad.
    """
    v0 = noise * torch.randn(x0.shape, generator=torch.Generator().manual_seed(seed))
    return icrf_unroll(refiner, x0.clone(), features, v0, outer, inner)


def flow_state(logits: torch.Tensor, space: str) -> torch.Tensor:
    """ICRF's x0 from stage-1 logits: probabilities (``prob``) or the logits (``logit``)."""
    return torch.sigmoid(logits) if space == "prob" else logits


def flow_heat(x: torch.Tensor, space: str) -> torch.Tensor:
    """A heatmap in [0, 1] from an ICRF state: clipped (``prob``) or through the sigmoid."""
    return x.clamp(0.0, 1.0) if space == "prob" else torch.sigmoid(x)
