"""GT heatmaps and the object mask: inside the mask, on the right side, occlusion-aware."""

import dataclasses

import mujoco
import numpy as np
import pytest
from tracer_bt.robots.world import AFFORDANCES, render_frame
from tracer_bt.robots.world.gt import project, soft_mask, visible_triangles

from .conftest import FLAT, build


def test_projection_matches_the_rendered_depth(camera_for):
    world, model, data = build("towel")
    frame = render_frame(camera_for(model), data)
    uv, z = project(world.positions(), frame)
    inside = (uv[:, 0] > 2) & (uv[:, 0] < 317) & (uv[:, 1] > 2) & (uv[:, 1] < 237)
    px = np.round(uv[inside]).astype(int)
    rendered = frame.depth[px[:, 1], px[:, 0]]
    assert np.median(np.abs(rendered - z[inside])) < 0.005  # cloth surface within 5 mm


def test_mask_agrees_with_mujoco_segmentation(camera_for):
    world, model, data = build("cloth_hat")
    frame = render_frame(camera_for(model), data)
    mask = world.object_mask(frame)
    flex_id = model.ngeom + mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, "obj_cloth")
    seg = frame.segmentation == flex_id
    iou = (mask & seg).sum() / (mask | seg).sum()
    assert iou > 0.9, iou


@pytest.mark.parametrize("name", ["cloth_hat", "pants", "tissue", "curtains"])
def test_heatmaps_lie_inside_the_mask(name, camera_for):
    world, model, data = build(name)
    world.settle(None, 0.1)
    frame = render_frame(camera_for(model), data)
    mask = world.object_mask(frame)
    assert mask.sum() > 300
    for affordance in AFFORDANCES:
        heat = world.affordance_map(frame, affordance)
        assert heat.shape == mask.shape and heat.dtype == np.float32
        assert heat.min() >= 0.0 and heat.max() <= 1.0
        assert not heat[~mask].any(), affordance
        if world.built.odef.affordances.get(affordance):
            assert heat.max() > 0.7, affordance
        else:
            assert not heat.any(), affordance


def test_left_cuff_is_on_the_image_left(camera_for):
    world, model, data = build("long_T-shirt")
    frame = render_frame(camera_for(model), data)
    heat = world.affordance_map(frame, "grasp_sleeve")
    cols = np.nonzero(heat > 0.5)[1]
    left_u, _ = project(world.region_points("left_cuff"), frame)
    right_u, _ = project(world.region_points("right_cuff"), frame)
    assert left_u[:, 0].mean() < frame.rgb.shape[1] / 2 < right_u[:, 0].mean()
    # two blobs, one each side of the image centre
    assert (cols < 160).sum() > 20 and (cols > 160).sum() > 20


def test_occluder_in_front_removes_pixels(camera_for):
    world, model, data = build("towel")
    cam = camera_for(model)
    centre = world.positions().mean(axis=0)
    mocap = model.body_mocapid[model.body("left_gripper").id]
    data.mocap_pos[mocap] = [2.0, 2.0, 2.0]  # out of view
    clear = world.object_mask(render_frame(cam, data))
    data.mocap_pos[mocap] = centre + [0, 0, 0.15]  # the gripper box hovers over the towel
    covered = world.object_mask(render_frame(cam, data))
    hidden = clear & ~covered
    assert hidden.sum() > 20
    assert not (covered & ~clear).any()


def test_folded_layer_hides_the_one_below(camera_for):
    # a corner folded over at the start: its regions show, the table-side layer does not
    options = dataclasses.replace(FLAT, fold_probability=1.0)
    world, model, data = build("towel", seed=2, options=options)
    world.settle(None, 0.3)
    frame = render_frame(camera_for(model), data)
    ids = visible_triangles(world.positions(), world.built.mesh.triangles, frame)
    seen = np.unique(ids[ids >= 0])
    assert len(seen) < len(world.built.mesh.triangles) - 10


def test_soft_mask_is_half_at_the_border_and_sharp_inside():
    region = np.zeros((40, 40), bool)
    region[10:30, 10:30] = True
    mask = np.ones_like(region)
    soft = soft_mask(region, mask, tau_px=2.0)
    assert soft[20, 20] > 0.99 and soft[0, 0] < 0.01
    assert 0.5 < soft[10, 20] < 0.75 and 0.25 < soft[9, 20] < 0.5
    assert not soft_mask(region, np.zeros_like(region), 2.0).any()


@pytest.mark.parametrize(
    "affordance,regions",
    [("grasp_hat", ["hood_tip"]), ("put_hem", ["hem"]), ("put_center", ["body_center"])],
)
def test_heatmap_sits_where_its_region_projects(affordance, regions, camera_for):
    world, model, data = build("cloth_hat")
    frame = render_frame(camera_for(model), data)
    heat = world.affordance_map(frame, affordance)
    rows, cols = np.nonzero(heat > 0.5)
    uv, _ = project(np.concatenate([world.region_points(r) for r in regions]), frame)
    assert abs(cols.mean() - uv[:, 0].mean()) < 6 and abs(rows.mean() - uv[:, 1].mean()) < 6
    # and covers about the area the region's vertices span (convex hull in pixels)
    import cv2

    hull = cv2.contourArea(cv2.convexHull(uv.astype(np.float32)))
    assert 0.4 * hull < len(rows) < 2.0 * hull + 50
