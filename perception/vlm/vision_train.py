r"""Train the vision backend's network on rendered scene states (the documented command).

    python -m tracer_bt.perception.vlm.vision_data --out data/vision/train --seeds 100:140 \
        --textures solid stripes dots noise
    python -m tracer_bt.perception.vlm.vision_data --out data/vision/heldout --seeds 2000:2012 \
        --textures plaid print
    python -m tracer_bt.perception.vlm.vision_train --data data/vision/train \
        --heldout data/vision/heldout --steps 4500

trains on the first folder (textures solid, stripes, dots, noise) and reports accuracy on the
second (textures plaid and print, other seeds, never seen in training); docs/vlm.md has the
figures of the shipped weights.
Each head learns only from states where its topic applies. Augmentation: the scene mirrored
left to right (every object and label is symmetric) and shifted by up to two cells. The
weights go to ``perception/weights/vision_vlm.pt`` with what they were trained on.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from tracer_bt.perception.vlm.vision_features import CHANNELS, N_SCALARS, VERSION, features
from tracer_bt.perception.vlm.vision_model import HEADS, WEIGHTS, build_net

__all__ = ["feature_table", "gripper_capsules", "main", "predict", "train"]

GRIPPER_RADIUS = 0.045  # [m] the mocap gripper box, painted out of the mask like an arm


def gripper_capsules(meta: dict) -> list:
    """Capsules of the test cell's mocap grippers that are in view (the robot knows them)."""
    out = []
    for pos in (meta.get("grippers") or {}).values():
        p = np.asarray(pos, float)
        if p[2] < 1.0:  # parked ones are above and behind the camera
            out.append((p, p + [0, 0, 0.06], GRIPPER_RADIUS))
    return out


def feature_table(folder: Path) -> tuple[np.ndarray, np.ndarray, list[dict], list[dict]]:
    """(grids (N, 3, G, G), scalars (N, S), truths, metas) of a data folder, cached beside it."""
    from tracer_bt.perception.vlm.vision_data import load_states

    cache = folder / "features.npz"
    files = [VERSION, *sorted(p.name for p in folder.glob("*-*.npz"))]
    if cache.exists():
        z = np.load(cache)
        if json.loads(str(z["files"])) == files:
            return z["grids"], z["scalars"], json.loads(str(z["truth"])), json.loads(str(z["meta"]))
    grids, scalars, truths, metas = [], [], [], []
    for frame, truth, meta in load_states(folder):
        f = features(frame, gripper_capsules(meta))
        grids.append(f.grid)
        scalars.append(f.scalars)
        truths.append(truth)
        metas.append(meta)
    g, s = np.stack(grids), np.stack(scalars)
    np.savez_compressed(
        cache,
        grids=g,
        scalars=s,
        truth=json.dumps(truths),
        meta=json.dumps(metas),
        files=json.dumps(files),
    )
    return g, s, truths, metas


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
    log=print,
):
    """Train a fresh network for ``steps`` batches of 64; returns it in eval mode."""
    import torch

    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    net = build_net(N_SCALARS)
    targets = {t: torch.as_tensor(v) for t, v in _targets(truths).items()}
    g_all, s_all = torch.as_tensor(grids), torch.as_tensor(scalars)
    n = len(grids)
    epochs = max(1, round(steps / -(-n // 64)))
    optimiser = torch.optim.Adam(net.parameters(), lr=3e-3, weight_decay=1e-4)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimiser, epochs)
    loss_fn = torch.nn.CrossEntropyLoss(ignore_index=-1, reduction="sum")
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
            out = net(g, s_all[idx])
            loss = sum(loss_fn(out[t], targets[t][idx]) for t in HEADS) / len(idx)
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            total += float(loss.detach()) * len(idx)
        schedule.step()
        if epoch % max(1, epochs // 10) == 0 or epoch == epochs - 1:
            log(f"epoch {epoch + 1:3d}  loss {total / n:.4f}")
    net.eval()
    return net


def predict(net, grids: np.ndarray, scalars: np.ndarray) -> list[dict[str, dict[str, float]]]:
    """Per state: topic -> {answer: probability}."""
    import torch

    with torch.no_grad():
        out = net(torch.as_tensor(grids), torch.as_tensor(scalars))
    probs = {t: torch.softmax(v, dim=1).numpy() for t, v in out.items()}
    return [
        {t: dict(zip(HEADS[t], map(float, probs[t][i]))) for t in HEADS} for i in range(len(grids))
    ]


def _evaluate(net, grids, scalars, truths) -> dict:
    from tracer_bt.perception.vlm.cot_eval import score, tree_questions

    layers = {t: q.layer for t, q in tree_questions().items()}
    answers = []
    for p in predict(net, grids, scalars):
        answers.append({t: max(d, key=d.get) for t, d in p.items()})
    return score(zip(truths, answers), layers).accuracy()


def _tables(folders: Sequence[Path]) -> tuple[np.ndarray, np.ndarray, list, list]:
    parts = [feature_table(f) for f in folders]
    return (
        np.concatenate([p[0] for p in parts]),
        np.concatenate([p[1] for p in parts]),
        [t for p in parts for t in p[2]],
        [m for p in parts for m in p[3]],
    )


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
    args = parser.parse_args(argv)
    torch.set_num_threads(1)  # a tiny network: more threads only wait on each other
    start = time.perf_counter()
    grids, scalars, truths, metas = _tables(args.data)
    print(f"{len(grids)} training states ({time.perf_counter() - start:.0f} s features)")
    net = train(grids, scalars, truths, steps=args.steps)
    report = {"train": _evaluate(net, grids, scalars, truths)}
    if args.heldout:
        hg, hs, ht, _ = _tables(args.heldout)
        report["heldout"] = _evaluate(net, hg, hs, ht)
    meta = {
        "states": len(grids),
        "textures": sorted({m["texture"] for m in metas}),
        "seeds": sorted({m["seed"] for m in metas}),
        "steps": args.steps,
        "report": report,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    state = {k: v.half() if v.is_floating_point() else v for k, v in net.state_dict().items()}
    torch.save(
        {
            "state": state,
            "heads": HEADS,
            "n_scalars": N_SCALARS,
            "channels": CHANNELS,
            "meta": meta,
        },
        args.out,
    )
    print(json.dumps(report, indent=1))
    print(f"saved {args.out} ({args.out.stat().st_size / 1024:.0f} kB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
