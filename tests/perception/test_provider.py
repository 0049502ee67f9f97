"""``--perception model``: found by name, clear errors, the shipped checkpoint on a synthetic frame.

The synthetic frame is a pinhole view of the table plane z = 0 from the hand-eye pose with a
6 mm-thick rectangle of cloth on it: depth by ray-plane intersection, no simulator.
"""

import numpy as np
import pytest
from tracer_bt.perception.mask import mask_iou, object_mask
from tracer_bt.perception.provider import SHIPPED, ModelAffordance
from tracer_bt.robots.camera import intrinsics_from_fovy, load_hand_eye

from tracer_bt.errors import PerceptionError
from tracer_bt.protocols import CameraFrame


def _synthetic_frame(w=320, h=240):
    k = intrinsics_from_fovy(42.5, w, h)
    pose = load_hand_eye()
    u, v = np.meshgrid(np.arange(w), np.arange(h))
    rays = np.stack([(u - k.cx) / k.fx, (v - k.cy) / k.fy, np.ones_like(u, float)], -1)
    rays_w = rays @ pose.rotation.T
    cloth = np.zeros((h, w), bool)
    depth = np.zeros((h, w), np.float32)
    for z_top, region in ((0.0, None), (0.006, "cloth")):
        s = (z_top - pose.position[2]) / rays_w[..., 2]  # ray parameter to the plane z = z_top
        p = pose.position + s[..., None] * rays_w
        if region is None:
            on_table = (p[..., 0] > 0.1) & (p[..., 0] < 1.0) & (np.abs(p[..., 1]) < 0.6)
            depth[on_table] = s[on_table]
        else:
            cloth = (np.abs(p[..., 0] - 0.5) < 0.12) & (np.abs(p[..., 1]) < 0.15)
            depth[cloth] = s[cloth]
    rgb = np.full((h, w, 3), 180, np.uint8)
    rgb[cloth] = (40, 90, 200)
    return CameraFrame(rgb, depth, k, pose), cloth


def test_object_mask_on_a_synthetic_frame():
    frame, cloth = _synthetic_frame()
    assert mask_iou(object_mask(frame), cloth) > 0.95


def test_model_is_a_provider_by_name():
    from tracer_bt.providers import PERCEPTION

    assert PERCEPTION.resolve("model") is ModelAffordance


def test_missing_checkpoint_is_one_clear_line(tmp_path):
    with pytest.raises(PerceptionError, match=r"no checkpoint \(train one with `tracer-bt"):
        ModelAffordance(None, checkpoint=tmp_path / "none.pt")
    bad = tmp_path / "bad.pt"
    import torch

    torch.save({"weights": 1}, bad)
    with pytest.raises(PerceptionError, match="not an affordance model checkpoint"):
        ModelAffordance(None, checkpoint=bad)


def test_shipped_checkpoint_is_small_and_predicts_inside_the_object():
    assert SHIPPED.is_file(), "ship one: tracer-bt train-affordance ... --ship"
    assert SHIPPED.stat().st_size < 20e6
    frame, cloth = _synthetic_frame()
    model = ModelAffordance(None)
    heat = model.predict(frame, "pick", "towel")
    assert heat.shape == cloth.shape and 0.0 <= heat.min()
    assert heat.max() > 0.8  # scaled to peak 1 (before resizing to the box) for the 0.5 cut
    assert heat[~cloth].sum() < heat.sum()  # most of the heat is on the cloth
    with pytest.raises(PerceptionError, match="did you mean 'pick'"):
        model.predict(frame, "pik", "towel")
    with pytest.raises(PerceptionError, match="object's class"):
        model.predict(frame, "pick", None)
