"""MujocoRobot: the protocol, poses reached in physics, grippers, braking, camera, hooks."""

import numpy as np
import pytest
from tracer_bt.robots.kinematics import top_down_pose
from tracer_bt.robots.limits import cell_limits
from tracer_bt.robots.models import cell_spec
from tracer_bt.robots.mujoco import MujocoRobot
from tracer_bt.robots.mujoco.hooks import StepHook
from tracer_bt.robots.trajectory import check_limits

from tracer_bt.protocols import MotionHandle, Robot


class RecordingHook(StepHook):
    def __init__(self):
        self.events = []
        self.steps = 0
        self.bound = None
        self.closed = 0

    def bind(self, model, data):
        self.bound = (model, data)

    def on_gripper(self, arm, closed):
        self.events.append((arm, closed, self.steps))

    def after_step(self):
        self.steps += 1

    def close(self):
        self.closed += 1


STEP = np.array([1.0, 0.3, -0.5, 0.8, -0.6, 1.0])  # [rad], stays within limits from home


@pytest.fixture(scope="module")
def model():
    return cell_spec().compile()


@pytest.fixture
def robot(model):
    r = MujocoRobot(model)
    yield r
    r.close()


def run(robot, handle, limit_s=10.0, dt=0.01):
    t0 = robot.time
    while not handle.done:
        robot.spin(dt)
        assert robot.time - t0 < limit_s, f"{handle} did not finish"
    return handle


def test_implements_the_protocol(robot):
    assert isinstance(robot, Robot)
    assert isinstance(robot.move_joints({"left": robot.state().arms["left"].q}), MotionHandle)


@pytest.mark.parametrize("seed", range(4))
def test_reaches_commanded_poses_in_physics(robot, model, seed):
    rng = np.random.default_rng(seed)

    def pose(side):
        p = [rng.uniform(0.22, 0.78), side * rng.uniform(-0.1, 0.5), rng.uniform(0.0, 0.35)]
        return top_down_pose(p, rng.uniform(-np.pi / 2, np.pi / 2))

    targets = {"left": pose(1.0), "right": pose(-1.0)}
    run(robot, robot.move_poses(targets))
    robot.spin(0.01)
    import mujoco

    mujoco.mj_forward(model, robot.data)  # MuJoCo's own site poses, from the simulated joints
    for arm, target in targets.items():
        site = robot.data.site_xpos[model.site(f"{arm}_tcp").id]
        assert np.linalg.norm(site - target.position) < 0.002
        rot = robot.data.site_xmat[model.site(f"{arm}_tcp").id].reshape(3, 3)
        cos = np.clip((np.trace(rot.T @ target.rotation) - 1) / 2, -1.0, 1.0)
        assert np.degrees(np.arccos(cos)) < 0.5


def test_both_arms_arrive_together_and_stream_within_limits(robot):
    start_q = {a: s.q for a, s in robot.state().arms.items()}
    far = start_q["left"] + np.array([1.2, 0.2, -0.3, 0.5, -0.4, 1.0])
    near = start_q["right"] + 0.05
    h = robot.move_joints({"left": far, "right": near})
    stream, stopped = [], {}
    while not h.done:
        robot.spin(robot.dt)
        s = robot.state()
        stream.append(np.concatenate([s.arms["left"].q, s.arms["right"].q]))
        for a in ("left", "right"):
            if a not in stopped and np.abs(s.arms[a].dq).max() < 1e-9 and len(stream) > 5:
                stopped[a] = s.time
    assert abs(stopped["left"] - stopped["right"]) <= 2 * robot.dt
    assert check_limits(np.array(stream), robot.dt, cell_limits(free=True)) == []  # grippers open
    np.testing.assert_allclose(robot.state().arms["left"].q, far, atol=1e-9)


def test_progress_grows_to_one(robot):
    h = robot.move_joints({"right": robot.state().arms["right"].q + STEP * 0.3})
    seen = []
    while not h.done:
        robot.spin(0.05)
        seen.append(h.progress)
    assert seen == sorted(seen) and seen[-1] == 1.0 and h.error is None


def test_cancel_brakes_to_rest(robot):
    q0 = robot.state().arms["left"].q
    h = robot.move_joints({"left": q0 + STEP})
    assert h.error is None
    robot.spin(0.4)
    assert np.abs(robot.state().arms["left"].dq).max() > 0.1
    h.cancel()
    run(robot, h, limit_s=2.0)
    assert h.error == "cancelled"
    s = robot.state().arms["left"]
    assert np.abs(s.dq).max() < 1e-9
    assert np.abs(s.q - (q0 + STEP)).max() > 0.05  # stopped short of the target


