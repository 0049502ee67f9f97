"""Every object of the library builds, settles without NaNs, and carries its semantics."""

import numpy as np
import pytest
from tracer_bt.robots.world import AFFORDANCES, MEASURES, OBJECTS, WorldOptions
from tracer_bt.robots.world.objects import object_def
from tracer_bt.robots.world.randomise import WORKSPACE_X, WORKSPACE_Y

from .conftest import build


@pytest.mark.parametrize("name", sorted(OBJECTS))
def test_object_builds_and_settles(name):
    world, model, data = build(name, seed=1, options=WorldOptions())  # randomised start
    world.settle(None, 0.8)
    pos = world.positions()
    assert np.isfinite(data.qpos).all()
    assert 60 <= len(pos) <= 350, "keep multi-step garments near 150-300 vertices"
    # nothing fell through the table, nothing flew off
    assert pos[:, 2].min() > -0.005
    assert pos[:, 2].max() < 0.5
    for affordance, regions in world.built.odef.affordances.items():
        assert affordance in AFFORDANCES
        for region in regions:
            assert len(world.built.regions[region]) >= 3, (affordance, region)
    for m in world.measures():
        assert m in MEASURES
        measure = world.measure(m)
        assert np.isfinite(measure.value)
    assert world.fact("category") == name


@pytest.mark.parametrize("name", sorted(OBJECTS))
def test_flat_objects_fit_the_workspace(name):
    world, _, _ = build(name, seed=5, options=WorldOptions())
    if world.built.odef.mount != "table":
        return
    rest = world.built.rest
    assert rest[:, 0].min() >= WORKSPACE_X[0] - 1e-6 and rest[:, 0].max() <= WORKSPACE_X[1] + 1e-6
    assert rest[:, 1].min() >= WORKSPACE_Y[0] - 1e-6 and rest[:, 1].max() <= WORKSPACE_Y[1] + 1e-6


def test_every_affordance_has_an_object():
    covered = {a for n in OBJECTS for a, r in object_def(n).affordances.items() if r}
    assert covered == set(AFFORDANCES)


def test_garment_facts_match_shapes():
    assert object_def("cloth_hat").facts["hood"] == "yes"
    assert object_def("long_T-shirt").facts["sleeve"] == "long"
    assert object_def("short_T-shirt").facts["sleeve"] == "short"
    assert object_def("cloth_sleeveless").facts["sleeve"] == "sleeveless"
    assert object_def("pants").facts["leg"] == "long"
    assert object_def("shorts").facts["leg"] == "short"


def test_unknown_object_names_the_options():
    with pytest.raises(KeyError, match="did you mean 'towel'"):
        object_def("towl")


def test_positions_match_mujoco_flex_vertices():
    import mujoco

    world, model, data = build("towel")
    world.settle(None, 0.05)
    mujoco.mj_forward(model, data)
    assert np.allclose(world.positions(), data.flexvert_xpos, atol=1e-9)


def test_measures_that_do_not_apply_say_so():
    world, _, _ = build("towel")
    with pytest.raises(KeyError, match="does not apply to towel"):
        world.measure("hood_folded")
    with pytest.raises(KeyError, match="did you mean 'final_fold'"):
        world.measure("final_fol")
    assert world.fact("hood_folded") is None and world.fact("weather") is None
    assert world.fact("final_fold") == "no" and world.fact("hood") == "no"


def test_mesh_scale_refines_the_mesh():
    coarse, _, _ = build("towel")
    fine, _, _ = build("towel", options=WorldOptions(mesh_scale=0.7))
    ratio = len(fine.positions()) / len(coarse.positions())
    assert 1.7 < ratio < 2.4  # vertex count ~ 1 / scale^2
    with pytest.raises(ValueError, match="mesh_scale"):
        build("towel", options=WorldOptions(mesh_scale=0.1))
