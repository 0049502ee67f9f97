"""Rest sleep: a raised sleep tolerance only between handlings, and folded cloth then sleeps."""

import dataclasses

import mujoco
import numpy as np
import pytest
from tracer_bt.robots.world.rest_sleep import RestSleep
from tracer_bt.robots.world.scripted import fold_step

from .conftest import FLAT, build


class Clock:
    """Stands in for MjModel / MjData: the option it sets and the time it reads."""

    def __init__(self):
        self.opt = type("Opt", (), {"sleep_tolerance": 0.001})()
        self.time = 0.0


def test_the_tolerance_is_raised_only_after_the_delay_with_nothing_held():
    clock = Clock()
    rest = RestSleep(clock, clock, tolerance=0.02, delay_s=1.0)
    seen = []
    for t, holding in [(0.5, False), (1.0, False), (1.5, True), (2.0, False), (2.4, False),
                       (2.5, False), (3.0, False)]:  # fmt: skip
        clock.time = t
        seen.append(rest.update(holding))
    # the start counts as a handling: raised from t = 1.0; held at 1.5: the cell's again
    # until 1.0 s after it (2.5)
    assert seen == [0.001, 0.02, 0.001, 0.001, 0.001, 0.02, 0.02]
    assert clock.opt.sleep_tolerance == 0.02


def test_a_tolerance_below_the_cells_never_lowers_it_and_bad_values_are_refused():
    clock = Clock()
    clock.time = 5.0
    assert RestSleep(clock, clock, tolerance=1e-4, delay_s=0.0).update(False) == 0.001
    with pytest.raises(ValueError, match="tolerance > 0 and delay_s >= 0"):
        RestSleep(clock, clock, tolerance=0.0, delay_s=1.0)


def _folded_hoodie(tolerance):
    options = dataclasses.replace(FLAT, rest_sleep_tolerance=tolerance, rest_sleep_delay_s=0.5)
    world, model, data = build("cloth_hat", options=options)
    model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_SLEEP  # as the cell
    world.settle(None, 0.6)
    fold_step(world, "hood_folded")
    world.settle(None, 1.2)
    return world, model, data


@pytest.mark.slow
def test_folded_layers_sleep_between_handlings_and_a_grasp_wakes_them():
    _, _, awake = _folded_hoodie(0.0)
    assert awake.ntree_awake > 0  # the cell's tolerance: folded layers jitter above it
    world, model, data = _folded_hoodie(0.02)
    assert data.ntree_awake == 0  # asleep: its steps cost nothing
    before = world.positions().copy()
    fold_step(world, "cuffs_at_hem")  # the grasp wakes the cloth and the sleeves move
    moved = np.linalg.norm(world.positions() - before, axis=1)
    assert moved.max() > 0.1
