"""The simulated session: scene from the seed, describe(), snapshot(), settings errors."""

import pytest

pytest.importorskip("mujoco")

from tracer_bt.robots.mujoco.session import open_sim  # noqa: E402

from tracer_bt.errors import RobotError  # noqa: E402
from tracer_bt.loader import TaskInfo  # noqa: E402
from tracer_bt.protocols import Session, World  # noqa: E402
from tracer_bt.providers import RunOptions  # noqa: E402

TOWEL = TaskInfo("fold_towel", "towel", "final_fold")


def test_same_seed_same_scene_and_a_drawn_seed_is_reported(tmp_path):
    a = open_sim(TOWEL, RunOptions(seed=7, extra={"settle_s": 0.0}))
    b = open_sim(TOWEL, RunOptions(seed=7, extra={"settle_s": 0.0}))
    c = open_sim(TOWEL, RunOptions(seed=None, extra={"settle_s": 0.0}))
    try:
        da, db, dc = a.describe(), b.describe(), c.describe()
        assert da == db and da["seed"] == 7 and da["object"] == "towel" and da["texture"]
        assert isinstance(dc["seed"], int)
        path = a.snapshot(tmp_path / "before.png")
        assert path.stat().st_size > 1000
        assert a.world.measure("final_fold").name == "final_fold"
        assert isinstance(a, Session) and isinstance(a.world, World)
        assert a.world.fact("category") == "towel"
    finally:
        for s in (a, b, c):
            s.close()


def test_settings_reach_the_world_and_bad_ones_are_named():
    s = open_sim(
        TOWEL,
        RunOptions(seed=1, extra={"settle_s": 0.0, "world": {"grasp": {"slip_probability": 1.0}}}),
    )
    try:
        assert s.world.options.grasp.slip_probability == 1.0
    finally:
        s.close()
    with pytest.raises(RobotError, match="did you mean 'slip_probability'"):
        open_sim(TOWEL, RunOptions(seed=1, extra={"world": {"grasp": {"slip_prob": 1}}}))
    with pytest.raises(RobotError, match="did you mean 'towel'"):
        open_sim(TOWEL, RunOptions(seed=1, extra={"object": "towl"}))
    with pytest.raises(RobotError, match="needs an object"):
        open_sim(TaskInfo("t", None, None), RunOptions(seed=1))
