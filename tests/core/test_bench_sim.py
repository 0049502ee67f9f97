"""A bench in the simulator: textures reach the scene, measures are recorded, a failed
episode's repeat command gives the same measure again.
"""

import json
import os
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tracer_bt.cli import main

pytest.importorskip("mujoco")
cv2 = pytest.importorskip("cv2")

IDLE = str(Path(__file__).parent / "data" / "bench_idle.yaml")


@pytest.mark.slow
def test_sim_bench_uses_each_texture_and_its_repeat_reproduces_the_measure(tmp_path, capsys):
    image = tmp_path / "cloth.png"
    cv2.imwrite(str(image), np.random.default_rng(0).integers(0, 255, (64, 64, 3), np.uint8))
    out = tmp_path / "b"
    args = ["bench", IDLE, "--texture", "plaid", str(image), "--episodes", "1", "--workers",
            "2", "--set", "settle_s=0.1", "--seed-base", "5", "--out", str(out)]  # fmt: skip
    assert main(args) == 1  # a towel left flat is not folded
    data = json.loads((out / "bench.json").read_text())
    plaid, own = data["episodes"]
    assert (plaid["texture"], plaid["texture_used"]) == ("plaid", "plaid")
    assert (own["texture"], own["texture_used"]) == ("file:cloth", str(image.resolve()))
    for e in (plaid, own):
        assert e["measure"] == "final_fold" and not e["passed"] and e["outcome"] == "failure"
        assert e["reason"].startswith("measure final_fold: error ")
        assert {"error", "iou"} <= set(e["figures"]) and e["object"] == "towel"
        header = json.loads((Path(e["run_dir"]) / "journal.jsonl").read_text().splitlines()[0])
        assert header["seed"] == e["seed"] and header["session"]["texture"] == e["texture_used"]
    assert [c["texture"] for c in data["table"]["cells"]] == ["plaid", "file:cloth"]
    words = shlex.split(plaid["repeat"])  # OMP_NUM_THREADS=1 tracer-bt run ...
    env = dict(w.split("=", 1) for w in words[: words.index("tracer-bt")])
    assert env == {"OMP_NUM_THREADS": "1"} or "OMP_NUM_THREADS" in os.environ
    args = [sys.executable, "-m", "tracer_bt", *words[words.index("tracer-bt") + 1 :]]
    again = subprocess.run([*args, "--run-dir", str(tmp_path / "again"), "-q"], env={
        **os.environ, **env}, capture_output=True, text=True, timeout=120)  # fmt: skip
    assert again.returncode == 1, again.stderr
    assert f"error {plaid['figures']['error']:.4g} < 0.1" in again.stdout


@pytest.mark.slow
def test_sim_bench_on_ray_gives_the_process_pools_episodes_to_the_last_digit(tmp_path, capsys):
    ray = pytest.importorskip("ray")
    args = ["bench", IDLE, "--texture", "dots", "--episodes", "2", "--workers", "2", "--set",
            "settle_s=0.2"]  # fmt: skip
    assert main([*args, "--out", str(tmp_path / "pool")]) == 1
    ray.init(num_cpus=2, include_dashboard=False, _node_ip_address="127.0.0.1",
             log_to_driver=False)  # fmt: skip
    try:
        assert main([*args, "--executor", "ray", "--out", str(tmp_path / "ray")]) == 1
    finally:
        ray.shutdown()
    pool, by_ray = (json.loads((tmp_path / d / "bench.json").read_text()) for d in ("pool", "ray"))
    assert by_ray["table"] == pool["table"]
    varying = ("wall_time_s", "episode_wall_s", "run_dir")
    same = [[{k: v for k, v in e.items() if k not in varying} for e in b["episodes"]]
            for b in (pool, by_ray)]  # fmt: skip
    assert same[0] == same[1]
    errors = [e["figures"]["error"] for e in pool["episodes"]]
    assert len(set(errors)) == 2  # two scenes, each reproduced exactly
