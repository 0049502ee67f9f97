"""ClothRest: when the simulated cloth counts as at rest, and the sleep tolerance it switches."""

import types

import numpy as np
import pytest
from tracer_bt.robots.mujoco.rest import (
    REST_HOLD_S,
    REST_SPEED,
    SLEEP_TOLERANCE,
    ClothRest,
    ClothVertices,
    cloth_vertices,
)

DT = 0.004
SIDE = 10  # a SIDE x SIDE grid of vertices, each linked to its 4 neighbours


def grid_rings(side=SIDE):
    """Closed 4-neighbour rings of a side x side grid, padded with side**2 (as cloth_vertices)."""
    n = side * side
    rings = np.full((n, 5), n)
    for i in range(n):
        r, c = divmod(i, side)
        ring = [i] + [
            rr * side + cc
            for rr, cc in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1))
            if 0 <= rr < side and 0 <= cc < side
        ]
        rings[i, : len(ring)] = ring
    return rings


def make(n=SIDE * SIDE, sleep=SLEEP_TOLERANCE, rings=None):
    """A ClothRest over n vertices whose qpos and qvel rows are 0..3n-1 (x, y, z per vertex)."""
    model = types.SimpleNamespace(opt=types.SimpleNamespace(sleep_tolerance=0.001))
    data = types.SimpleNamespace(qpos=np.zeros(3 * n), qvel=np.zeros(3 * n), time=0.0)
    adr = np.arange(3 * n).reshape(n, 3)
    rings = grid_rings() if rings is None and n == SIDE * SIDE else rings
    rings = np.arange(n)[:, None] if rings is None else rings
    return ClothRest(model, data, ClothVertices(adr, adr, rings), sleep), model, data


def run(rest, data, seconds, gripping=False):
    """Step the stand-in: time, positions by the velocities, then the rest's update."""
    for _ in range(int(round(seconds / DT))):
        data.time += DT
        data.qpos += data.qvel * DT
        rest.update(gripping)


def test_rest_needs_a_hold_window_without_motion_and_raises_the_tolerance_then():
    rest, model, data = make()
    data.qvel[0::3] = 1.5 * REST_SPEED  # a layer sinking (x speed per vertex)
    run(rest, data, 1.0)
    assert not rest.resting and model.opt.sleep_tolerance == 0.001
    rest.update(gripping=True)  # a release: the window starts with it
    data.qvel[0::3] = 0.5 * REST_SPEED  # creeping slower than the rest speed
    run(rest, data, REST_HOLD_S - 0.03)
    assert not rest.resting
    run(rest, data, 0.06)
    assert rest.resting and model.opt.sleep_tolerance == SLEEP_TOLERANCE


