"""The cell model: one file for MuJoCo and Pinocchio, names of the contract, clean stepping."""

import mujoco
import numpy as np
import pytest
from tracer_bt.robots.models import (
    ARMS,
    CELL_XML,
    arm_joint_names,
    cell_spec,
    check_arm,
    gripper_actuator,
    gripper_body,
    tcp_site,
)
from tracer_bt.robots.models.gofa_dual.generate import render_cell

from tracer_bt.errors import RobotError


@pytest.fixture(scope="module")
def model():
    return cell_spec().compile()


def test_committed_cell_matches_generator():
    assert CELL_XML.read_text() == render_cell()


def test_contract_names_exist(model):
    for arm in ARMS:
        for j in arm_joint_names(arm):
            assert model.joint(j).type == mujoco.mjtJoint.mjJNT_HINGE
        model.site(tcp_site(arm))
        model.body(gripper_body(arm))
        model.actuator(gripper_actuator(arm))
    cam = model.camera("ego_camera")
    assert cam.fovy[0] == pytest.approx(42.5)
    assert tuple(model.cam_resolution[cam.id]) == (640, 480)
    assert model.vis.quality.shadowsize == 0
    assert 0.002 <= model.opt.timestep <= 0.005


def test_bad_arm_name_suggests():
    with pytest.raises(RobotError, match="did you mean 'left'"):
        check_arm("lefft")


def test_steps_without_warnings(model):
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    for _ in range(500):
        mujoco.mj_step(model, data)
    assert all(w.number == 0 for w in data.warning)
    assert np.all(np.isfinite(data.qpos))


def test_tcp_between_fingertips_and_table_clearance(model):
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    for arm in ARMS:
        tcp = data.site_xpos[model.site(tcp_site(arm)).id]
        tips = []
        for f in ("a", "b"):
            g = model.geom(f"{arm}_finger_{f}_geom").id
            corners = _box_corners(
                data.geom_xpos[g], data.geom_xmat[g].reshape(3, 3), model.geom_size[g]
            )
            tips.append(corners[:, 2].min())
        # top-down at home: the lowest point of each finger is the TCP height (within 1 mm)
        assert min(tips) == pytest.approx(tcp[2], abs=1e-3)


def test_gripper_table_no_collision_bits(model):
    table = model.geom("table_top").id
    for arm in ARMS:
        for g in (f"{arm}_finger_a_geom", f"{arm}_finger_b_geom", f"{arm}_palm"):
            gid = model.geom(g).id
            hit = (model.geom_contype[gid] & model.geom_conaffinity[table]) or (
                model.geom_contype[table] & model.geom_conaffinity[gid]
            )
            assert not hit


def test_pinocchio_loads_same_file():
    import pinocchio as pin

    pm = pin.buildModelFromMJCF(str(CELL_XML))
    names = list(pm.names[1:])
    for arm in ARMS:
        assert all(j in names for j in arm_joint_names(arm))
        assert pm.existFrame(tcp_site(arm))


def test_fk_mujoco_equals_pinocchio(model):
    from tracer_bt.robots.kinematics import arm_kinematics

    data = mujoco.MjData(model)
    rng = np.random.default_rng(3)
    for _ in range(20):
        for arm in ARMS:
            k = arm_kinematics(arm)
            q = rng.uniform(k.limits.lower, k.limits.upper)
            adr = [model.joint(j).qposadr[0] for j in arm_joint_names(arm)]
            data.qpos[adr] = q
            mujoco.mj_kinematics(model, data)
            sid = model.site(tcp_site(arm)).id
            pose = k.fk(q)
            np.testing.assert_allclose(pose.position, data.site_xpos[sid], atol=1e-9)
            np.testing.assert_allclose(pose.rotation, data.site_xmat[sid].reshape(3, 3), atol=1e-9)


def _box_corners(center, rot, half):
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    return center + (signs * half) @ rot.T


def test_home_joints_match_the_keyframe(model):
    from tracer_bt.robots.models import home_joints

    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    for arm, q in home_joints().items():
        adr = [model.joint(j).qposadr[0] for j in arm_joint_names(arm)]
        np.testing.assert_allclose(data.qpos[adr], q)
