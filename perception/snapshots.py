"""Dataset frames of the states a task passes through: snapshots of oracle runs.

The random scenes of ``perception.dataset`` hold a fold line drawn across a flat object; a task's
own perception calls see what its motions made (a towel half folded by the robot's arms, a
sleeve laid in by a grasp that slipped a little, the next attempt's cloth). ``record(out, tree,
seeds, families)`` runs ``tree`` once per (seed, texture family) with the oracle's heatmaps and
the oracle VLM, and at every new camera frame a skill perceives writes the frame as the dataset
does (``perception.samples.frame_record``: crop around the camera-side mask, the GT of every
affordance in view, the RGB-D mask with the arms painted out), one scene ``.json`` per run
(resumable) and a ``manifest.json``; every frame is ``train`` (use tuning seeds and training
texture families only; the held-out splits stay those of the random scenes).

``answer="model"`` answers with the learned model instead and, with ``sheets``, saves per call
a PNG of RGB | GT | model (the diagnosis of a failing fold: is the map wrong, or the skill?).
"""

from __future__ import annotations

import io
import json
import shutil
import tempfile
import time
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
from tracer_bt.perception.dataset import HELD_OUT_FAMILIES

__all__ = ["TRAIN_FAMILIES", "SnapshotProvider", "record"]

#: The texture families the random scenes train on (dataset.HELD_OUT_FAMILIES excluded).
TRAIN_FAMILIES = ("solid", "stripes", "dots", "noise")
NAME = "snapshot"


class SnapshotProvider:
    """A perception provider that answers as ``answer`` and records every new frame."""

    def __init__(
        self, session, out: Path, spec, answer: str = "oracle", sheets: Path | None = None
    ):
        from tracer_bt.perception.oracle import OracleAffordance

        self.session, self.out, self.spec, self.sheets = session, Path(out), spec, sheets
        if answer == "oracle":
            self.inner = OracleAffordance(session)
        else:
            from tracer_bt.perception.provider import ModelAffordance

            self.inner = ModelAffordance(session)
        self.metas: list[dict] = []
        self._frame_id: int | None = None
        self._record: dict | None = None
        self.calls = 0

    def predict(self, frame, affordance: str, object_name: str | None = None) -> np.ndarray:
        """The inner provider's heatmap; the frame written once (its first affordance asked)."""
        from tracer_bt.perception.samples import frame_record, write_frame

        if self._frame_id != id(frame):
            self._frame_id = id(frame)
            full = self.session.robot.camera()  # same state, with the segmentation for the IoU
            rec = frame_record(self.session.world, self.session.robot, full, self.spec,
                               len(self.metas))  # fmt: skip
            self.metas.append(write_frame(self.out, self.spec, rec))
            self._record = rec
        heat = self.inner.predict(frame, affordance, object_name)
        if self.sheets is not None:
            self._sheet(frame, heat, affordance)
        self.calls += 1
        return heat

    def _sheet(self, frame, heat: np.ndarray, affordance: str) -> None:
        import cv2
        from tracer_bt.perception.evaluate import _tint
        from tracer_bt.perception.samples import GT_SIZE, crop

        rec = self._record
        box = tuple(rec["meta"]["box"])
        rgb = cv2.resize(rec["rgb"], (GT_SIZE, GT_SIZE), interpolation=cv2.INTER_LINEAR)
        gt = rec["heat"].get(affordance)
        gt = np.zeros((GT_SIZE, GT_SIZE)) if gt is None else gt / 255.0
        pred = crop(np.asarray(heat, np.float32), box, GT_SIZE)
        row = np.concatenate([rgb, _tint(rgb, gt), _tint(rgb, pred)], axis=1)
        label = f"{self.calls:02d} {affordance} (rgb | gt | model, peak {pred.max():.2f})"
        cv2.putText(row, label, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 1)
        self.sheets.mkdir(parents=True, exist_ok=True)
        path = self.sheets / f"{self.spec.object_name}_{self.spec.seed}_{self.calls:02d}.png"
        cv2.imwrite(str(path), row[..., ::-1])


def _scene_seed(run_seed: int, family: str) -> int:
    """A dataset scene id that no random scene uses (those count from plan seed x 100000)."""
    families = (*TRAIN_FAMILIES, *HELD_OUT_FAMILIES)
    return 9_000_000 + 100 * run_seed + (families.index(family) if family in families else 99)


