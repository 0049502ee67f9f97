"""Training the affordance model: stage 1 (both streams, BCE or SCBR), then stage 2 (ICRF).

``train(data, out, config)`` writes ``out/last.pt`` every ``checkpoint_every`` steps and at each
stage's end (``resume=True`` continues from it: same steps, same data order, as the generator
state is saved too) and ``out/model.pt`` at the end: what the ``model`` provider loads.
Stage 2 trains the refiner on the stage-1 net's detached logits with the flow MSE; by default
the stage-1 net is frozen. ``stage2_joint`` trains it too, its stage-1 loss kept (the paper's
W_stage2: stage 2 loads W_stage1 and optimises with ICRF integrated); ``out_weight`` adds a
loss on ICRF's output itself, the BCE of the N x M integration (unrolled, with grad) against the
GT. The GT enters only the losses and the flow interpolants, never a module's input.
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch.nn import functional as F
from tracer_bt.perception.losses import flow_sample, map_kl, scbr_loss
from tracer_bt.perception.model import AffordanceNet, Refiner, flow_state, icrf_unroll
from tracer_bt.perception.progress import Progress
from tracer_bt.perception.trainset import Samples, load_samples

from tracer_bt.vocabulary import AFFORDANCES, OBJECT_NAMES

__all__ = ["TrainConfig", "build_models", "samples_regions", "save_model", "stage2_loss", "train"]


@dataclass(frozen=True)
class TrainConfig:
    """Steps, batch, learning rates and the stage-1 loss (``scbr`` False: BCE only)."""

    stage1_steps: int = 1500
    stage2_steps: int = 500
    batch: int = 8
    lr1: float = 2e-3
    lr2: float = 1e-3
    scbr: bool = True
    con_weight: float = 0.1  # c_con of lambda_con = c_con / (L_sup + eps)
    grad_weight: float = 0.05  # c_grad of lambda_grad
    kl_form: str = "pixel"  # L_con: per-pixel Bernoulli KL ("pixel") or over the map ("spatial")
    flow_space: str = "logit"  # ICRF's x0 / x1: logits ("logit") or probabilities ("prob")
    flow_noise: float = 0.1  # the scale of ICRF's v0 ~ N(0, 1)
    flow_clamp: float = 10.0  # x1 = logit(GT) clamped to +-this (logit space)
    flow_form: str = "accel"  # the refiner's output: a_theta ("accel") or u_theta ("exact")
    flow_keep: tuple[float, float] | None = None  # x1 per-pixel clamp [min(x0, lo), max(x0, hi)]
    stage2_joint: bool = False  # stage 2 also trains the stage-1 net, its stage-1 loss kept
    lr2_net: float = 5e-4  # the stage-1 net's learning rate in a joint stage 2
    flow_weight: float = 1.0  # the flow MSE's weight in stage 2
    out_weight: float = 0.0  # BCE(ICRF's N x M output, GT), backpropagated through the unroll
    out_kl: float = 0.0  # KL(GT || output) of the sum-normalised maps, beside that BCE
    out_icrf: tuple[int, int] = (2, 2)  # the N x M of that output (inference's default)
    x0_noise: float = 0.0  # stage 2: x0 plus a smooth random field of this std (logits)
    refiner_input: str = "features"  # the refiner's conditioning (icrf_crossfit.REFINER_INPUTS)
    crossfit_folds: int = 0  # > 0: stage 2 on out-of-fold maps of this many fold models
    crossfit_steps: int = 1000  # stage-1 steps of each fold model
    crossfit_mix: bool = False  # the refiner also sees the main net's own maps, half each
    seed: int = 0
    size: int = 64
    widths: tuple[int, ...] = (12, 24, 48, 64)
    checkpoint_every: int = 100
    threads: int = 1  # 2 threads on 2 busy shared cores ran 5-10x slower than 1


def build_models(config: TrainConfig) -> tuple[AffordanceNet, Refiner]:
    """Fresh stage-1 net and refiner for ``config``."""
    torch.manual_seed(config.seed)
    net = AffordanceNet(len(AFFORDANCES), len(OBJECT_NAMES), tuple(config.widths))
    from tracer_bt.perception.icrf_crossfit import condition_planes

    planes = condition_planes(config.refiner_input, config.widths[0])
    return net, Refiner(planes, form=config.flow_form)


def save_model(path: Path, net: AffordanceNet, refiner: Refiner, config: TrainConfig, **info):
    """The shipped checkpoint: weights (float16), vocabulary, config and training info."""
    half = {k: v.half() if v.is_floating_point() else v for k, v in net.state_dict().items()}
    ref = {k: v.half() for k, v in refiner.state_dict().items()}
    torch.save(
        {
            "net": half,
            "refiner": ref,
            "config": dataclasses.asdict(config),
            "affordances": list(AFFORDANCES),
            "objects": list(OBJECT_NAMES),
            "info": info,
        },
        path,
    )


def samples_regions(samples: Samples) -> dict[str, int]:
    """The GT's region count per "object/affordance" of ``samples`` (the post-steps use it)."""
    from tracer_bt.perception.postprocess import region_counts

    return region_counts([OBJECT_NAMES[o] for o in samples.obj],
                         [AFFORDANCES[a] for a in samples.affordance], samples.gt224)  # fmt: skip


