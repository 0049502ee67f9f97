r"""Train the vision backend's network on rendered scene states (the documented command).

    python -m tracer_bt.perception.vlm.vision_train --data data/vision/train \
        data/vision/phys_train data/vision/phys_train --heldout data/vision/heldout --steps 4000 \
        --widths 8 16 32 96 --unpainted --validate 5

trains on the folders of ``--data`` (``vision_data`` output, textures solid, stripes, dots,
noise; a folder named twice counts twice: the few gripper-carried folds of ``--physics``) and
reports accuracy on ``--heldout`` (textures plaid and print, other seeds, never seen in
training); docs/vlm.md has the commands that make the folders and the figures of the shipped
weights. Each head learns only from states where its topic applies, each answer weighed by its
rarity (``--balance``). Augmentation: the scene mirrored left to right (every object and label
is symmetric), shifted by up to two cells, heights scaled by 1 +- ``--jitter``; with
``--unpainted`` the states with a gripper in view count once more with it left in the mask.
``--validate K`` trains without the seeds s % K == K - 1 and scores them (all folders, then each
alone): settings are chosen there, never on ``--heldout``; ``--evaluate WEIGHTS`` scores given
weights on the same states and trains nothing (the comparison with the shipped weights). The
weights go to ``perception/weights/vision_vlm.pt`` with what they were trained on.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from tracer_bt.perception.vlm.vision_features import CHANNELS, GRID, N_SCALARS, VERSION
from tracer_bt.perception.vlm.vision_model import HEADS, WEIGHTS, WIDTHS, build_net
from tracer_bt.perception.vlm.vision_scores import evaluate, reports, yes_thresholds
from tracer_bt.perception.vlm.vision_tables import split, tables

__all__ = ["main", "save_weights", "set_thresholds", "train"]


def _targets(truths: list[dict]) -> dict[str, np.ndarray]:
    """Topic -> class index per state (-1 where the topic does not apply)."""
    return {
        t: np.array([classes.index(tr[t]) if tr.get(t) in classes else -1 for tr in truths])
        for t, classes in HEADS.items()
    }


def train(
    grids: np.ndarray,
    scalars: np.ndarray,
    truths: list[dict],
    *,
    steps: int = 1500,
    seed: int = 0,
    balance: float = 0.5,
    jitter: float = 0.1,
    widths: tuple[int, int, int, int] = WIDTHS,
    log=print,
):
    """Train a fresh network for ``steps`` batches of 64; returns it in eval mode.

    Args:
        grids: the maps (N, CHANNELS, GRID, GRID) of :func:`feature_table`.
        scalars: the global numbers (N, N_SCALARS).
        truths: per state, topic -> answer (None where the topic does not apply).
        steps: batches of 64 (rounded to whole epochs).
        seed: torch's and the batch order's seed.
        log: called with a line every tenth epoch.
        balance: each class's loss weight is (its share of the head's labels) ** -balance,
            normalised to a mean of 1 (0: no balancing; rare answers such as a folded hood
            otherwise count for little).
        jitter: heights scaled by a random factor in 1 +- jitter per batch (cloth thickness
            and settling differ between the kinematic folds and the carried ones).
        widths: the network's size (:data:`~tracer_bt.perception.vlm.vision_model.WIDTHS`).
    """
    import torch

    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    net = build_net(N_SCALARS, widths=tuple(widths))
    targets = {t: torch.as_tensor(v) for t, v in _targets(truths).items()}
    g_all, s_all = torch.as_tensor(grids), torch.as_tensor(scalars)
    n = len(grids)
    epochs = max(1, round(steps / -(-n // 64)))
    optimiser = torch.optim.Adam(net.parameters(), lr=3e-3, weight_decay=1e-4)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimiser, epochs)
    loss_fns = {t: _loss(targets[t], len(HEADS[t]), balance) for t in HEADS}
    for epoch in range(epochs):
        net.train()
        order = rng.permutation(n)
        total = 0.0
        for start in range(0, n, 64):
            idx = torch.as_tensor(order[start : start + 64])
            g = g_all[idx]
            if rng.random() < 0.5:
                g = torch.flip(g, dims=[3])  # mirror left-right (grid axis 2 is world y)
            g = torch.roll(
                g, shifts=(int(rng.integers(-2, 3)), int(rng.integers(-2, 3))), dims=(2, 3)
            )
            if jitter:
                g = g.clone()
                g[:, 1:3] *= float(rng.uniform(1 - jitter, 1 + jitter))
            out = net(g, s_all[idx])
            loss = sum(loss_fns[t](out[t], targets[t][idx]) for t in HEADS) / len(idx)
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            total += float(loss.detach()) * len(idx)
        schedule.step()
        if epoch % max(1, epochs // 10) == 0 or epoch == epochs - 1:
            log(f"epoch {epoch + 1:3d}  loss {total / n:.4f}")
    net.eval()
    return net


def _loss(target, classes: int, balance: float):
    """Cross-entropy over the states where the topic applies, classes weighted by rarity."""
    import torch

    counts = np.bincount(target[target >= 0].numpy(), minlength=classes).astype(float)
    weight = np.where(counts > 0, np.maximum(counts, 1.0) ** -balance, 0.0)
    weight *= (counts > 0).sum() / max(weight.sum(), 1e-12)
    return torch.nn.CrossEntropyLoss(
        weight=torch.as_tensor(weight, dtype=torch.float32), ignore_index=-1, reduction="sum"
    )


def save_weights(net, path: Path, widths: tuple[int, ...], meta: dict) -> None:
    """Write ``net`` as ``load_net`` reads it: float16 weights, heads, sizes, feature version."""
    import torch

    path.parent.mkdir(parents=True, exist_ok=True)
    state = {k: v.half() if v.is_floating_point() else v for k, v in net.state_dict().items()}
    torch.save(
        {
            "state": state,
            "heads": HEADS,
            "n_scalars": N_SCALARS,
            "channels": CHANNELS,
            "widths": list(widths),
            "grid": GRID,
            "features": VERSION,
            "meta": meta,
        },
        path,
    )


def set_thresholds(path: Path, thresholds: dict[str, float]) -> None:
    """Rewrite the weights at ``path`` with ``meta["yes_thresholds"]`` = ``thresholds`` (chosen
    on states these weights never saw; the network and the rest of the file are kept).
    """
    import torch

    saved = torch.load(path, map_location="cpu", weights_only=True)
    saved.setdefault("meta", {})["yes_thresholds"] = dict(thresholds)
    torch.save(saved, path)


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: train, report, save."""
    import torch

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--data", type=Path, nargs="+", required=True, help="folders of training states"
    )
    parser.add_argument("--heldout", type=Path, nargs="*", default=[], help="reported only")
    parser.add_argument("--out", type=Path, default=WEIGHTS, help="weights file")
    parser.add_argument("--steps", type=int, default=1500, help="batches of 64 (1500)")
    parser.add_argument(
        "--balance", type=float, default=0.5, help="class weight = share ** -balance (0.5)"
    )
    parser.add_argument("--jitter", type=float, default=0.1, help="height scale +- (0.1)")
    parser.add_argument(
        "--widths", type=int, nargs=4, default=list(WIDTHS), help="conv channels x3, hidden"
    )
    parser.add_argument("--seed", type=int, default=0, help="initialisation and batch order")
    parser.add_argument(
        "--unpainted",
        action="store_true",
        help="also train on states with a gripper in view left unpainted",
    )
    parser.add_argument(
        "--validate",
        type=int,
        default=0,
        metavar="K",
        help="leave the training seeds s %% K == K-1 out and score them (choosing settings)",
    )
    parser.add_argument(
        "--evaluate",
        type=Path,
        metavar="WEIGHTS",
        help="train nothing: score these weights on the same validation and held-out states",
    )
    parser.add_argument(
        "--yes-threshold",
        nargs="*",
        default=[],
        metavar="TOPIC=P",
        help='a yes / no topic answers "yes" only from P(yes) >= P (saved with the weights)',
    )
    parser.add_argument(
        "--write-thresholds",
        action="store_true",
        help="with --evaluate: store --yes-threshold in those weights (the network unchanged)",
    )
    args = parser.parse_args(argv)
    if args.write_thresholds and args.evaluate is None:
        parser.error("--write-thresholds goes with --evaluate WEIGHTS")
    try:
        thresholds = yes_thresholds(args.yes_threshold)
    except ValueError as exc:
        parser.error(str(exc))
    torch.set_num_threads(1)  # a tiny network: more threads only wait on each other
    start = time.perf_counter()
    grids, scalars, truths, metas = split(tables(args.data, args.unpainted), args.validate)[0]
    if args.evaluate is not None:
        from tracer_bt.perception.vlm.vision_model import load_net

        net, _, saved = load_net(args.evaluate)
        given = thresholds if args.yes_threshold else saved.get("yes_thresholds") or {}
        print(json.dumps(reports(net, args, given), indent=1))
        if args.write_thresholds:
            set_thresholds(args.evaluate, given)
            print(f"wrote yes_thresholds {given} into {args.evaluate}")
        return 0
    print(f"{len(grids)} training states ({time.perf_counter() - start:.0f} s features)")
    net = train(
        grids,
        scalars,
        truths,
        steps=args.steps,
        seed=args.seed,
        balance=args.balance,
        jitter=args.jitter,
        widths=tuple(args.widths),
    )
    report = {
        "train": evaluate(net, grids, scalars, truths, metas, thresholds),
        **reports(net, args, thresholds),
    }
    meta = {
        "states": len(grids),
        "textures": sorted({m["texture"] for m in metas}),
        "seeds": sorted({m["seed"] for m in metas}),
        "steps": args.steps,
        "balance": args.balance,
        "jitter": args.jitter,
        "unpainted": args.unpainted,
        "validate": args.validate,
        "yes_thresholds": thresholds,
        "report": report,
    }
    save_weights(net, args.out, tuple(args.widths), meta)
    print(json.dumps(report, indent=1))
    print(f"saved {args.out} ({args.out.stat().st_size / 1024:.0f} kB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
