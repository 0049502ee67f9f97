"""Grasping: attach the nearest vertices on close, release on open, miss when out of reach, slip."""

import dataclasses

import mujoco
import numpy as np
from tracer_bt.robots.world import GraspOptions
from tracer_bt.robots.world.scripted import carry

from tracer_bt.failures import FailureKind

from .conftest import FLAT, build


def _put_gripper(model, data, arm, point):
    data.mocap_pos[model.body_mocapid[model.body(f"{arm}_gripper").id]] = point
    mujoco.mj_forward(model, data)


def test_close_attaches_nearest_vertices_and_lifts_them():
    world, model, data = build("towel")
    world.settle(None, 0.2)
    corner = world.region_points("far_left").mean(axis=0)
    _put_gripper(model, data, "left", corner)
    event = world.on_gripper("left", True)
    assert event.kind == "grasped" and 1 <= len(event.vertices) <= 3
    held = np.array(event.vertices)
    dist = np.linalg.norm(world.positions()[held] - corner, axis=1)
    assert dist.max() <= world.options.grasp.radius
    assert world.holding("left")
    result = carry(world, {"left": (corner, corner + [0, 0, 0.0])}, height=0.15, settle=0.0)
    assert result["left"] == "grasped"
    # released at the end: the corner comes back down to the table
    world.settle(None, 0.6)
    assert world.region_points("far_left")[:, 2].max() < 0.03
    assert not world.holding("left")


def test_lifted_vertices_follow_the_gripper():
    world, model, data = build("towel")
    world.settle(None, 0.2)
    corner = world.region_points("far_right").mean(axis=0)
    _put_gripper(model, data, "right", corner)
    held = np.array(world.on_gripper("right", True).vertices)
    offset = world.positions()[held] - corner
    mocap = model.body_mocapid[model.body("right_gripper").id]
    for k in range(1, 301):  # 0.6 s: up 12 cm
        data.mocap_pos[mocap] = corner + [0, 0, 0.12 * min(1.0, k / 200)]
        mujoco.mj_step(model, data)
        world.after_step()
    error = np.linalg.norm(world.positions()[held] - (data.mocap_pos[mocap] + offset), axis=1)
    assert error.max() < 0.01, error  # connect equalities track within a centimetre


def test_grasp_out_of_reach_misses():
    world, model, data = build("towel")
    _put_gripper(model, data, "left", world.region_points("far_left").mean(axis=0) + [0, 0, 0.1])
    event = world.on_gripper("left", True)
    assert event.kind == "missed" and not world.holding("left")
    assert "nearest vertex" in event.detail
    assert event.failure.kind is FailureKind.GRASP_MISSED and event.failure.parts == ("left",)


def test_drawn_slip_releases_and_is_seeded():
    options = dataclasses.replace(
        FLAT, grasp=GraspOptions(slip_probability=1.0, slip_delay=(0.1, 0.2))
    )
    events = []
    for _ in range(2):
        world, _, _ = build("towel", seed=4, options=options)
        world.settle(None, 0.1)
        start = world.region_points("far_left").mean(axis=0)
        result = carry(world, {"left": (start, start + [-0.1, 0, 0])}, settle=0.0)
        assert result["left"] == "slipped"
        slip = world.grasper.events[-1]
        assert slip.failure.kind is FailureKind.GRASP_LOST and "drawn slip" in slip.failure.message
        assert world.grasper.events[0].failure is None  # the grasp itself was no failure
        events.append([(e.kind, round(e.time, 4)) for e in world.grasper.events])
    assert events[0] == events[1]
    assert ("slipped", events[0][1][1]) == events[0][1]


def test_pull_force_limit_slips():
    options = dataclasses.replace(FLAT, grasp=GraspOptions(slip_force=0.05))
    world, _, _ = build("towel", options=options)
    world.settle(None, 0.1)
    start = world.region_points("far_left").mean(axis=0)
    result = carry(world, {"left": (start, start + [-0.1, 0, 0])}, settle=0.0)
    assert result["left"] == "slipped"
    assert "pull" in world.grasper.events[-1].detail
