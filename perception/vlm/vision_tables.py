"""Feature tables of saved scene states (``vision_data`` folders): cached, joined, split.

Training and scoring read the height maps of thousands of saved states; computing them
(mask, deprojection, binning) is most of the cost, so each folder's table is kept beside it
(``features.npz``) and rebuilt when its files or the feature version change.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from tracer_bt.perception.vlm.vision_features import VERSION, features

__all__ = ["GRIPPER_RADIUS", "feature_table", "gripper_capsules", "split", "tables"]

GRIPPER_RADIUS = 0.045  # [m] the mocap gripper box, painted out of the mask like an arm


def gripper_capsules(meta: dict) -> list:
    """Capsules of the test cell's mocap grippers that are in view (the robot knows them)."""
    out = []
    for pos in (meta.get("grippers") or {}).values():
        p = np.asarray(pos, float)
        if p[2] < 1.0:  # parked ones are above and behind the camera
            out.append((p, p + [0, 0, 0.06], GRIPPER_RADIUS))
    return out


def feature_table(
    folder: Path, paint_grippers: bool = True
) -> tuple[np.ndarray, np.ndarray, list[dict], list[dict]]:
    """(grids (N, 3, G, G), scalars (N, S), truths, metas) of a data folder, cached beside it.

    ``paint_grippers`` False leaves the mocap grippers in the mask, as an ask without a robot
    (``eval-cot``, a backend that knows no arm) sees them. The robot's arms of states recorded
    in a run (``capsules``) are always painted out, as the run painted them.
    """
    from tracer_bt.perception.vlm.vision_data import load_states

    cache = folder / ("features.npz" if paint_grippers else "features_unpainted.npz")
    files = [VERSION, *sorted(p.name for p in folder.glob("*-*.npz") if p.name[:8] != "features")]
    if cache.exists():
        z = np.load(cache)
        if json.loads(str(z["files"])) == files:
            return z["grids"], z["scalars"], json.loads(str(z["truth"])), json.loads(str(z["meta"]))
    grids, scalars, truths, metas = [], [], [], []
    for frame, truth, meta in load_states(folder):
        arms = [(np.asarray(a), np.asarray(b), r) for a, b, r in meta.get("capsules", ())]
        f = features(frame, (gripper_capsules(meta) if paint_grippers else []) + arms)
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


def tables(
    folders: Sequence[Path], unpainted: bool = False
) -> tuple[np.ndarray, np.ndarray, list, list]:
    """The folders' feature tables joined; ``unpainted`` adds, for every state with a gripper
    in view, its features with the gripper left in the mask (a robot's arm model is never
    exact, and an ask without one paints nothing out).
    """
    parts = [feature_table(f) for f in folders]
    if unpainted:
        for f in folders:
            g, s, t, m = feature_table(f, paint_grippers=False)
            keep = [i for i, meta in enumerate(m) if gripper_capsules(meta)]
            parts.append((g[keep], s[keep], [t[i] for i in keep], [m[i] for i in keep]))
    return (
        np.concatenate([p[0] for p in parts]),
        np.concatenate([p[1] for p in parts]),
        [t for p in parts for t in p[2]],
        [m for p in parts for m in p[3]],
    )


def split(table: tuple, every: int) -> tuple[tuple, tuple]:
    """(training, validation) parts of a table: validation is the seeds s with
    ``s % every == every - 1`` (every scene state of those seeds; ``every`` 0: none).
    """
    g, s, t, m = table
    val = np.array([every > 0 and m_["seed"] % every == every - 1 for m_ in m], bool)

    def part(mask: np.ndarray) -> tuple:
        idx = np.flatnonzero(mask)
        return g[idx], s[idx], [t[i] for i in idx], [m[i] for i in idx]

    return part(~val), part(val)
