"""Cloth at rest sleeps (``robots.mujoco.rest`` on the fixture cell); a grasp wakes it."""

import mujoco
import numpy as np
import pytest
from tracer_bt.robots.mujoco.rest import SLEEP_TOLERANCE, ClothRest, cloth_vertices
from tracer_bt.robots.world.scripted import fold_step

from .conftest import build


@pytest.mark.slow
def test_folded_layers_sleep_at_rest_and_a_grasp_wakes_them():
    world, model, data = build("cloth_hat")
    model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_SLEEP  # as the cell
    rest = ClothRest(model, data, cloth_vertices(model), SLEEP_TOLERANCE)
    after_step = world.after_step

    def step_and_track():  # what MujocoRobot.step does after its hooks
        after_step()
        rest.update(any(world.holding(a) for a in ("left", "right")))

    world.after_step = step_and_track
    world.settle(None, 0.6)
    fold_step(world, "hood_folded")
    for _ in range(40):  # the folded hood creeps at 4-5 mm/s for about 2 s
        world.settle(None, 0.1)
        if rest.resting:
            break
    assert rest.resting and model.opt.sleep_tolerance == SLEEP_TOLERANCE  # the cell's: 0.001
    world.settle(None, 0.2)
    assert data.ntree_awake == 0  # asleep: its steps cost nothing
    before = world.positions().copy()
    fold_step(world, "cuffs_at_hem")  # the grasp wakes the cloth and the sleeves move
    moved = np.linalg.norm(world.positions() - before, axis=1)
    assert moved.max() > 0.1
