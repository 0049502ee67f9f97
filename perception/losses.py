"""Stage 1's SCBR loss and stage 2's ICRF flow target (the paper's equations, section by section).

SCBR: L = L_sup + lambda_con(t) L_con + lambda_grad(t) L_grad with
- L_sup = BCE(P_img, G) + BCE(P_sem, G) (both streams supervised by the soft GT);
- L_con = (KL(P_img || P_sem) + KL(P_sem || P_img)) / 2, each pixel a Bernoulli, averaged over
  the map (``symmetric_kl``; ``form="spatial"``: each map as one sum-normalised distribution);
- L_grad = E over the map's pixels of (|Sobel_x P| M)^2 + (|Sobel_y P| M)^2, M the GT boundary
  band, P the probabilities of each stream. The expectation is over every pixel (M zero off the
  band), as the equation and the public code's ``torch.mean`` have it: averaging over the band's
  pixels only made the term about 1 / (band fraction) times stronger, and on soft GT maps its
  pull then moved the optimum of the whole loss off the GT (free logits started at the GT drift
  to KLD 0.09 from it, with 5 x the heat outside the GT's support; tests/perception);
- lambda(t) = c / (L_sup(t) + eps), L_sup detached (c_con 0.1, c_grad 0.05 as the public code):
  small while supervision dominates, growing as it is learned.

ICRF: x_t = (1 - t) x0 + t x1, v_tau = (1 - tau) v0 + tau (x1 - x0), a = (x1 - x0) - v0, with
x0 the stage-1 map and x1 the GT in the same space (logits, the GT's clamped to +-10; or
probabilities; or x0 plus one Fisher-scoring step towards the GT), v0 ~ 0.1 N(0, 1).
``map_kl``: KL(GT || P) over each map, an optional loss on ICRF's integrated output.
"""

from __future__ import annotations

import torch
from torch.nn import functional as F

__all__ = [
    "boundary_band",
    "flow_sample",
    "gradient_penalty",
    "map_kl",
    "scbr_loss",
    "symmetric_kl",
]

_SOBEL_X = torch.tensor([[-1.0, 0.0, 1.0], [-2.0, 0.0, 2.0], [-1.0, 0.0, 1.0]])[None, None] / 8


def boundary_band(gt: torch.Tensor, width: int = 2) -> torch.Tensor:
    """1 on the GT region's border (``gt > 0.5``, dilated minus eroded by ``width`` px), else 0."""
    region = (gt > 0.5).float()
    k = 2 * width + 1
    dilated = F.max_pool2d(region, k, 1, width)
    eroded = -F.max_pool2d(-region, k, 1, width)
    return dilated - eroded


def gradient_penalty(prob: torch.Tensor, band: torch.Tensor) -> torch.Tensor:
    """E[(|d/dx P| M)^2 + (|d/dy P| M)^2] with Sobel derivatives, over all pixels of the maps."""
    gx = F.conv2d(prob, _SOBEL_X.to(prob), padding=1)
    gy = F.conv2d(prob, _SOBEL_X.transpose(2, 3).to(prob), padding=1)
    return ((gx * band) ** 2 + (gy * band) ** 2).mean()


def symmetric_kl(
    p_logits: torch.Tensor, q_logits: torch.Tensor, form: str = "pixel"
) -> torch.Tensor:
    """Symmetric KL of two streams' maps (logits), mean over the batch.

    ``pixel``: each pixel a Bernoulli, KL(p || q) + KL(q || p) halved, averaged over the map's
    pixels (as the BCE it sits beside, and the public code's per-pixel mean); per pixel this is
    (p - q) (z_p - z_q) / 2 in probabilities p, q and logits z. ``spatial``: each map
    sum-normalised into one distribution over the pixels, the KL summed over them.
    """
    if form == "pixel":
        diff = torch.sigmoid(p_logits) - torch.sigmoid(q_logits)
        return (0.5 * diff * (p_logits - q_logits)).flatten(1).mean(1).mean()
    if form != "spatial":
        raise ValueError(f"symmetric_kl: form must be 'pixel' or 'spatial', got {form!r}")
    eps = 1e-8
    p = torch.sigmoid(p_logits).flatten(1)
    q = torch.sigmoid(q_logits).flatten(1)
    p = p / (p.sum(1, keepdim=True) + eps) + eps
    q = q / (q.sum(1, keepdim=True) + eps) + eps
    kl_pq = (p * (p / q).log()).sum(1)
    kl_qp = (q * (q / p).log()).sum(1)
    return (0.5 * (kl_pq + kl_qp)).mean()


def map_kl(gt: torch.Tensor, prob: torch.Tensor, eps: float = 1e-8) -> torch.Tensor:
    """KL(GT || P) of each (B, 1, H, W) map sum-normalised into one distribution, batch mean.

    The KLD metric's own form (without its min-max step) and the usual training loss of
    affordance grounding; zero exactly when P is the GT up to scale.
    """
    g = gt.flatten(1)
    p = prob.flatten(1)
    g = g / (g.sum(1, keepdim=True) + eps)
    p = p / (p.sum(1, keepdim=True) + eps)
    return (g * ((g + eps) / (p + eps)).log()).sum(1).mean()


