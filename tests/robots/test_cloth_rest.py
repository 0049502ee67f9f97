"""ClothRest: when the simulated cloth counts as at rest, and the sleep tolerance it switches."""

import types

import numpy as np
import pytest
from tracer_bt.robots.mujoco.rest import REST_HOLD_S, REST_SPEED, SLEEP_TOLERANCE, ClothRest

DT = 0.004


def make(n=100, sleep=SLEEP_TOLERANCE):
    model = types.SimpleNamespace(opt=types.SimpleNamespace(sleep_tolerance=0.001))
    data = types.SimpleNamespace(qvel=np.zeros(3 * n), time=0.0)
    dofs = np.arange(3 * n).reshape(n, 3)
    return ClothRest(model, data, dofs, sleep), model, data


def run(rest, data, seconds, gripping=False):
    for _ in range(int(round(seconds / DT))):
        data.time += DT
        rest.update(gripping)


def test_rest_needs_the_hold_time_under_the_speed_and_raises_the_tolerance_then():
    rest, model, data = make()
    data.qvel[0::3] = 3 * REST_SPEED  # a layer sinking (x speed per vertex)
    run(rest, data, 1.0)
    assert not rest.resting and model.opt.sleep_tolerance == 0.001
    data.qvel[0::3] = 0.5 * REST_SPEED
    data.qvel[0:27:3] = 0.3  # 9 vertices in 100 pop fast: under the 90th percentile
    run(rest, data, REST_HOLD_S - 0.03)
    assert not rest.resting
    run(rest, data, 0.06)
    assert rest.resting and model.opt.sleep_tolerance == SLEEP_TOLERANCE


def test_a_closed_gripper_or_motion_ends_the_rest_and_restores_the_tolerance():
    rest, model, data = make()
    run(rest, data, 0.5)
    assert rest.resting
    rest.update(gripping=True)
    assert not rest.resting and model.opt.sleep_tolerance == 0.001
    run(rest, data, 0.5)  # released again, still: rest after the hold time
    assert rest.resting
    data.qvel[:] = 2 * REST_SPEED
    run(rest, data, 0.02)
    assert not rest.resting and model.opt.sleep_tolerance == 0.001


def test_without_a_sleep_tolerance_rest_is_tracked_and_the_cells_kept():
    rest, model, data = make(sleep=None)
    run(rest, data, 0.5)
    assert rest.resting and model.opt.sleep_tolerance == 0.001


def test_a_cell_without_cloth_never_rests():
    rest, _, data = make(n=0)
    run(rest, data, 0.5)
    assert not rest.resting
    assert rest.speeds().shape == (0,)


@pytest.mark.parametrize("speed", [0.5, 2.0])
def test_speeds_are_vertex_velocity_norms(speed):
    rest, _, data = make(n=2)
    data.qvel[:] = [speed * 0.6, speed * 0.8, 0.0, 0.0, 0.0, speed]
    np.testing.assert_allclose(rest.speeds(), [speed, speed])


@pytest.mark.parametrize("sleep_at_rest", [True, False])
def test_a_settled_towel_rests_and_sleeps_unless_turned_off(sleep_at_rest):
    from tracer_bt.robots.mujoco import open_sim

    from tracer_bt.providers import RunOptions

    task = types.SimpleNamespace(object="towel")
    sim = open_sim(task, RunOptions(seed=1, extra={"sleep_at_rest": sleep_at_rest}))
    try:  # open_sim settled it for 1 s: at rest; the raised tolerance only when asked
        assert sim.robot.cloth_at_rest()
        expected = SLEEP_TOLERANCE if sleep_at_rest else 0.001
        assert sim.robot.model.opt.sleep_tolerance == pytest.approx(expected)
        sim.robot.set_gripper("left", True)
        sim.robot.step()
        assert not sim.robot.cloth_at_rest()
        assert sim.robot.model.opt.sleep_tolerance == pytest.approx(0.001)
    finally:
        sim.close()