def stage2_loss(
    net: AffordanceNet, refiner: Refiner, batch: tuple[torch.Tensor, ...], config: TrainConfig
) -> tuple[torch.Tensor, dict[str, float]]:
    """Stage 2's loss on one batch: the flow MSE, plus with ``stage2_joint`` the stage-1 loss on
    both streams, plus ``out_weight`` times the BCE of the integrated output.

    The MSE trains the refiner alone (x0 and the features detached): its target's mean square
    is ~1-20 against the BCE's ~0.1, and through the features it drove the stage-1 loss from
    0.11 to 0.3 within 100 joint steps. The output loss reaches the net through x0 and features.
    """
    image, mask, aff, obj, gt = batch
    with torch.set_grad_enabled(config.stage2_joint):
        p_img, p_sem, feats = net.streams(image, mask, aff, obj)
    fused = 0.5 * (p_img + p_sem)
    if config.x0_noise > 0:  # stage-1 maps of training images are cleaner than unseen ones
        fused = fused + config.x0_noise * smooth_noise(fused.shape)
    x0 = flow_state(fused, config.flow_space)
    loss, parts = refiner_loss(refiner, x0, gt, feats, config)
    if config.stage2_joint:
        sup, sup_parts = scbr_loss(
            p_img, p_sem, gt, scbr=config.scbr, c_con=config.con_weight,
            c_grad=config.grad_weight, kl_form=config.kl_form,
        )  # fmt: skip
        loss, parts["sup"] = loss + sup, sup_parts["sup"]
    return loss, parts


def refiner_loss(
    refiner: Refiner, x0: torch.Tensor, gt: torch.Tensor, cond: torch.Tensor, config: TrainConfig
) -> tuple[torch.Tensor, dict[str, float]]:
    """The refiner's loss on one batch of stage-1 states ``x0``: the flow MSE (x0 and the
    condition detached), plus ``out_weight`` / ``out_kl`` times the BCE / KL of the integrated
    output (``out_icrf``), which reaches x0 and ``cond`` (stage 2 and the cross-fitted refiner).
    """
    v, tau, x_t, t, target = flow_sample(
        x0.detach(), gt, space=config.flow_space, noise=config.flow_noise,
        clamp=config.flow_clamp, tau_max=Refiner.TAU_MAX if config.flow_form == "exact" else 1.0,
        keep=tuple(config.flow_keep) if config.flow_keep else None,
    )  # fmt: skip
    mse = torch.mean((refiner(v, tau, x_t, t, cond.detach()) - target) ** 2)
    loss, parts = config.flow_weight * mse, {"mse": float(mse.detach())}
    if config.out_weight > 0 or config.out_kl > 0:
        if config.flow_space == "prob":
            raise ValueError("an output loss needs flow_space 'logit' (it scores the logits)")
        v0 = config.flow_noise * torch.randn(x0.shape)
        out = icrf_unroll(refiner, x0, cond, v0, *config.out_icrf)
        bce = F.binary_cross_entropy_with_logits(out, gt)
        loss, parts["out"] = loss + config.out_weight * bce, float(bce.detach())
        if config.out_kl > 0:
            kl = map_kl(gt, torch.sigmoid(out))
            loss, parts["out_kl"] = loss + config.out_kl * kl, float(kl.detach())
    return loss, parts