def test_stop_brakes_every_arm(robot):
    h1 = robot.move_joints({"left": robot.state().arms["left"].q - STEP})
    h2 = robot.move_joints({"right": robot.state().arms["right"].q + STEP})
    robot.spin(0.3)
    stop = robot.stop()
    run(robot, stop, limit_s=2.0)
    assert h1.done and h2.done and h1.error == "cancelled" == h2.error
    assert all(np.abs(s.dq).max() < 1e-9 for s in robot.state().arms.values())


def test_new_command_supersedes(robot):
    h1 = robot.move_joints({"left": robot.state().arms["left"].q + STEP})
    robot.spin(0.2)
    target = robot.state().arms["left"].q - 0.2
    h2 = robot.move_joints({"left": target})
    robot.spin(robot.dt)  # waits for the plan, which then takes over
    assert h1.done and "superseded" in h1.error
    run(robot, h2)
    np.testing.assert_allclose(robot.state().arms["left"].q, target, atol=1e-9)


def test_unreachable_pose_fails_with_reason(robot):
    h = robot.move_poses({"left": top_down_pose([1.6, 0.0, 0.1], 0.0)})
    robot.motion.wait_planned()
    assert h.done and "unreachable" in h.error


def test_unknown_arm_fails_with_hint(robot):
    h = robot.move_joints({"rigth": np.zeros(6)})
    assert h.done and "did you mean 'right'" in h.error


def test_linear_descent_keeps_the_tcp_on_the_line(robot):
    above = top_down_pose([0.5, 0.25, 0.2], 0.0)
    run(robot, robot.move_poses({"left": above}))
    h = robot.move_poses({"left": top_down_pose([0.5, 0.25, 0.005], 0.0)}, linear=True)
    worst = 0.0
    while not h.done:
        robot.spin(0.02)
        p = robot.state().arms["left"].tcp.position
        worst = max(worst, np.hypot(p[0] - 0.5, p[1] - 0.25))
    assert h.error is None and worst < 1e-5
    assert robot.state().arms["left"].tcp.position[2] == pytest.approx(0.005, abs=1e-6)


def test_gripper_closes_opens_and_calls_hooks(model):
    hook = RecordingHook()
    robot = MujocoRobot(model, hooks=[hook])
    assert hook.bound[0] is model
    assert robot.gripper_opening("left") == pytest.approx(0.08, abs=1e-3)
    h = robot.set_gripper("left", True)
    run(robot, h, limit_s=1.5)
    assert robot.gripper_opening("left") < 0.002
    # attach once, when the close ended (within the last spin of 5 steps)
    assert [e[:2] for e in hook.events] == [("left", True)]
    assert hook.steps - 5 <= hook.events[0][2] <= hook.steps
    h = robot.set_gripper("left", False)
    assert hook.events[-1][:2] == ("left", False)  # released as soon as opening starts
    run(robot, h, limit_s=1.5)
    assert robot.gripper_opening("left") == pytest.approx(0.08, abs=1e-3)
    assert hook.steps > 0


def test_one_step_hook_list_serves_world_recorder_and_late_hooks(model, tmp_path):
    """Hooks added late are bound and stepped like the first; close() closes each once."""
    first, late = RecordingHook(), RecordingHook()
    robot = MujocoRobot(model, hooks=[first])
    robot.spin(0.01)
    assert robot.add_hook(late) is late and late.bound[1] is robot.data
    gif = robot.record(tmp_path / "v.gif", fps=100, size=(32, 24))
    steps = int(round(0.05 / robot.dt))
    robot.spin(0.05)
    assert late.steps == steps and first.steps == steps + int(round(0.01 / robot.dt))
    assert gif.frames_written == 5  # one frame per 0.01 s of simulated time
    assert robot.state().arms["left"].holding is False  # no hook tells: gripper open
    robot.close()
    assert (first.closed, late.closed, gif.closed) == (1, 1, True)
    assert gif.path.is_file()


def test_camera_frame(model):
    robot = MujocoRobot(model, camera_size=(160, 120))
    f = robot.camera()
    assert f.rgb.shape == (120, 160, 3) and f.rgb.dtype == np.uint8
    assert f.depth.shape == (120, 160) and f.depth.dtype == np.float32
    assert f.segmentation.shape == (120, 160)
    assert f.intrinsics.width == 160
    robot.close()


