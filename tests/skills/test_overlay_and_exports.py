"""Overlay images and the packages' public names."""

import importlib

import numpy as np
import pytest


def test_overlay_marks_the_points_side_by_side(tmp_path, blobs):
    cv2 = pytest.importorskip("cv2")
    from tracer_bt.skills.overlay import save_pick_place_overlay

    rgb = np.full((120, 160, 3), 40, np.uint8)
    pick, place = blobs([(40, 60), (120, 60)]), blobs([(40, 100), (120, 100)])
    path = save_pick_place_overlay(
        tmp_path / "a" / "o.png", rgb, pick, place, {"left": (40, 60)}, {"left": (40, 100)}
    )
    img = cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB)
    assert img.shape == (120, 320 + 46, 3)  # pick panel | place panel | colour bar
    assert tuple(img[60, 40]) == (255, 80, 40)  # the left arm's pick marker, left panel
    assert tuple(img[100, 160 + 40]) == (255, 80, 40)  # its place cross, right panel
    assert img[60, 120].tolist() != [40, 40, 40]  # the second blob's heat is blended in
    assert img[5, 150].tolist() == [40, 40, 40]  # away from heat and marks: the image itself
    bar = img[:, 320:]
    assert bar[25, 10, 0] > 100 and bar[25, 10, 2] < 100  # hot (red) at the top of the scale
    assert bar[-12, 10, 2] > 100 and bar[-12, 10, 0] < 100  # cold (blue) at the bottom


def test_faint_heat_is_still_visible():
    from tracer_bt.skills.overlay import heat_overlay

    rgb = np.full((10, 10, 3), 128, np.uint8)
    faint = np.zeros((10, 10))
    faint[5, 5] = 0.1
    out = heat_overlay(rgb, faint)
    assert np.abs(out[5, 5].astype(int) - 128).max() > 30  # a tenth of the peak heat shows
    assert out[0, 0].tolist() == [128, 128, 128]  # no heat: the image untouched


@pytest.mark.parametrize(
    "module",
    [f"tracer_bt.{name}" for name in (
        "skills", "skills.grasp_points", "skills.motions", "skills.pick_place", "skills.grasp_move",
        "skills.planning", "skills.targets", "skills.overlay", "skills.pipeline", "bench",
        "bench.harness", "bench.cli",
        "perception.oracle", "perception.vlm.oracle", "robots.mujoco.session")],
)  # fmt: skip
def test_every_exported_name_exists(module):
    mod = importlib.import_module(module)
    for name in mod.__all__:
        assert hasattr(mod, name), f"{module}.__all__ names missing {name!r}"


def test_importing_skills_registers_them():
    import tracer_bt.skills  # noqa: F401

    from tracer_bt.skill import registered_skills

    assert {"pick_place", "pull_out", "pull", "hang"} <= set(registered_skills())
