"""Scripted pick-and-place of cloth regions with mocap grippers (tests, demos, benchmarks).

On the world's test fixture the grippers are mocap bodies: this drives them along
lift -> carry -> lower paths with the world's real grasp (nearest vertices attached by the
connect equalities, released on opening), so a fold can be made and measured without the arms.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
from tracer_bt.robots.world.laying import lay_path

if TYPE_CHECKING:
    from tracer_bt.robots.world.world import World

__all__ = ["carry", "fold_step", "step_moves"]


def carry(
    world: World,
    moves: Mapping[str, tuple[np.ndarray, np.ndarray]],
    *,
    height: float | None = None,
    speed: float = 0.4,
    settle: float = 0.4,
    lay: bool = False,
    rise: float = 0.3,
) -> dict[str, str]:
    """Grasp at each arm's start point, carry it to its goal at ``height`` [m], release.

    Args:
        world: a bound world whose model has mocap ``left_gripper`` / ``right_gripper``.
        moves: arm -> (start (3,), goal (3,)) world points [m]; arms move together.
        height: carry height above the table [m]; default half the longest carry, in
            [0.05, 0.2] (higher drags the cloth's lower layer along).
        speed: mocap speed [m/s].
        settle: time [s] simulated after the release.
        lay: lay the grasped point down along an arc over the fold line
            (:func:`tracer_bt.robots.world.laying.lay_path`) instead of lift, carry, lower.
        rise: the laying arc's height / its reach, when ``height`` is not given.

    Returns:
        arm -> the grasp event kind (``grasped`` held to the end, ``missed`` or ``slipped``).
    """
    import mujoco

    model, data = world.model, world.data
    mocap = {arm: int(model.body_mocapid[model.body(f"{arm}_gripper").id]) for arm in moves}
    if min(mocap.values()) < 0:
        raise ValueError("scripted.carry needs mocap grippers (robots.world.fixture_spec)")
    if height is None and not lay:  # a laying arc rises with its own reach (lay_path)
        reach = max(np.linalg.norm(np.subtract(g, s)[:2]) for s, g in moves.values())
        height = float(np.clip(0.5 * reach, 0.05, 0.2))
    paths = {}
    for arm, (start, goal) in moves.items():
        start, goal = np.asarray(start, float), np.asarray(goal, float)
        if lay:
            paths[arm] = list(lay_path(start, goal + [0, 0, 0.01], height, rise=rise))
        else:
            up = start + [0, 0, height - start[2]]
            over = goal + [0, 0, height - goal[2]]
            paths[arm] = [start, up, over, goal + [0, 0, 0.01]]
        data.mocap_pos[mocap[arm]] = start
    mujoco.mj_forward(model, data)
    result = {arm: world.on_gripper(arm, True).kind for arm in moves}
    dt = model.opt.timestep
    for leg in range(len(next(iter(paths.values()))) - 1):
        length = max(np.linalg.norm(p[leg + 1] - p[leg]) for p in paths.values())
        steps = max(1, int(length / speed / dt))
        for k in range(1, steps + 1):
            s = 0.5 - 0.5 * np.cos(np.pi * k / steps)  # smooth start and stop
            for arm, p in paths.items():
                data.mocap_pos[mocap[arm]] = p[leg] + s * (p[leg + 1] - p[leg])
            mujoco.mj_step(model, data)
            world.after_step()
    for arm in moves:
        held = world.grasper.holding(arm)
        if result[arm] == "grasped" and not held:
            result[arm] = "slipped"
        world.on_gripper(arm, False)
        data.mocap_pos[mocap[arm]] = paths[arm][-1] + [0, 0, height or 0.1]
    world.settle(None, settle)
    return result


def step_moves(world: World, measure: str) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Arm -> (where the step's pick lies now, its goal place on the table) for ``measure``."""
    from tracer_bt.robots.world.goals import FOLD_STEPS, build_goals, on_table

    built = world.built
    goals = build_goals(built.flat_uv, built.regions, built.keypoints, FOLD_STEPS[built.odef.name])
    step = next(g for g in goals if g.measure == measure)
    now = world.positions()
    moves = {}
    for pick, place in step.places:
        start = now[built.keypoints[pick]] if pick in built.keypoints else None
        if start is None:
            start = now[built.regions[pick]].mean(axis=0)
        goal = on_table(place[None], built.flat_uv, built.rest)[0]
        moves["right" if "right" in pick else "left"] = (start, np.array([*goal, 0.0]))
    return moves


def fold_step(world: World, measure: str, **carry_options: float) -> dict[str, str]:
    """Make the fold step checked by ``measure`` as its goal states it (neat scripted fold).

    Each move of the step (``tracer_bt.robots.world.goals.FOLD_STEPS``) grasps its pick point
    where it lies now and carries it to the goal's place point on the table, both arms at once;
    the ``right`` arm takes the moves whose pick names ``right``.

    Returns:
        arm -> the grasp event kind, as :func:`carry`.
    """
    moves = step_moves(world, measure)
    return carry(world, moves, **carry_options) if moves else {}