def smooth_noise(shape: tuple[int, ...], scale: int = 8) -> torch.Tensor:
    """Unit-std random field varying over ~``scale`` px: N(0, 1) on a coarse grid, upsampled."""
    coarse = torch.randn(shape[0], shape[1], shape[2] // scale + 1, shape[3] // scale + 1)
    field = F.interpolate(coarse, shape[2:], mode="bicubic", align_corners=False)
    return field / field.flatten(1).std(1).clamp(min=1e-6)[:, None, None, None]


def _stage2_optimizer(net: AffordanceNet, refiner: Refiner, config: TrainConfig):
    groups = [{"params": refiner.parameters(), "lr": config.lr2, "base": config.lr2}]
    if config.stage2_joint:
        groups.append({"params": net.parameters(), "lr": config.lr2_net, "base": config.lr2_net})
    return torch.optim.Adam(groups)


def _lr(step: int, total: int, base: float) -> float:
    warm = max(1, total // 20)
    if step < warm:
        return base * (step + 1) / warm
    return base * 0.5 * (1 + np.cos(np.pi * (step - warm) / max(1, total - warm)))


def _state(net, refiner, opt, step, stage, rng, config, seconds) -> dict:
    return {
        "net": net.state_dict(),
        "refiner": refiner.state_dict(),
        "opt": opt.state_dict(),
        "step": step,
        "stage": stage,
        "rng": rng.bit_generator.state,
        "torch_rng": torch.get_rng_state(),
        "config": dataclasses.asdict(config),
        "seconds": seconds,
    }


def train(
    data: str | Path | list, out: str | Path, config: TrainConfig, *, resume: bool = False,
    quiet: bool = False, samples: Samples | None = None,
) -> dict:  # fmt: skip
    """Train both stages on the ``train`` split of ``data`` (one dataset folder or several); a
    summary dict (also summary.json).
    """
    torch.set_num_threads(config.threads)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    samples = samples or load_samples(data, ["train"], config.size)
    net, refiner = build_models(config)
    rng = np.random.default_rng(config.seed)
    stage, step, seconds = 1, 0, {"stage1": 0.0, "stage2": 0.0}
    opt = torch.optim.Adam(net.parameters(), lr=config.lr1)
    last = out / "last.pt"
    if resume and last.is_file():
        ck = torch.load(last, weights_only=False)
        net.load_state_dict(ck["net"])
        if ck["stage"] == 2:  # a stage-1 checkpoint's refiner is the seeded fresh one (whose
            refiner.load_state_dict(ck["refiner"])  # inputs a stage 2 may change: --crossfit)
        stage, step, seconds = ck["stage"], ck["step"], ck["seconds"]
        if stage == 2:
            opt = _stage2_optimizer(net, refiner, config)
        opt.load_state_dict(ck["opt"])
        rng.bit_generator.state = ck["rng"]
        torch.set_rng_state(ck["torch_rng"])
    log = []
    for s in (1, 2):
        if s < stage:
            continue
        total = config.stage1_steps if s == 1 else config.stage2_steps
        if s == 2 and config.crossfit_folds > 0 and total > 0:  # icrf_crossfit
            if stage == 1 or step < total:
                from tracer_bt.perception.icrf_crossfit import crossfit_stage2

                began = time.monotonic()
                refiner, cross = crossfit_stage2(samples, out, config, net=net, quiet=quiet)
                stage, step, seconds["stage2"] = 2, total, time.monotonic() - began  # wall
                opt = _stage2_optimizer(net, refiner, config)
                torch.save(_state(net, refiner, opt, step, 2, rng, config, seconds), last)
            continue
        if s == 2 and stage == 1:  # entering stage 2
            step, opt = 0, _stage2_optimizer(net, refiner, config)
        stage = s
        bar = None if quiet else Progress(total, f"stage {s}", done=step)
        net.train(s == 1 or config.stage2_joint)
        start = time.monotonic() - seconds[f"stage{s}"]
        while step < total:
            for group in opt.param_groups:
                group["lr"] = _lr(step, total, group.get("base", config.lr1))
            idx = rng.integers(len(samples), size=config.batch)
            batch = samples.batch(idx, rng)
            if s == 1:
                image, mask, aff, obj, gt = batch
                p_img, p_sem, _ = net.streams(image, mask, aff, obj)
                loss, parts = scbr_loss(
                    p_img, p_sem, gt, scbr=config.scbr, c_con=config.con_weight,
                    c_grad=config.grad_weight, kl_form=config.kl_form,
                )  # fmt: skip
            else:
                loss, parts = stage2_loss(net, refiner, batch, config)
            opt.zero_grad()
            loss.backward()
            opt.step()
            step += 1
            seconds[f"stage{s}"] = time.monotonic() - start
            if step % 20 == 0:
                log.append({"stage": s, "step": step, **parts})
            if bar:
                bar.update(**{k: v for k, v in parts.items() if k in ("sup", "mse", "out")})
            if step % config.checkpoint_every == 0 or step == total:
                torch.save(_state(net, refiner, opt, step, s, rng, config, seconds), last)
    summary = {
        "samples": len(samples),
        "frames": len(samples.meta),
        "seconds": {k: round(v, 1) for k, v in seconds.items()},
        "config": dataclasses.asdict(config),
        "log": log,
    }
    save_model(out / "model.pt", net, refiner, config, seconds=summary["seconds"],
               regions=samples_regions(samples))  # fmt: skip
    (out / "summary.json").write_text(json.dumps(summary, indent=1), encoding="utf-8")
    return summary