def run_once(out: Path, tree: str, seed: int, family: str | None, answer: str = "oracle",
             sheets: Path | None = None, split: str = "train",
             extra: dict | None = None) -> dict:  # fmt: skip
    """One run of ``tree``: its frames' metas, ``passed`` (tree and measure) and the measure.

    ``extra``: the run's ``--set`` settings (``{"vlm_record": DIR}`` keeps the frames the oracle
    VLM was asked about as the vision backend's training states, from the same run).
    """
    from tracer_bt.perception.samples import SceneSpec

    from tracer_bt.launch import run_task
    from tracer_bt.providers import PERCEPTION, RunOptions
    from tracer_bt.result import measure_line

    made: list[SnapshotProvider] = []
    Path(out).mkdir(parents=True, exist_ok=True)  # a frame is written at the first call

    def factory(session):
        look = family or session.texture  # None: the seed's own texture
        spec = SceneSpec(session.object_name, _scene_seed(seed, look), look, look,
                         f"task:{tree}", split, False)  # fmt: skip
        made.append(SnapshotProvider(session, out, spec, answer, sheets))
        return made[-1]

    PERCEPTION.register(NAME, factory)
    tmp = Path(tempfile.mkdtemp(prefix="snapshot-"))
    try:
        result = run_task(
            tree, RunOptions(perception=NAME, vlm="oracle", seed=seed, texture=family,
                             run_dir=tmp / "run", extra=dict(extra or {})),
            stream=io.StringIO(), live=False,
        )  # fmt: skip
    finally:
        PERCEPTION.unregister(NAME)
        shutil.rmtree(tmp, ignore_errors=True)
    metas = made[0].metas if made else []
    measure = result.measure
    return {"metas": metas, "passed": result.exit_code == 0,
            "measure": measure_line(measure) if measure is not None else None}  # fmt: skip


def start_frame(out: Path, tree: str, seed: int, family: str, split: str = "train") -> dict:
    """The scene of ``tree`` at ``seed`` as its first skill sees it (no run): one frame's meta.

    For a task whose oracle run perceives once (a towel folds in one move) this is what the
    run would record, for a few seconds instead of the run's tens.
    """
    from tracer_bt.perception.samples import SceneSpec, frame_record, write_frame

    from tracer_bt.loader import load_tree
    from tracer_bt.providers import BACKENDS, RunOptions

    task = load_tree(tree).task
    session = BACKENDS.resolve("mujoco")(task, RunOptions(seed=seed, texture=family))
    try:
        spec = SceneSpec(session.object_name, _scene_seed(seed, family), family, family,
                         f"start:{tree}", split, False)  # fmt: skip
        rec = frame_record(session.world, session.robot, session.robot.camera(), spec, 0)
        return {"metas": [write_frame(out, spec, rec)], "passed": None}
    finally:
        session.close()


def record(
    out: str | Path, tree: str, seeds: Iterable[int], families: Sequence[str] = TRAIN_FAMILIES,
    *, per_seed: int = 1, start_only: bool = False, split: str = "train", quiet: bool = False,
) -> dict:  # fmt: skip
    """Oracle runs of ``tree`` as dataset frames in ``out``: per seed ``per_seed`` runs, the
    families taken in turn (seed ``s``, run ``j``: ``families[(s + j) % len(families)]``);
    ``start_only``: only each scene's first frame, without running the tree (:func:`start_frame`);
    ``split``: ``train`` (training families only) or ``test_texture`` (held-out families only:
    a check of the model on the task's own states in looks it never saw).
    """
    from tracer_bt.perception.dataset import write_manifest
    from tracer_bt.perception.progress import Progress

    if split not in ("train", "test_texture"):
        raise ValueError(f"split {split!r}: expected 'train' or 'test_texture'")
    for f in families:
        if (f in HELD_OUT_FAMILIES) != (split == "test_texture"):
            what = "held out (test_texture): not for training" if split == "train" else (
                "a training family: not for test_texture")  # fmt: skip
            raise ValueError(f"texture family {f!r} is {what}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = [(s, families[(s + j) % len(families)]) for s in seeds for j in range(per_seed)]
    bar = None if quiet else Progress(len(jobs), f"snapshots {tree}")
    start = time.monotonic()
    for seed, family in jobs:
        done = out / f"{tree}_{_scene_seed(seed, family)}.json"
        if not done.is_file():
            try:
                got = (start_frame if start_only else run_once)(
                    out, tree, seed, family, split=split
                )
            except Exception as e:  # one broken run does not stop the rest; it is listed
                got = {"metas": [{"error": f"{type(e).__name__}: {e}", "object_name": tree}]}
            done.write_text(json.dumps(got["metas"]), encoding="utf-8")
        if bar is not None:
            bar.update()
    return write_manifest(out, time.monotonic() - start)