def scbr_loss(
    p_img: torch.Tensor,
    p_sem: torch.Tensor,
    gt: torch.Tensor,
    *,
    scbr: bool = True,
    c_con: float = 0.1,
    c_grad: float = 0.05,
    eps: float = 1e-3,
    kl_form: str = "pixel",
) -> tuple[torch.Tensor, dict[str, float]]:
    """Stage-1 loss of both streams' logits against the soft GT; ``scbr=False``: L_sup only."""
    sup = F.binary_cross_entropy_with_logits(p_img, gt) + F.binary_cross_entropy_with_logits(
        p_sem, gt
    )
    parts = {"sup": float(sup.detach())}
    if not scbr:
        return sup, parts
    con = symmetric_kl(p_img, p_sem, kl_form)
    band = boundary_band(gt)
    grad = gradient_penalty(torch.sigmoid(p_img), band) + gradient_penalty(
        torch.sigmoid(p_sem), band
    )
    scale = 1.0 / (sup.detach() + eps)
    total = sup + c_con * scale * con + c_grad * scale * grad
    parts.update(con=float(con.detach()), grad=float(grad.detach()), lam=float(scale))
    return total, parts


def flow_sample(
    x0: torch.Tensor,
    gt: torch.Tensor,
    generator: torch.Generator | None = None,
    space: str = "logit",
    noise: float = 0.1,
    clamp: float = 10.0,
    tau_max: float = 1.0,
    keep: tuple[float, float] | None = None,
    newton_max: float = 4.0,
) -> tuple[torch.Tensor, ...]:
    """(v_tau, tau, x_t, t, target a) of one ICRF training draw; x0 the detached stage-1 map.

    ``space``: ``logit``, x0 the stage-1 logits and x1 the GT as logits clamped to [-clamp,
    clamp]; ``prob``, x0 the stage-1 probabilities and x1 the soft GT itself. ``noise``: the
    scale of v0 ~ N(0, 1). The clamp must sit below stage 1's own floor: at the public code's 5,
    sigmoid(-5) = 0.0067 on every background pixel made the target itself hold about a fifth of
    its heat outside the GT (ICRF learnt to raise the background to it); at 10 that is 0.2 %.
    ``tau_max``: tau is drawn from U[0, tau_max] (t from U[0, 1]).

    ``newton`` (logit states): x1 = x0 + (G - p0) / (p0 (1 - p0)), p0 = sigmoid(x0), the step
    clamped to +-``newton_max``: one Fisher-scoring step of the BCE from x0. Linear in G, so the
    MSE-optimal field moves x0 by that step on the GT's conditional mean, zero exactly where p0
    is it (BCE's calibrated optimum), whereas the mean of logit(GT) lies below the logit of the
    mean (what narrowed the refined maps). ``keep`` then leaves pixels past lo / hi on the GT's
    side where they are.

    ``keep`` (logit space; ``(lo, hi)``, e.g. (-7, 4)): x1 = logit(GT) clamped per pixel to
    [min(x0, lo), max(x0, hi)] instead of +-clamp: a pixel whose stage-1 logit is already below
    lo where the GT is 0 (sigmoid(-7) = 0.0009), or above hi where it is 1 (0.982), is its own
    target (x1 - x0 = 0); the others go to lo / hi. The GT's logits are +-inf at 0 and 1, so any
    x1 clamps them; a fixed clamp at 10 made pushing the invisible background from stage 1's
    -7 to -10 (and saturated cores to +10) about 9 of the target's mean square ~10, the error
    the refiner spent itself on; at 5 it raised the background (above).
    """
    if space == "prob":
        x1 = gt
    elif space == "newton":
        p0 = torch.sigmoid(x0)
        step = (gt - p0) / (p0 * (1 - p0)).clamp(min=1e-6)
        step = step.clamp(-newton_max, newton_max)
        if keep is not None:  # already far enough on the GT's side: its own target
            lo, hi = keep
            done = ((x0 <= lo) & (gt <= torch.sigmoid(torch.tensor(lo)))) | (
                (x0 >= hi) & (gt >= torch.sigmoid(torch.tensor(hi)))
            )
            step = torch.where(done, torch.zeros_like(step), step)
        x1 = x0 + step
    elif space == "logit" and keep is not None:
        z = torch.logit(gt.clamp(1e-6, 1 - 1e-6))
        lo, hi = keep
        x1 = torch.maximum(torch.minimum(z, x0.clamp(min=hi)), x0.clamp(max=lo))
    elif space == "logit":
        x1 = torch.logit(gt.clamp(1e-6, 1 - 1e-6)).clamp(-clamp, clamp)
    else:
        raise ValueError(f"flow_sample: space must be 'prob', 'logit' or 'newton', got {space!r}")
    b = x0.shape[0]
    t = torch.rand(b, generator=generator)
    tau = tau_max * torch.rand(b, generator=generator)
    v0 = noise * torch.randn(x0.shape, generator=generator)
    tt, tt_tau = t[:, None, None, None], tau[:, None, None, None]
    x_t = (1 - tt) * x0 + tt * x1
    v_tau = (1 - tt_tau) * v0 + tt_tau * (x1 - x0)
    return v_tau, tau, x_t, t, (x1 - x0) - v0
