"""Seeds reproduce scenes; textures (procedural and from a file) show in the render."""

import cv2
import numpy as np
import pytest
from tracer_bt.robots.world import TEXTURES, WorldOptions, render_frame
from tracer_bt.robots.world.textures import make_texture, texture_kind

from .conftest import build


def test_same_seed_same_scene_other_seed_other_scene():
    a, _, _ = build("cloth_hat", seed=7, options=WorldOptions(), texture=None)
    b, _, _ = build("cloth_hat", seed=7, options=WorldOptions(), texture=None)
    c, _, _ = build("cloth_hat", seed=8, options=WorldOptions(), texture=None)
    assert a.describe() == b.describe()
    assert np.array_equal(a.positions(), b.positions())
    assert a.describe() != c.describe()
    assert not np.allclose(a.built.rest, c.built.rest)


def test_settled_state_is_deterministic():
    runs = []
    for _ in range(2):
        world, _, _ = build("towel", seed=3, options=WorldOptions())
        world.settle(None, 0.2)
        runs.append(world.positions())
    assert np.array_equal(runs[0], runs[1])


@pytest.mark.parametrize("kind", TEXTURES)
def test_texture_kinds_are_seeded_and_patterned(kind):
    a = make_texture(kind, np.random.default_rng(1))
    b = make_texture(kind, np.random.default_rng(1))
    assert a.shape == (256, 256, 3) and a.dtype == np.uint8
    assert np.array_equal(a, b)
    colours = len(np.unique(a.reshape(-1, 3), axis=0))
    assert colours == 1 if kind == "solid" else colours >= 2


def test_unknown_texture_names_the_kinds():
    with pytest.raises(ValueError, match="did you mean 'plaid'"):
        texture_kind("plaed", np.random.default_rng(0))


def test_texture_from_file_shows_in_the_render(tmp_path, camera_for):
    image = np.zeros((64, 64, 3), np.uint8)
    image[:, :, 1] = 255  # pure green (RGB)
    path = tmp_path / "green.png"
    cv2.imwrite(str(path), image[..., ::-1])
    world, model, data = build("towel", texture=str(path))
    frame = render_frame(camera_for(model), data)
    cloth = frame.rgb[world.object_mask(frame)].astype(float)
    assert world.describe()["texture"] == str(path)
    assert (
        cloth[:, 1].mean() > 2 * cloth[:, 0].mean() and cloth[:, 1].mean() > 2 * cloth[:, 2].mean()
    )


def test_plaid_render_has_the_pattern(camera_for):
    world, model, data = build("towel", texture="plaid")
    frame = render_frame(camera_for(model), data)
    cloth = frame.rgb[world.object_mask(frame)]
    assert cloth.std(axis=0).mean() > 15  # stripes of different colours, not a flat colour


def test_light_and_camera_jitter_are_seeded():
    from tracer_bt.robots.world.fixture import CAMERA_POS

    options = WorldOptions(camera_jitter=0.02, light_jitter=0.3)
    models = [build("towel", seed=s, options=options)[1] for s in (5, 5, 6)]
    cams = [m.cam_pos[m.camera("ego_camera").id].copy() for m in models]
    lights = [m.light_diffuse.copy() for m in models]
    assert np.array_equal(cams[0], cams[1]) and np.array_equal(lights[0], lights[1])
    assert not np.allclose(cams[0], cams[2]) and not np.allclose(lights[0], lights[2])
    offset = np.abs(cams[0] - np.array(CAMERA_POS))
    assert 0 < offset.max() <= 0.02 + 1e-9
