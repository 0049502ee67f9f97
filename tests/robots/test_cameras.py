"""Cameras without a simulator: saved frames replayed, a RealSense recording, the ABB backend."""

import numpy as np
import pytest
from tracer_bt.robots.camera import load_hand_eye
from tracer_bt.robots.cameras import RecordedCamera, open_camera, save_frames
from tracer_bt.robots.models import cell_spec
from tracer_bt.robots.mujoco import MujocoRobot

from tracer_bt.errors import RobotError


@pytest.fixture(scope="module")
def sim_frames():
    robot = MujocoRobot(cell_spec().compile(), camera_size=(160, 120))
    frames = []
    for _ in range(3):
        frames.append(robot.camera(segmentation=False))
        robot.spin(0.05)
    robot.close()
    return frames


def test_saved_frames_replay_as_recorded(sim_frames, tmp_path):
    folder = save_frames(sim_frames, tmp_path / "rec")
    camera = RecordedCamera(folder)
    for original in sim_frames:
        frame = camera.read()
        assert np.array_equal(frame.rgb, original.rgb)
        valid = original.depth < 60  # 16-bit millimetres hold up to 65 m
        assert np.abs(frame.depth - original.depth)[valid].max() <= 0.0005 + 1e-6  # 1 mm steps
        assert frame.intrinsics == original.intrinsics
        assert np.allclose(frame.camera_in_world.position, load_hand_eye().position)
    again = camera.read()  # used up: the last frame holds (a still scene)
    assert np.array_equal(again.rgb, sim_frames[-1].rgb)
    assert camera.read(depth=False).depth is None
    looping = RecordedCamera(folder, loop=True)
    for _ in range(3):
        looping.read()
    assert np.array_equal(looping.read().rgb, sim_frames[0].rgb)


def test_recordings_refuse_bad_folders(sim_frames, tmp_path):
    with pytest.raises(RobotError, match="no camera.yaml"):
        RecordedCamera(tmp_path)
    save_frames(sim_frames[:1], tmp_path / "one")
    with pytest.raises(RobotError, match="already holds a recording"):
        save_frames(sim_frames[:1], tmp_path / "one")
    (tmp_path / "one" / "camera.yaml").write_text("intrinsics: {fx: 1}\n")
    with pytest.raises(RobotError, match=r"camera.yaml: expected intrinsics"):
        RecordedCamera(tmp_path / "one")


def test_camera_specs():
    with pytest.raises(
        RobotError, match=r"unknown camera 'realsence' \(did you mean 'realsense'\?\)"
    ):
        open_camera("realsence")
    with pytest.raises(RobotError, match="needs a folder"):
        open_camera("recorded")


def _software_recording(path, size=(64, 48), n=3):
    """A RealSense recording written through librealsense's software device (no camera)."""
    import time

    rs = pytest.importorskip("pyrealsense2")
    w, h = size
    device = rs.software_device()
    depth_sensor, colour_sensor = device.add_sensor("Depth"), device.add_sensor("Color")

    def stream(kind, uid, bpp, fmt):
        k = rs.intrinsics()
        k.width, k.height, k.fx, k.fy, k.ppx, k.ppy = w, h, 50.0, 51.0, 31.5, 23.5
        k.model, k.coeffs = rs.distortion.none, [0.0] * 5
        s = rs.video_stream()
        s.type, s.index, s.uid, s.width, s.height, s.fps, s.bpp, s.fmt = (
            kind,
            0,
            uid,
            w,
            h,
            30,
            bpp,
            fmt,
        )
        s.intrinsics = k
        return s

    depth = depth_sensor.add_video_stream(stream(rs.stream.depth, 0, 2, rs.format.z16))
    colour = colour_sensor.add_video_stream(stream(rs.stream.color, 1, 3, rs.format.rgb8))
    depth_sensor.add_read_only_option(rs.option.depth_units, 0.001)
    identity = rs.extrinsics()
    identity.rotation, identity.translation = [1, 0, 0, 0, 1, 0, 0, 0, 1], [0, 0, 0]
    depth.register_extrinsics_to(colour, identity)
    recorder = rs.recorder(str(path), device)
    for sensor, profile in ((depth_sensor, depth), (colour_sensor, colour)):
        sensor.open(profile)
        sensor.start(lambda frame: None)
    for i in range(n):
        z = np.full((h, w), 800 + 10 * i, np.uint16)
        rgb = np.zeros((h, w, 3), np.uint8)
        rgb[..., 0] = 40 * (i + 1)
        for sensor, profile, pixels, bpp in (
            (depth_sensor, depth, z, 2),
            (colour_sensor, colour, rgb, 3),
        ):
            frame = rs.software_video_frame()
            frame.pixels, frame.stride, frame.bpp = pixels.tobytes(), w * bpp, bpp
            frame.timestamp, frame.frame_number = 33.3 * (i + 1), i
            frame.domain = rs.timestamp_domain.hardware_clock
            frame.profile = profile.as_video_stream_profile()
            sensor.on_video_frame(frame)
        time.sleep(0.05)
    for sensor in (depth_sensor, colour_sensor):
        sensor.stop()
        sensor.close()
    del recorder  # closes the file
    return path


def test_realsense_reads_a_recorded_stream(tmp_path):
    recording = _software_recording(tmp_path / "d435i.db3")
    camera = open_camera(f"realsense:{recording}")
    try:
        frame = camera.read()
        assert frame.rgb.shape == (48, 64, 3) and frame.rgb.dtype == np.uint8
        assert (frame.intrinsics.fx, frame.intrinsics.fy) == pytest.approx((50.0, 51.0))
        assert (frame.intrinsics.cx, frame.intrinsics.cy) == pytest.approx((31.5, 23.5))
        assert frame.depth.dtype == np.float32
        assert 0.79 < float(np.median(frame.depth)) < 0.83  # 800-820 mm at 1 mm per unit
        assert frame.rgb[..., 0].max() >= 40 and frame.rgb[..., 1:].max() == 0
    finally:
        camera.close()
    with pytest.raises(RobotError, match="no RealSense recording"):
        open_camera(f"realsense:{tmp_path / 'missing.db3'}")


def test_abb_backend_serves_recorded_frames(sim_frames, tmp_path):
    from tracer_bt.robots.abb.session import open_abb
    from tracer_bt.robots.abb.stub import EgmControllerStub, StubConfig
    from tracer_bt.robots.models import home_joints

    from tracer_bt.providers import RunOptions

    from .test_abb import free_ports

    folder = save_frames(sim_frames, tmp_path / "rec")
    ports = free_ports()
    stub = EgmControllerStub(StubConfig(ports=ports, start_q=home_joints())).start()
    extra = {
        "left_port": ports["left"],
        "right_port": ports["right"],
        "camera": f"recorded:{folder}",
    }
    extra.update({f"{a}_controller_port": stub.addresses[a][1] for a in ("left", "right")})
    session = open_abb(None, RunOptions(backend="abb", extra=extra))
    try:
        frame = session.robot.camera()
        assert np.array_equal(frame.rgb, sim_frames[0].rgb) and frame.segmentation is None
        assert session.snapshot(tmp_path / "before.png").stat().st_size > 1000
    finally:
        session.close()
        stub.close()
