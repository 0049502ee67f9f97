"""The runner on the real MuJoCo backend: a timeout halts mid-motion and the arms come to rest."""

import io
import json

import pytest

pytest.importorskip("mujoco")

from tracer_bt.launch import run_task  # noqa: E402
from tracer_bt.providers import RunOptions  # noqa: E402


@pytest.mark.slow
def test_timeout_mid_fold_brakes_the_simulated_arms(tmp_path):
    options = RunOptions(seed=3, timeout_s=3.0, run_dir=tmp_path / "run")
    result = run_task("fold_towel", options, stream=io.StringIO(), live=False)
    assert result.outcome == "timeout" and result.exit_code == 1
    assert result.ticks == 150  # 3 s at 50 Hz
    records = [
        json.loads(line) for line in (result.run_dir / "journal.jsonl").read_text().splitlines()
    ]
    header = records[0]
    assert header["seed"] == 3 and header["session"]["seed"] == 3
    halt = next(r for r in records if r["type"] == "halt")
    assert halt["tick"] == 150
    skills = {n["name"] for n in header["structure"] if n["kind"] == "skill"}
    assert skills & set(halt["running"]), "the timeout should fall in the middle of a motion"
    stopped = next(r for r in records if r.get("event") == "robot_stopped")
    assert stopped["at_rest"] is True and stopped["brake_s"] < 1.0
    for name in ("before.png", "after.png"):
        assert (result.run_dir / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert records[-1]["type"] == "summary" and records[-1]["outcome"] == "timeout"
