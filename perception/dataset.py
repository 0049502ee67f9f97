"""A perception dataset on disk: planned scenes, rendered in parallel, with a manifest.

``build(out, n, workers=K)`` plans ``n`` scenes over the 15 objects (round robin), draws each
one's texture family, state and whether an arm reaches into view, assigns splits, renders them
(``perception.samples.render_scene``) in ``K`` processes with a progress bar and writes one
compressed ``.npz`` per frame, a ``.json`` per finished scene (a rerun of the same command
resumes after an interruption) and ``manifest.json``.

Splits: ``test_texture`` holds every scene whose texture family is held out (default plaid and
print, and every image file given with ``--texture``), whatever its seed; of the other scenes,
every ``1 / held_out_seed_fraction``-th scene (its seed) is ``test_seed``; the rest ``train``.
No texture family of ``test_texture`` and no seed of ``test_seed`` is ever seen in training.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from tracer_bt.perception.samples import STATES, SceneSpec, render_scene, write_frame

__all__ = [
    "HELD_OUT_FAMILIES",
    "build",
    "load_manifest",
    "load_frame",
    "plan",
    "write_manifest",
]

HELD_OUT_FAMILIES = ("plaid", "print")


def plan(
    n: int,
    *,
    seed: int = 0,
    textures: Sequence[str] = (),
    held_out_families: Sequence[str] = HELD_OUT_FAMILIES,
    held_out_seed_fraction: float = 0.15,
    objects: Sequence[str] | None = None,
    texture_only: bool = False,
) -> list[SceneSpec]:
    """The ``n`` scenes to render (deterministic in ``seed``); see the module doc for splits.

    ``texture_only``: draw textures from the image files ``textures`` alone (all held out).
    """
    from tracer_bt.robots.world import OBJECTS, TEXTURES

    objects = list(objects or sorted(OBJECTS))
    for name in objects:
        if name not in OBJECTS:
            from tracer_bt.errors import did_you_mean

            raise ValueError(f"unknown object {name!r} {did_you_mean(name, OBJECTS)}".strip())
    for t in textures:
        if not Path(t).is_file():
            raise ValueError(f"--texture {t!r}: no such image file")
    families = ([] if texture_only and textures else list(TEXTURES)) + [str(t) for t in textures]
    rng = np.random.default_rng(seed)
    every = max(2, int(round(1 / held_out_seed_fraction)))
    specs = []
    for i in range(n):
        texture = families[int(rng.integers(len(families)))]
        family = texture if texture in TEXTURES else "file:" + Path(texture).stem
        scene_seed = seed * 100_000 + i
        if texture in held_out_families or texture not in TEXTURES:
            split = "test_texture"
        elif i % every == every - 1:
            split = "test_seed"
        else:
            split = "train"
        specs.append(
            SceneSpec(
                objects[i % len(objects)],
                scene_seed,
                texture,
                family,
                STATES[int(rng.integers(len(STATES)))],
                split,
                bool(rng.random() < 0.5),
            )
        )
    return specs


def _render_to(args: tuple[SceneSpec, str]) -> list[dict]:
    spec, out = args
    done = Path(out) / f"{spec.object_name}_{spec.seed}.json"
    if done.is_file():  # rendered by an earlier, interrupted run: resume
        return json.loads(done.read_text(encoding="utf-8"))
    try:
        records = render_scene(spec)
    except Exception as e:  # one broken scene does not stop a long render; it is listed
        return [{"error": f"{type(e).__name__}: {e}", **{"object_name": spec.object_name}}]
    metas = [write_frame(out, spec, rec) for rec in records]
    done.write_text(json.dumps(metas), encoding="utf-8")
    return metas


def build(
    out: str | Path, n: int, *, workers: int = 1, seed: int = 0, textures: Sequence[str] = (),
    objects: Sequence[str] | None = None, quiet: bool = False, texture_only: bool = False,
) -> dict:  # fmt: skip
    """Render ``n`` planned scenes into ``out`` and write its ``manifest.json``; the manifest."""
    import multiprocessing as mp

    from tracer_bt.perception.progress import Progress

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    specs = plan(n, seed=seed, textures=textures, objects=objects, texture_only=texture_only)
    start = time.monotonic()
    frames, errors = [], []
    bar = None if quiet else Progress(len(specs), "dataset")
    jobs = [(s, str(out)) for s in specs]
    if workers > 1:
        with mp.get_context("spawn").Pool(workers) as pool:
            results = pool.imap_unordered(_render_to, jobs)
            for metas in results:
                _collect(metas, frames, errors, bar)
    else:
        for job in jobs:
            _collect(_render_to(job), frames, errors, bar)
    frames.sort(key=lambda m: m["file"])
    manifest = {
        "scenes": len(specs),
        "frames": len(frames),
        "samples": sum(len(m["affordances"]) for m in frames),
        "held_out_families": list(HELD_OUT_FAMILIES) + [f"file:{Path(t).stem}" for t in textures],
        "seconds": round(time.monotonic() - start, 1),
        "workers": workers,
        "splits": {
            s: sum(1 for m in frames if m["split"] == s)
            for s in ("train", "test_seed", "test_texture")
        },
        "errors": errors,
        "frames_list": frames,
    }
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1), encoding="utf-8")
    return manifest


def _collect(metas: list[dict], frames: list, errors: list, bar) -> None:
    for m in metas:
        (errors if "error" in m else frames).append(m)
    if bar is not None:
        bar.update(frames=len(frames))


def write_manifest(out: str | Path, seconds: float) -> dict:
    """``out/manifest.json`` over every scene ``.json`` in ``out`` (frames and failed scenes)."""
    out = Path(out)
    frames, errors = [], []
    for path in sorted(out.glob("*_*.json")):
        _collect(json.loads(path.read_text(encoding="utf-8")), frames, errors, None)
    frames.sort(key=lambda m: m["file"])
    manifest = {
        "scenes": len(list(out.glob("*_*.json"))),
        "frames": len(frames),
        "samples": sum(len(m["affordances"]) for m in frames),
        "seconds": round(seconds, 1),
        "splits": {
            s: sum(1 for m in frames if m["split"] == s) for s in {m["split"] for m in frames}
        },
        "errors": errors,
        "frames_list": frames,
    }
    (out / "manifest.json").write_text(json.dumps(manifest, indent=1), encoding="utf-8")
    return manifest


def load_manifest(root: str | Path) -> dict:
    """``root/manifest.json``; a clear error when ``root`` is not a dataset."""
    path = Path(root) / "manifest.json"
    if path.is_file():
        return json.loads(path.read_text(encoding="utf-8"))
    scenes = sorted(Path(root).glob("*_*.json"))  # a render still running or interrupted
    if not scenes:
        raise FileNotFoundError(f"{path}: no manifest (make one with `tracer-bt dataset --out`)")
    frames = [m for p in scenes for m in json.loads(p.read_text(encoding="utf-8"))]
    return {"scenes": len(scenes), "frames": len(frames), "frames_list": frames, "partial": True}


def load_frame(root: str | Path, meta: dict) -> dict[str, np.ndarray]:
    """The arrays of one manifest frame: rgb, cmask, gt_mask and ``heat_<affordance>``."""
    with np.load(Path(root) / meta["file"]) as z:
        return {k: z[k] for k in z.files}
