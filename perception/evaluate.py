"""Scoring heatmaps on a dataset split: the five metrics per object, affordance and texture
family, for each variant of the ablation, with overlay images.

A variant is a function (Samples, indices) -> heatmaps (k, S, S). ``variants(...)`` builds the
ablation's: ``bce`` (BCE-only model), ``bce+orb`` (the same with OS-AGDO's ORB prior),
``scbr`` (SCBR model, stage 1), ``scbr+icrf`` (with the refiner, N x M) and ``distance`` (the
classical distance-transform peak); with ``post`` each model variant also ``... +post``, the
same maps after ``perception.postprocess`` (what the provider hands the skills). Metrics are
computed at 224 against the 224 GT; overflow is against the simulator's object mask (scoring
only).
"""

from __future__ import annotations

import time
from collections import defaultdict
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np
from tracer_bt.perception.baselines import apply_orb_prior, distance_peak, orb_prior
from tracer_bt.perception.metrics import fragmentation, metrics
from tracer_bt.perception.postprocess import postprocess
from tracer_bt.perception.predict import Predictor
from tracer_bt.perception.trainset import Samples

from tracer_bt.vocabulary import AFFORDANCES, OBJECT_NAMES

__all__ = ["Variant", "evaluate", "model_variant", "overlays", "variants"]

Variant = Callable[[Samples, np.ndarray], np.ndarray]
KEYS = ("kld", "sim", "nss", "overflow", "fragmentation", "extra_regions", "zone_fragmentation")


def model_variant(
    predictor: Predictor,
    icrf: tuple[int, int] | None,
    orb: bool = False,
    stream: str = "fused",
    noise: float | None = None,
    post: bool = False,
) -> Variant:
    """A variant running ``predictor`` (ICRF ``icrf``; ``orb``: times (1 + ORB prior); ``post``:
    then the post-steps, gate and main regions, as the provider applies them).
    """

    def run(s: Samples, idx: np.ndarray) -> np.ndarray:
        f = s.frame[idx]
        out = predictor.heatmaps(
            s.rgb[f], s.cmask[f], s.affordance[idx], s.obj[idx], icrf, stream=stream, noise=noise
        )
        if orb:
            out = np.stack([apply_orb_prior(p, orb_prior(s.rgb[j])) for p, j in zip(out, f)])
        if post:
            want = predictor.expected(s.affordance[idx], s.obj[idx])
            out = np.stack([postprocess(p, s.cmask[j], expected=w)
                            for p, j, w in zip(out, f, want)])  # fmt: skip
        return out

    return run


def _distance(s: Samples, idx: np.ndarray) -> np.ndarray:
    return np.stack([distance_peak(s.cmask[s.frame[i]]) for i in idx])


def variants(
    bce: Predictor | None, scbr: Predictor | None, icrf: tuple[int, int] = (2, 2),
    post: bool = True,
) -> dict[str, Variant]:  # fmt: skip
    """The ablation's variants for the checkpoints given (None: that model's rows are left out);
    ``post``: each model variant twice, without and with the post-steps.
    """
    specs: dict[str, tuple] = {}
    if bce is not None:
        specs["bce"] = (bce, None, False)
        specs["bce+orb"] = (bce, None, True)
    if scbr is not None:
        specs["scbr"] = (scbr, None, False)
        specs[f"scbr+icrf {icrf[0]}x{icrf[1]}"] = (scbr, icrf, False)
    out: dict[str, Variant] = {}
    for name, (p, steps, orb) in specs.items():
        out[name] = model_variant(p, steps, orb=orb)
    for name, (p, steps, orb) in specs.items() if post else ():
        out[f"{name} +post"] = model_variant(p, steps, orb=orb, post=True)
    out["distance"] = _distance
    return out


def _mean(rows: list[dict]) -> dict:
    return {k: round(float(np.mean([r[k] for r in rows])), 4) for k in KEYS} | {"n": len(rows)}


