"""A camera skill on the real-robot backend: the learned affordance model grounds a pick_place
in recorded RGB-D frames, and the arm plans and moves over EGM against the controller stub.

Nothing here reads the simulator once the frame is recorded: the ABB session has no world, the
frame comes from a recording folder (as from a RealSense), the heatmaps from the learned model.
The stub runs in its own process, as a real cell's controllers do, and the EGM loop in its own
(``egm_process``): the model computes in this one.
"""

import subprocess
import sys
import time
import types

import numpy as np
import py_trees
import pytest
from tracer_bt.perception.provider import SHIPPED, ModelAffordance
from tracer_bt.robots.abb.session import open_abb
from tracer_bt.robots.cameras import save_frames
from tracer_bt.robots.mujoco.session import open_sim
from tracer_bt.skills.pick_place import PickPlace

from tracer_bt.context import RunContext
from tracer_bt.providers import RunOptions

from .test_abb import free_ports

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not SHIPPED.is_file(), reason="no shipped affordance model"),
]


class Journal:
    def __init__(self):
        self.events = []

    def event(self, name, **data):
        self.events.append((name, data))


def test_a_learned_pick_place_plans_and_moves_on_the_abb_backend(tmp_path):
    sim = open_sim(types.SimpleNamespace(object="towel"), RunOptions(seed=3, texture="plaid"))
    try:
        frame = sim.robot.camera(segmentation=False)
    finally:
        sim.close()
    folder = save_frames([frame], tmp_path / "frames")

    ports, sources = free_ports(), free_ports()
    command = [sys.executable, "-m", "tracer_bt", "abb-stub", "--duration", "120"]
    for arm in ("left", "right"):
        command += [f"--{arm}-port", str(ports[arm]), f"--{arm}-source-port", str(sources[arm])]
    extra = {"left_port": ports["left"], "right_port": ports["right"], "missing_cycles": 50}
    extra.update({f"{a}_controller_port": sources[a] for a in ("left", "right")})
    extra["connect_timeout_s"] = 20.0  # the stub's interpreter starts meanwhile
    extra["camera"] = f"recorded:{folder}"
    extra["egm_process"] = True
    model = ModelAffordance(None)  # torch loads before the link is up, as `run` preloads it
    stub = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        session = open_abb(None, RunOptions(backend="abb", extra=extra))
    except BaseException:
        stub.kill()
        raise
    try:
        assert session.world is None  # no ground truth anywhere on this backend
        model.robot = session.robot  # the arms are painted out of the mask from their joints
        start = session.robot.state().arms["left"].q.copy()
        journal = Journal()
        context = RunContext(robot=session.robot, perception=model, journal=journal)
        context.run_dir = tmp_path / "run"
        py_trees.blackboard.Blackboard.storage["/category"] = "towel"  # the VLM's answer
        skill = PickPlace("half fold", PickPlace.Params(pick="pick", place="place", arm="left"))
        skill.setup(context=context)
        moved = 0.0
        for _ in range(1200):  # 0.05 s ticks on the wall clock: at most 60 s
            skill.tick_once()
            q = session.robot.state().arms["left"].q
            moved = max(moved, float(np.abs(q - start).max()))
            if skill.status != py_trees.common.Status.RUNNING:
                break
            time.sleep(0.05)
        names = [name for name, _ in journal.events]
        assert "pick_place_plan" in names, names  # grounded in the model's heatmaps, planned
        plan = next(data for name, data in journal.events if name == "pick_place_plan")
        assert set(plan["pick_px"]) == {"left"}
        assert moved > 0.2, "the left arm never moved over EGM"  # [rad]
        assert names.count("motion_step") >= 4  # approach, descend, close, lift went out
        # The stub holds no cloth: the gripper closes on nothing, and the skill says so by kind.
        assert skill.status == py_trees.common.Status.FAILURE
        assert skill.failure is not None and skill.failure.kind == "grasp_lost", skill.reason
        assert not session.robot.faults()  # the link stayed healthy throughout
    finally:
        session.close()
        stub.terminate()
        stub.wait(timeout=10)
