"""Pinhole maths and the hand-eye file, against MuJoCo's own rendering."""

import mujoco
import numpy as np
import pytest
from tracer_bt.robots.camera import (
    HAND_EYE_YAML,
    deproject,
    deproject_image,
    intrinsics_from_fovy,
    load_hand_eye,
    project,
    save_hand_eye,
)
from tracer_bt.robots.models import cell_spec
from tracer_bt.robots.mujoco.camera import MujocoCamera, camera_in_world

from tracer_bt.errors import RobotError
from tracer_bt.geometry import Pose


def test_intrinsics_of_d435i_like_camera():
    k = intrinsics_from_fovy(42.5, 640, 480)
    assert k.fy == pytest.approx(240 / np.tan(np.radians(21.25)))
    assert (k.cx, k.cy) == (319.5, 239.5)


def test_project_deproject_round_trip():
    k = intrinsics_from_fovy(42.5, 640, 480)
    pose = Pose(np.array([0.1, 0.2, 1.0]), np.array([0.2, -0.7, 0.7, -0.1]))
    pts = np.array([[0.5, 0.1, 0.0], [0.3, -0.2, 0.1]])
    uv = project(pts, k, pose)
    for p, (u, v) in zip(pts, uv):
        depth = ((p - pose.position) @ pose.rotation)[2]
        np.testing.assert_allclose(deproject(u, v, depth, k, pose), p, atol=1e-12)


def test_zero_depth_is_refused():
    k = intrinsics_from_fovy(42.5, 640, 480)
    with pytest.raises(RobotError, match="no valid depth"):
        deproject(10, 10, 0.0, k, Pose())


def test_rendered_depth_deprojects_onto_the_table():
    model = cell_spec().compile()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    cam = MujocoCamera(model, width=160, height=120)
    _, depth, seg = cam.render(data)
    pose = camera_in_world(model, data)
    pts = deproject_image(depth, cam.intrinsics, pose)
    table = seg == model.geom("table_top").id
    assert table.mean() > 0.5
    z = pts[table][:, 2]
    # The top surface is z = 0: the intrinsics and optical-frame convention are exact (a half
    # pixel off would show as ~2 mm); the 1 % left are the box's front face, also "table_top".
    assert np.percentile(np.abs(z), 98) < 1e-5
    cam.close()


def test_hand_eye_round_trip(tmp_path):
    pose = Pose(np.array([0.1, -0.2, 1.3]), np.array([0.1, 0.9, -0.3, 0.2]))
    path = save_hand_eye(pose, tmp_path / "he.yaml", residual_px=0.3)
    back = load_hand_eye(path)
    np.testing.assert_allclose(back.position, pose.position, atol=1e-6)
    np.testing.assert_allclose(back.quaternion, pose.quaternion, atol=1e-7)


def test_hand_eye_errors_name_the_file(tmp_path):
    with pytest.raises(RobotError, match="not found"):
        load_hand_eye(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("camera: {}\n")
    with pytest.raises(RobotError, match="camera_in_world"):
        load_hand_eye(bad)


def test_shipped_hand_eye_close_to_truth():
    model = cell_spec().compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    truth = camera_in_world(model, data)
    est = load_hand_eye(HAND_EYE_YAML)
    assert np.linalg.norm(est.position - truth.position) < 0.005
    angle = np.degrees(np.arccos(np.clip(abs(est.quaternion @ truth.quaternion), -1, 1)) * 2)
    assert angle < 0.5


def test_segmentation_tells_cloth_from_geoms():
    from tracer_bt.robots.mujoco.camera import segmentation_id

    spec = cell_spec()
    xml = spec.to_xml().replace(
        "</worldbody>",
        '<flexcomp name="cloth" type="grid" count="8 8 1" spacing="0.05 0.05 0.05" '
        'pos="0.5 0 0.02" dim="2" radius="0.003"><edge equality="true"/></flexcomp></worldbody>',
    )
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    cam = MujocoCamera(model, width=160, height=120)
    _, _, seg = cam.render(data)
    cloth = seg == segmentation_id(model, "flex", 0)
    table = seg == segmentation_id(model, "geom", model.geom("table_top").id)
    assert cloth.sum() > 200 and table.sum() > 200 and not (cloth & table).any()
    cam.close()
