"""Cross-fitted ICRF stage 2: the refiner trained on stage-1 maps of held-out quality.

Why: a refiner fitted to the stage-1 net's maps of its own training images learns to correct
maps that are already close to their GT (train KLD ~0.5 against ~0.8 on held-out textures); on
held-out textures the maps it meets are worse in kind, and every ICRF form tried so far was
worse there than its own stage 1. Cross-fitting gives the refiner the errors stage 1 makes on
an appearance it has not seen: the training samples are split into K folds by texture family
(``family_folds``), K stage-1 models are trained, each without one fold (``train_fold_models``),
and each sample's x0 is the map of the model that never saw its family (``out_of_fold_logits``).

The K fold nets' decoder features are not the main net's (separately trained nets share no
feature space), so the refiner trained here is conditioned on inputs every net shares: its
camera mask (found from depth, blind to texture) and the stage-1 map x0 itself
(``REFINER_INPUTS``; ``mask`` = 2 planes). The checkpoint records it as
``config.refiner_input`` and ``Predictor`` feeds the same planes at inference. The flow (x_t,
v_tau, target a, the nested integration) is the paper's, unchanged (``losses.flow_sample``,
``model.icrf_unroll``); the GT enters only the losses and the interpolants.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import torch
from tracer_bt.perception.model import Refiner
from tracer_bt.perception.trainset import Samples

__all__ = [
    "REFINER_INPUTS",
    "condition_planes",
    "crossfit_stage2",
    "family_folds",
    "out_of_fold_logits",
    "refiner_condition",
    "train_fold_models",
    "train_refiner",
]

#: refiner conditioning -> planes: ``features`` the stage-1 decoder features (the default ICRF);
#: ``mask`` the camera mask and x0 / 10 (what any stage-1 net's output shares)
REFINER_INPUTS = ("features", "mask")


def condition_planes(kind: str, feature_channels: int) -> int:
    """How many planes the refiner's conditioning ``kind`` has (``feature_channels``: the
    stage-1 net's decoder width).
    """
    if kind not in REFINER_INPUTS:
        raise ValueError(f"refiner_input must be one of {', '.join(REFINER_INPUTS)}, got {kind!r}")
    return feature_channels if kind == "features" else 2


def refiner_condition(
    kind: str, features: torch.Tensor, mask: torch.Tensor, x0: torch.Tensor
) -> torch.Tensor:
    """The planes the refiner is conditioned on, for ``kind`` in ``REFINER_INPUTS``."""
    if kind == "features":
        return features
    if kind == "mask":
        return torch.cat([mask, x0 / 10.0], 1)
    raise ValueError(f"refiner_input must be one of {', '.join(REFINER_INPUTS)}, got {kind!r}")


def family_folds(samples: Samples, k: int = 2) -> list[np.ndarray]:
    """Sample indices of ``k`` folds, whole texture families each, balanced by sample count
    (largest family first into the smallest fold).
    """
    family = np.array([samples.meta[f]["family"] for f in samples.frame])
    names, counts = np.unique(family, return_counts=True)
    if len(names) < k:
        raise ValueError(f"family_folds: {k} folds need {k} texture families, got {names.tolist()}")
    folds: list[list[str]] = [[] for _ in range(k)]
    sizes = [0] * k
    for i in np.argsort(-counts, kind="stable"):
        j = int(np.argmin(sizes))
        folds[j].append(str(names[i]))
        sizes[j] += int(counts[i])
    return [np.flatnonzero(np.isin(family, f)) for f in folds]


def train_fold_models(
    samples: Samples, folds: list[np.ndarray], out: str | Path, config, *, quiet: bool = True
) -> list[Path]:
    """Train stage 1 (``config``'s loss and steps, no stage 2) once per fold on the samples of
    the other folds, into ``out/fold<i>/``; resumable (a finished fold is not retrained).
    """
    from tracer_bt.perception.train import train

    paths = []
    cfg = dataclasses.replace(config, stage2_steps=0)
    for i, held in enumerate(folds):
        where = Path(out) / f"fold{i}"
        if not (where / "model.pt").is_file():
            rest = np.setdiff1d(np.arange(len(samples)), held)
            train(None, where, cfg, resume=True, quiet=quiet, samples=samples.subset(rest))
        paths.append(where / "model.pt")
    return paths


@torch.no_grad()
def out_of_fold_logits(
    models: list, samples: Samples, folds: list[np.ndarray], batch: int = 64
) -> torch.Tensor:
    """(N, 1, S, S) fused stage-1 logits, each sample's from the model of its fold (the one
    trained without it); ``models`` are ``Predictor``s, one per fold.
    """
    from tracer_bt.perception.trainset import to_input

    x0 = torch.zeros(len(samples), 1, *samples.gt.shape[1:])
    for model, held in zip(models, folds, strict=True):
        for lo in range(0, len(held), batch):
            idx = held[lo : lo + batch]
            f = samples.frame[idx]
            image, mask = to_input(samples.rgb[f], samples.cmask[f])
            aff = torch.as_tensor(samples.affordance[idx]).long()
            obj = torch.as_tensor(samples.obj[idx]).long()
            p_img, p_sem, _ = model.net.streams(image, mask, aff, obj)
            x0[idx] = 0.5 * (p_img + p_sem)
    return x0


def train_refiner(
    samples: Samples, x0: torch.Tensor, config, steps: int, *, batch: int = 16,
    refiner_input: str = "mask", seed: int = 0,
) -> tuple[Refiner, dict]:  # fmt: skip
    """A refiner trained on the cached stage-1 logits ``x0`` (N, 1, S, S) of ``samples``:
    ``config``'s flow (space, form, keep, v0 noise) and loss weights (flow MSE, output BCE / KL
    of the ``out_icrf`` integration), Adam at ``lr2`` with the stage's warm-up and cosine,
    horizontal flips. Returns (refiner, summary).
    """
    from tracer_bt.perception.train import _lr, refiner_loss

    torch.set_num_threads(config.threads)
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    refiner = Refiner(condition_planes(refiner_input, config.widths[0]), form=config.flow_form)
    opt = torch.optim.Adam(refiner.parameters(), lr=config.lr2)
    gt_all = torch.from_numpy(samples.gt)[:, None]
    mask_all = torch.from_numpy(samples.cmask[samples.frame]).float()[:, None]
    log, start = [], time.process_time()
    for step in range(steps):
        for group in opt.param_groups:
            group["lr"] = _lr(step, steps, config.lr2)
        idx = torch.from_numpy(rng.integers(len(samples), size=batch))
        xb, gb, mb = x0[idx], gt_all[idx], mask_all[idx]
        flip = torch.from_numpy(rng.random(batch) < 0.5)[:, None, None, None]
        xb, gb, mb = (torch.where(flip, a.flip(-1), a) for a in (xb, gb, mb))
        cond = refiner_condition(refiner_input, None, mb, xb)
        loss, parts = refiner_loss(refiner, xb, gb, cond, config)
        opt.zero_grad()
        loss.backward()
        opt.step()
        if (step + 1) % 50 == 0:
            log.append({"step": step + 1, **{k: round(v, 4) for k, v in parts.items()}})
    summary = {"steps": steps, "cpu_s": round(time.process_time() - start, 1), "log": log}
    return refiner, summary


def crossfit_stage2(
    samples: Samples, out: str | Path, config, *, net=None, quiet: bool = True
) -> tuple[Refiner, dict]:
    """Stage 2 cross-fitted: ``config.crossfit_folds`` fold models of ``config.crossfit_steps``
    stage-1 steps each (into ``out/folds/``, resumable), their out-of-fold maps, and a refiner
    trained on them for ``config.stage2_steps`` steps (``config.refiner_input``; its steps
    skip the stage-1 pass, so it takes twice the stage-1 batch). ``config.crossfit_mix``: the
    main ``net``'s own maps of the same samples beside them, half each (out-of-fold maps of
    half-data fold nets are worse than the main net's held-out ones; the mix spans both).
    Returns (refiner, summary).
    """
    from tracer_bt.perception.predict import Predictor

    if config.refiner_input == "features":
        raise ValueError(
            "crossfit: the fold nets' decoder features are not the main net's; use "
            "refiner_input 'mask'"
        )
    start = time.process_time()
    folds = family_folds(samples, config.crossfit_folds)
    fold_config = dataclasses.replace(config, stage1_steps=config.crossfit_steps, crossfit_folds=0)
    paths = train_fold_models(samples, folds, Path(out) / "folds", fold_config, quiet=quiet)
    x0 = out_of_fold_logits([Predictor.load(p) for p in paths], samples, folds)
    train_samples = samples
    if config.crossfit_mix:
        if net is None:
            raise ValueError("crossfit_mix needs the main net")
        was_training = net.training
        own = out_of_fold_logits([SimpleNamespace(net=net.eval())], samples, [np.arange(len(x0))])
        net.train(was_training)
        train_samples = samples.subset(np.tile(np.arange(len(x0)), 2))
        x0 = torch.cat([x0, own])
    refiner, summary = train_refiner(
        train_samples, x0, config, config.stage2_steps, batch=2 * config.batch,
        refiner_input=config.refiner_input, seed=config.seed,
    )  # fmt: skip
    families = [sorted({samples.meta[f]["family"] for f in samples.frame[i]}) for i in folds]
    summary |= {"folds": families, "cpu_s_with_folds": round(time.process_time() - start, 1)}
    return refiner, summary