def evaluate(samples: Samples, runs: Mapping[str, Variant], batch: int = 32, progress=None) -> dict:
    """Per variant: overall means, per object / affordance / texture family, ms per sample.

    Beside the five metrics, ``extra_regions``: the regions a map has beyond its GT's own
    (max(0, fragmentation(pred) - fragmentation(GT)), the same cut), since the GT of a paired
    affordance (two corners, two sleeves) has two; ``gt_fragmentation``: the GT's own mean;
    ``zone_fragmentation``: regions per GT zone (``metrics.zone_fragmentation``; the GT's 1.0).
    """
    gt_regions = [float(fragmentation(g)) for g in samples.gt224]
    result = {}
    for name, run in runs.items():
        rows, keys = [], []
        start = time.perf_counter()
        for lo in range(0, len(samples), batch):
            idx = np.arange(lo, min(lo + batch, len(samples)))
            for i, pred in zip(idx, run(samples, idx)):
                m = metrics(pred, samples.gt224[i], samples.gt_mask[samples.frame[i]])
                m["extra_regions"] = max(0.0, m["fragmentation"] - gt_regions[i])
                rows.append(m)
                meta = samples.meta[samples.frame[i]]
                keys.append((OBJECT_NAMES[samples.obj[i]], AFFORDANCES[samples.affordance[i]],
                             meta["family"]))  # fmt: skip
            if progress:
                progress(name, len(rows), len(samples))
        ms = 1000 * (time.perf_counter() - start) / max(len(rows), 1)
        groups: dict[str, dict] = {}
        for g, label in enumerate(("object", "affordance", "family")):
            by = defaultdict(list)
            for r, k in zip(rows, keys):
                by[k[g]].append(r)
            groups[label] = {k: _mean(v) for k, v in sorted(by.items())}
        result[name] = {
            "mean": _mean(rows), "ms_per_sample_with_metrics": round(ms, 2),
            "gt_fragmentation": round(float(np.mean(gt_regions)), 4), **groups,
        }  # fmt: skip
    return result


def _tint(rgb: np.ndarray, heat: np.ndarray) -> np.ndarray:
    """``heat`` (min-max normalised) in red over ``rgb`` (224, 224, 3)."""
    import cv2

    h = cv2.resize(heat.astype(np.float32), (224, 224))
    h = (h - h.min()) / (h.max() - h.min() + 1e-10)
    img = rgb.astype(np.float32) * (1 - 0.6 * h[..., None])
    img[..., 0] += 255 * 0.6 * h
    return img.clip(0, 255).astype(np.uint8)


def overlays(
    samples: Samples, runs: Mapping[str, Variant], out: str | Path, count: int = 8, seed: int = 0
) -> list[Path]:
    """PNG sheets: per sample a row of RGB | GT | each variant (heat in red over the image)."""
    import cv2

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    idx = np.random.default_rng(seed).choice(len(samples), min(count, len(samples)), replace=False)
    preds = {name: run(samples, idx) for name, run in runs.items()}
    rows = []
    for k, i in enumerate(idx):
        rgb = cv2.resize(samples.rgb[samples.frame[i]], (224, 224), interpolation=cv2.INTER_LINEAR)

        cells = [rgb, _tint(rgb, samples.gt224[i] / 255.0)]
        cells += [_tint(rgb, preds[n][k]) for n in runs]
        row = np.concatenate(cells, axis=1)
        label = f"{OBJECT_NAMES[samples.obj[i]]} {AFFORDANCES[samples.affordance[i]]}"
        cv2.putText(row, label, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 1)
        rows.append(row)
    header = np.zeros((18, rows[0].shape[1], 3), np.uint8)
    for c, name in enumerate(["rgb", "gt", *runs]):
        cv2.putText(header, name, (4 + 224 * c, 13), cv2.FONT_HERSHEY_SIMPLEX, 0.45,
                    (255, 255, 255), 1)  # fmt: skip
    path = out / "overlays.png"
    cv2.imwrite(str(path), np.concatenate([header, *rows], axis=0)[..., ::-1])
    return [path]
