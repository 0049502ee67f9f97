"""The process pool and Ray give the same table and the same episodes for the same seeds.

Ray runs as a one-machine instance this test starts and stops (127.0.0.1, no dashboard); the
test is skipped only where Ray cannot be imported (``pip install 'tracer-bt[ray]'``).
"""

from pathlib import Path

import pytest

from tracer_bt.bench import Texture, execute, plan, success_table
from tracer_bt.bench.executors import BenchInputError

DATA = Path(__file__).parent / "data"
TASKS = [(name, str(DATA / f"{name}.yaml")) for name in ("bench_reach", "bench_short")]
#: What must agree between executors (times and run folders do not).
VARYING = ("wall_time_s", "episode_wall_s", "run_dir")


def work(tmp_path, name):
    return plan(TASKS, [Texture("plaid", "plaid"), Texture("dots", "dots")], [("none", "none")],
                2, seed_base=11, backend="fake", runs_dir=tmp_path / name)  # fmt: skip


def outcomes(results):
    return [{k: v for k, v in vars(r).items() if k not in VARYING} for r in results]


@pytest.mark.slow
def test_process_pool_and_ray_give_the_same_table(tmp_path):
    ray = pytest.importorskip("ray")
    pool = execute(work(tmp_path, "pool"), executor="process", workers=2)
    ray.init(num_cpus=2, include_dashboard=False, _node_ip_address="127.0.0.1",
             log_to_driver=False)  # fmt: skip
    try:
        seen = []
        by_ray = execute(work(tmp_path, "ray"), executor="ray", workers=2, on_done=seen.append)
        assert ray.is_initialized()  # the caller's instance is left running
    finally:
        ray.shutdown()
    assert len(seen) == 8 and sorted(r.index for r in seen) == list(range(8))
    assert success_table(by_ray) == success_table(pool)
    assert outcomes(by_ray) == outcomes(pool)
    rows = {r["task"]: r["passed"] for r in success_table(pool)["rows"]}
    assert rows == {"bench_reach": 4, "bench_short": 0}
    assert len({r.seed for r in pool}) == 8  # a scene per task x texture x episode
    assert all(Path(r.run_dir).parent == tmp_path / "ray" for r in by_ray)


def test_unknown_executor_has_a_did_you_mean(tmp_path):
    with pytest.raises(BenchInputError, match="unknown executor 'rya'; did you mean 'ray'"):
        execute(work(tmp_path, "x"), executor="rya")