def test_camera_renders_only_what_is_asked(model):
    from tracer_bt.protocols import camera_frame

    robot = MujocoRobot(model, camera_size=(160, 120))
    full = robot.camera()
    rgb_only = robot.camera(depth=False, segmentation=False)
    assert rgb_only.depth is None and rgb_only.segmentation is None
    np.testing.assert_array_equal(rgb_only.rgb, full.rgb)
    np.testing.assert_array_equal(camera_frame(robot, depth=False).rgb, full.rgb)
    no_seg = robot.camera(segmentation=False)
    np.testing.assert_array_equal(no_seg.depth, full.depth)
    robot.close()

    class OldRobot:  # a backend written before camera() took keywords
        def camera(self):
            return full

    assert camera_frame(OldRobot(), depth=False, segmentation=False) is full


def test_spin_advances_simulated_time(robot):
    t0 = robot.time
    robot.spin(0.1)
    assert robot.time - t0 == pytest.approx(0.1, abs=1e-9)


def test_records_gif_and_h264_mp4(model, tmp_path):
    import imageio_ffmpeg

    robot = MujocoRobot(model, camera_size=(160, 120))
    gif = robot.record(tmp_path / "a.gif", fps=10, size=(64, 48))
    mp4 = robot.record(tmp_path / "a.mp4", fps=10)  # the camera frames' size
    assert robot.move_joints({"left": robot.state().arms["left"].q + STEP}).error is None
    robot.spin(0.5)
    robot.close()
    assert gif.frames_written == 5 and mp4.frames_written == 5
    frames = imageio_ffmpeg.read_frames(str(tmp_path / "a.mp4"))
    meta = next(frames)
    assert meta["codec"].startswith("h264") and "yuv420p" in meta["pix_fmt"]
    assert tuple(meta["size"]) == (160, 120)
    decoded = [np.frombuffer(f, np.uint8).reshape(120, 160, 3) for f in frames]
    assert len(decoded) == 5
    assert decoded[-1].std() > 5  # a picture of the cell, not a blank frame
    data = (tmp_path / "a.mp4").read_bytes()
    assert 0 < data.find(b"moov") < data.find(b"mdat")  # faststart: plays while it downloads
    assert (tmp_path / "a.gif").read_bytes()[:3] == b"GIF"


def test_h264_needs_even_sizes(model, tmp_path):
    from tracer_bt.errors import RobotError

    robot = MujocoRobot(model)
    with pytest.raises(RobotError, match="even width and height"):
        robot.record(tmp_path / "odd.mp4", size=(65, 48))
    robot.close()


def test_realtime_paces_to_the_wall_clock(model):
    import time

    robot = MujocoRobot(model, realtime=True)
    t = time.perf_counter()
    for _ in range(10):
        robot.spin(0.02)
    assert time.perf_counter() - t >= 0.19
    assert robot.time == pytest.approx(0.2, abs=1e-9)


def test_viewer_without_display_says_so(model, monkeypatch):
    from tracer_bt.errors import RobotError

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(RobotError, match="no display"):
        MujocoRobot(model).show()


def test_unstable_physics_is_a_fault(model):
    robot = MujocoRobot(model)
    robot.data.qvel[model.joint("left_finger_a").dofadr[0]] = np.nan  # a blown-up contact
    robot.spin(robot.dt)
    assert robot.faults() and "physics unstable" in robot.faults()[0]
    assert "fault" in robot.move_joints({"left": robot.state().arms["left"].q}).error


def test_motions_and_grips_leave_no_mujoco_warnings(model):
    robot = MujocoRobot(model)
    robot.set_gripper("left", True)
    run(robot, robot.move_poses({"left": top_down_pose([0.5, 0.2, 0.005], 0.0),
                                 "right": top_down_pose([0.5, -0.2, 0.005], 0.0)}))  # fmt: skip
    run(robot, robot.set_gripper("right", True))
    assert all(w.number == 0 for w in robot.data.warning)
    assert robot.faults() == ()


def test_cloth_speeds_are_each_vertex_displacement_per_step():
    from tracer_bt.robots.world import make_world

    spec = cell_spec()
    world = make_world(spec, "towel", seed=1, texture="plaid")
    robot = MujocoRobot(spec.compile(), hooks=[world])
    try:
        assert robot.cloth_speeds().shape == (len(world.positions()),)
        before = world.positions().copy()
        robot.step()  # the towel drops onto the table: it moves
        moved = np.linalg.norm(world.positions() - before, axis=1) / robot.dt
        assert moved.max() > 1e-3
        np.testing.assert_allclose(robot.cloth_speeds(), moved, rtol=1e-6, atol=1e-9)
        robot.spin(0.5)  # at rest it falls asleep: speed 0
        assert robot.cloth_speeds().max() == 0.0
    finally:
        robot.close()
    bare = MujocoRobot(cell_spec().compile())  # no cloth in the cell
    assert bare.cloth_speeds().shape == (0,)
    bare.close()
