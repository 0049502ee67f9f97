"""End-to-end in the MuJoCo simulator: a tank top's straps and a dress's shoulders to the hem
with both arms at once.

A real ``tracer-bt run fold_sleeveless`` / ``fold_dress`` (cloth physics, Ruckig motions, GT
heatmaps, oracle VLM), marked slow and bounded by a tree-time timeout.
"""

import io
import json

import numpy as np
import pytest

pytest.importorskip("mujoco")

from tracer_bt.geometry import quat_to_matrix  # noqa: E402
from tracer_bt.launch import run_task  # noqa: E402
from tracer_bt.providers import RunOptions  # noqa: E402


@pytest.mark.slow
@pytest.mark.parametrize("task", ["fold_sleeveless", "fold_dress"])
def test_straps_or_shoulders_go_to_the_hem_with_both_arms_at_once(tmp_path, task):
    options = RunOptions(seed=1, run_dir=tmp_path / "run", timeout_s=90.0)
    result = run_task(task, options, stream=io.StringIO(), live=False)
    assert result.exit_code == 0, result.summary()
    # tuning seed 1, one arm after the other: the tank top 0.117 / IoU 0.82 after 3 re-dos, the
    # dress 0.081 / 0.804 in 4 actions (the second shoulder's pick missed: the first carry had
    # dragged the cloth away from it); both arms at once: the dress 0.037 / 0.943
    assert result.measure.detail["error"] < 0.1 and result.measure.detail["iou"] >= 0.8
    with (result.run_dir / "journal.jsonl").open() as f:
        recs = [json.loads(line) for line in f]
    plans = [r for r in recs if r.get("event") == "pick_place_plan"]
    final = [p for p in plans if p["pick"] == "grasp_shoulder"]
    assert len(final) == 1 and not final[0].get("sequential")  # met at the first try
    picks, lowers = final[0]["pick_world"], final[0]["poses"]["release"]
    gap = np.linalg.norm(np.subtract(picks["left"][:2], picks["right"][:2]))
    assert 0.06 < gap < 0.135  # at yaw 0 the 13 cm palms touched here (12.6 cm: refused)
    for arm in ("left", "right"):
        # palms turned along the carry: the TCP x axis along world y (yaw 90 degrees)
        grasp = quat_to_matrix(np.array(final[0]["poses"]["grasp"][arm]["quaternion"]))
        np.testing.assert_allclose(abs(grasp[1, 0]), 1.0, atol=1e-6)
        # each straight down its own column (table-plane y kept)
        assert abs(lowers[arm]["position"][1] - picks[arm][1]) < 0.02
        assert picks[arm][0] - lowers[arm]["position"][0] > 0.2
