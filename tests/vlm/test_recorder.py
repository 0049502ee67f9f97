"""States the robot makes: an oracle run with ``--set vlm_record=DIR`` keeps what it asked about."""

import io
import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from tracer_bt.geometry import Pose
from tracer_bt.protocols import CameraFrame, CameraIntrinsics, VLMQuery


class _World:
    """A world that states two facts and one measure (what ``truths`` reads)."""

    object_name = "towel"

    def __init__(self):
        self.built = SimpleNamespace(odef=SimpleNamespace(facts={"category": "towel"}))
        self.folded = "no"

    def measures(self):
        return {"final_fold": None}

    def fact(self, topic):
        return {"category": "towel", "final_fold": self.folded}.get(topic)


def _frame(height: float) -> CameraFrame:
    depth = np.full((480, 640), 1.0, np.float32)
    depth[200:280, 300:340] = height
    k = CameraIntrinsics(600.0, 600.0, 319.5, 239.5, 640, 480)
    return CameraFrame(np.zeros((480, 640, 3), np.uint8), depth, k, Pose.from_matrix(np.eye(4)))


def _session(tmp_path, world):
    options = SimpleNamespace(extra={"vlm_record": str(tmp_path / "rec")})
    return SimpleNamespace(world=world, seed=7, texture="dots", robot=None, options=options)


def test_each_new_observation_is_kept_once_with_every_truth(tmp_path):
    from tracer_bt.perception.vlm.oracle import OracleVLM
    from tracer_bt.perception.vlm.vision_data import load_states

    world = _World()
    vlm = OracleVLM(_session(tmp_path, world))
    assert vlm.needs_depth  # the ask node must send the RGB-D frame to be recorded
    first, second = _frame(0.98), _frame(0.95)
    for topic, frame in (("category", first), ("final_fold", first), ("final_fold", second)):
        query = VLMQuery("?", ("towel", "no", "yes"), topic, frame.rgb, {}, frame)
        if frame is second:
            world.folded = "yes"
        assert vlm.ask(query).answer == world.fact(topic)
    states = load_states(tmp_path / "rec")
    assert [m["step"] for _, _, m in states] == ["ask category 0", "ask final_fold 1"]
    assert [t["final_fold"] for _, t, _ in states] == ["no", "yes"]
    assert states[0][1]["category"] == "towel" and states[0][1]["hood"] is None
    frame, _, meta = states[1]
    assert frame.depth.shape == (120, 160)  # saved at the working width, as the backend sees it
    assert frame.intrinsics.fx == pytest.approx(150.0)
    assert float(frame.depth[60, 80]) == pytest.approx(0.95)
    assert (meta["object"], meta["seed"], meta["texture"]) == ("towel", 7, "dots")
    assert (tmp_path / "rec" / "towel-0007.npz").is_file()


def test_without_the_setting_the_oracle_records_nothing_and_reads_no_depth():
    from tracer_bt.perception.vlm.oracle import OracleVLM

    vlm = OracleVLM(SimpleNamespace(world=_World()))
    assert vlm.recorder is None and not getattr(vlm, "needs_depth", False)


@pytest.mark.slow
def test_an_oracle_run_records_the_frames_it_asked_about(tmp_path):
    pytest.importorskip("mujoco")
    from tracer_bt.perception.vlm.vision_data import load_states
    from tracer_bt.perception.vlm.vision_tables import feature_table

    from tracer_bt.launch import run_task
    from tracer_bt.providers import RunOptions

    rec = tmp_path / "rec"
    options = RunOptions(
        vlm="oracle", seed=1, texture="solid", run_dir=tmp_path / "run",
        extra={"vlm_record": str(rec)},
    )  # fmt: skip
    result = run_task("fold_towel", options, stream=io.StringIO(), live=False)
    with (Path(result.run_dir) / "journal.jsonl").open() as f:
        answers = [
            (r["key"], r["answer"])
            for r in map(json.loads, f)
            if r.get("type") == "event" and r.get("event") == "vlm_answer"
        ]
    states = load_states(rec)
    assert answers and 1 <= len(states) <= len(answers)
    # each state is labelled with what the oracle answered about that frame
    for _, truth, meta in states:
        topic = meta["step"].split()[1]
        assert (topic, truth[topic]) in answers
    assert states[0][1]["category"] == "towel"
    assert all(len(m["capsules"]) > 0 for _, _, m in states)  # the arms, painted out
    grids, _, _, _ = feature_table(rec)
    assert grids.shape[0] == len(states) and grids[:, 0].sum() > 0