def test_lone_vertices_jittering_fast_do_not_keep_the_cloth_awake():
    rest, _, data = make()
    lone = [r * SIDE + c for r in range(0, SIDE, 3) for c in range(0, SIDE, 3)]
    for k in range(int(round(0.6 / DT))):  # 16 vertices, none beside another, 0.3 m/s
        data.qvel[3 * np.array(lone)] = 0.3 if (k // 5) % 2 else -0.3
        run(rest, data, DT)
    assert rest.resting


def test_a_small_piece_sliding_is_motion_though_nine_tenths_lie_still():
    # a strap: 2 x 3 vertices in a corner (6 %) sliding at 20 mm/s; the 90th percentile of
    # all speeds is 0, the piece's displacement is not
    rest, model, data = make()
    strap = [r * SIDE + c for r in range(2) for c in range(3)]
    data.qvel[3 * np.array(strap)] = 0.02
    assert np.percentile(rest.speeds(), 90) == 0.0
    run(rest, data, 1.0)
    assert not rest.resting and model.opt.sleep_tolerance == 0.001
    data.qvel[:] = 0.0
    run(rest, data, REST_HOLD_S + 0.03)
    assert rest.resting


def test_a_to_and_fro_flap_larger_than_the_window_allows_is_motion():
    rest, _, data = make()
    for k in range(int(round(1.0 / DT))):  # the whole cloth, +-20 mm/s each 0.1 s: 2 mm out
        data.qvel[0::3] = 0.02 if (k // 25) % 2 == 0 else -0.02
        run(rest, data, DT)
    assert not rest.resting


def test_a_closed_gripper_or_motion_ends_the_rest_and_restores_the_tolerance():
    rest, model, data = make()
    run(rest, data, 0.5)
    assert rest.resting
    rest.update(gripping=True)
    assert not rest.resting and model.opt.sleep_tolerance == 0.001
    run(rest, data, 0.5)  # released again, still: rest after the hold time
    assert rest.resting
    data.qvel[:] = 0.1  # everything moves: 2 mm in the 20 ms to the next look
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


def test_vertices_need_one_ring_each():
    adr = np.arange(300).reshape(100, 3)
    model = types.SimpleNamespace(opt=types.SimpleNamespace(sleep_tolerance=0.001))
    with pytest.raises(ValueError, match=r"one ring per vertex.*rings \(99, 5\)"):
        ClothRest(model, None, ClothVertices(adr, adr, grid_rings()[:99]), None)


@pytest.mark.parametrize("speed", [0.5, 2.0])
def test_speeds_are_vertex_velocity_norms(speed):
    rest, _, data = make(n=2)
    data.qvel[:] = [speed * 0.6, speed * 0.8, 0.0, 0.0, 0.0, speed]
    np.testing.assert_allclose(rest.speeds(), [speed, speed])


def test_a_towels_rings_are_its_mesh_neighbourhoods():
    from tracer_bt.robots.models import cell_spec
    from tracer_bt.robots.world import make_world

    spec = cell_spec()
    make_world(spec, "towel", seed=1)
    model = spec.compile()
    qpos, dofs, rings = cloth_vertices(model)
    n = len(dofs)
    assert n == model.flex_vertnum.sum() and dofs.shape == qpos.shape == (n, 3)
    assert all(i in rings[i] for i in range(n))
    edges = {(int(a), int(b)) for a, b in model.flex_edge}
    for i in range(n):  # every neighbour is an edge's other end, both ways
        for j in rings[i][(rings[i] != i) & (rings[i] < n)]:
            assert (i, j) in edges or (j, i) in edges
            assert i in rings[j]
    assert ((rings < n).sum(axis=1) - 1).sum() == 2 * len(edges)


@pytest.mark.parametrize("sleep_at_rest", [True, False])
def test_a_settled_towel_rests_and_sleeps_unless_turned_off(sleep_at_rest):  # and full settles
    from tracer_bt.robots.mujoco import open_sim

    from tracer_bt.providers import RunOptions

    task = types.SimpleNamespace(object="towel")
    extra = {"sleep_at_rest": sleep_at_rest, "settle_at_rest": sleep_at_rest}
    sim = open_sim(task, RunOptions(seed=1, extra=extra))
    try:  # open_sim settled it for 1 s: at rest; the raised tolerance only when asked
        assert sim.robot.cloth_at_rest() and sim.robot.settle_at_rest is sleep_at_rest
        expected = SLEEP_TOLERANCE if sleep_at_rest else 0.001
        assert sim.robot.model.opt.sleep_tolerance == pytest.approx(expected)
        sim.robot.set_gripper("left", True)
        sim.robot.step()
        assert not sim.robot.cloth_at_rest()
        assert sim.robot.model.opt.sleep_tolerance == pytest.approx(0.001)
    finally:
        sim.close()


def test_piece_medians_are_each_rings_median_of_its_own_members():
    rest, _, _ = make()
    values = np.arange(SIDE * SIDE, dtype=float)
    medians = rest.piece_medians(values)
    assert medians[0] == 1.0  # corner: itself, right, below -> 0, 1, 10
    assert medians[1] == 1.5  # edge: 0, 1, 2, 11 -> the two middle ones' mean
    assert medians[11] == 11.0  # inside: 1, 10, 11, 12, 21
    random = np.random.default_rng(3).random(SIDE * SIDE)
    padded = np.append(random, np.nan)[grid_rings()]
    assert np.array_equal(rest.piece_medians(random), np.nanmedian(padded, axis=1))
