"""Two-layer garments (``WorldOptions.layers=2``): the welded mesh, its goals, its physics.

A two-layer garment is the single-layer mesh (the front) plus a copy of its non-seam vertices
(the back), one flex; the seam vertices are shared. These tests check the weld by hand-countable
properties (the open edges are the only boundary, the seam vertices are shared), the flat
heights the goals fold from, and the simulated layers: apart when flat, folded neatly they pass
the goal-aligned measure, scrunched they fail it.
"""

import dataclasses
from types import SimpleNamespace

import mujoco
import numpy as np
import pytest
from tracer_bt.robots.world import fixture_spec, make_world
from tracer_bt.robots.world.build import LAYER_RADIUS, RADIUS
from tracer_bt.robots.world.goals import FOLD_STEPS, build_goals
from tracer_bt.robots.world.mesh import LayeredMesh, seam_vertices, triangulate
from tracer_bt.robots.world.scripted import fold_step

from .conftest import FLAT, build
from .test_measures import drag

TWO = dataclasses.replace(FLAT, layers=2)
GARMENTS = ("cloth_hat", "long_T-shirt", "short_T-shirt", "cloth_sleeveless", "dress")
GARMENTS += ("pants", "shorts")
LAYER_GAP = 2 * LAYER_RADIUS  # [m] the front over the back, flat: two vertex radii


def _built(name: str, options=TWO):
    return make_world(fixture_spec(), name, seed=0, texture="solid", options=options).built


def _edge_use(triangles: np.ndarray) -> dict[tuple[int, int], int]:
    count: dict[tuple[int, int], int] = {}
    for a, b in triangles[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2):
        key = (min(a, b), max(a, b))
        count[key] = count.get(key, 0) + 1
    return count


@pytest.mark.parametrize("interior", [1.0, TWO.layer_mesh_scale])
@pytest.mark.parametrize("name", GARMENTS)
def test_the_two_layers_are_one_mesh_welded_at_the_seams(name, interior):
    # the front is the garment's single-layer mesh with its interior lattice ``interior``
    # times coarser (1.0: the single sheet's own mesh)
    two = _built(name, dataclasses.replace(TWO, layer_mesh_scale=interior))
    odef = two.odef
    one = SimpleNamespace(
        odef=odef, mesh=triangulate(list(odef.rings), odef.spacing, interior * odef.spacing)
    )
    if interior == 1.0:
        np.testing.assert_array_equal(one.mesh.points, _built(name, FLAT).mesh.points)
    mesh = two.mesh
    assert isinstance(mesh, LayeredMesh) and mesh.layers == 2
    n = len(one.mesh.points)
    seam = seam_vertices(one.mesh.points, one.odef.rings[0], one.odef.seams)
    # the front is the single-layer mesh; the back repeats every vertex but the seams'
    assert mesh.front == n and len(mesh.points) == 2 * n - seam.sum()
    np.testing.assert_array_equal(mesh.front_triangles, one.mesh.triangles)
    assert len(mesh.triangles) == 2 * len(one.mesh.triangles)  # no triangle lies on seams only
    back = mesh.triangles[mesh.front_count :]
    shared = np.intersect1d(np.unique(back), np.arange(n))
    np.testing.assert_array_equal(shared, np.flatnonzero(seam))  # the back uses the seams
    # sewn: an outline edge is a boundary edge (one triangle) only where the garment is open
    uses = _edge_use(mesh.triangles)
    boundary = np.array([e for e, k in uses.items() if k == 1])
    assert max(uses.values()) == 2
    mid = mesh.points[boundary].mean(axis=1)  # nominal flat frame, as the outline
    on_seam = seam_vertices(mid, one.odef.rings[0], one.odef.seams)
    assert not on_seam.any()
    open_edges = [e for e, k in _edge_use(one.mesh.triangles).items() if k == 1]
    open_edges = [e for e in open_edges if not seam[list(e)].all()]
    assert len(boundary) == 2 * len(open_edges)  # each open edge once per layer


@pytest.mark.parametrize("name", GARMENTS)
def test_two_layer_rest_shape_has_no_duplicate_points_or_degenerate_triangles(name):
    built = _built(name)
    rest = built.rest
    gaps = np.linalg.norm(rest[:, None] - rest[None], axis=-1) + np.eye(len(rest))
    assert gaps.min() >= LAYER_GAP / 2 - 1e-9  # a seam vertex is half a gap from its neighbours
    a, b, c = (rest[built.mesh.triangles[:, k]] for k in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    spacing = built.odef.spacing * np.ptp(built.flat_uv, axis=0)[0] / built.odef.extent[0]
    assert area.min() > 0.1 * spacing**2  # the smallest triangle of the single sheet's order
    front, back = built.mesh.front_triangles, built.mesh.triangles[built.mesh.front_count :]

    # both layers face outwards: each layer's normals one way, the two layers' opposite
    def normal_z(tris):
        p, q, r = (rest[tris[:, k]] for k in range(3))
        return np.sign(np.cross(q - p, r - p)[:, 2])

    assert len(set(normal_z(front))) == 1 and set(normal_z(back)) == {-normal_z(front)[0]}


def test_regions_cover_both_layers_and_keypoints_are_on_the_front():
    built = _built("cloth_hat")
    mesh = built.mesh
    for name, idx in built.regions.items():
        front = idx[idx < mesh.front]
        assert set(mesh.twin[front]) <= set(idx), name  # every front vertex's twin is in it
        assert len(idx) == len(np.unique(np.concatenate([front, mesh.twin[front]]))), name
    assert all(k < mesh.front for k in built.keypoints.values())
    assert built.heights[list(built.keypoints.values())].min() > 0  # on the front (or a seam)


def test_objects_without_seams_stay_single_sheets_and_layers_is_checked():
    towel = _built("towel")
    assert towel.mesh.layers == 1 and towel.heights is None
    assert len(towel.flat_uv) == len(_built("towel", FLAT).flat_uv)  # layer_mesh_scale unused
    with pytest.raises(ValueError, match="layers must be 1 or 2, got 3"):
        _built("towel", dataclasses.replace(FLAT, layers=3))


def test_layer_mesh_scale_coarsens_the_interior_of_two_layer_garments_only():
    one, two = _built("cloth_hat", FLAT), _built("cloth_hat")
    ring = one.odef.rings[0]
    on_outline = seam_vertices(one.mesh.points, ring, (True,) * len(ring))
    front = two.mesh.points[: two.mesh.front]
    # the outline keeps every sample of the single sheet (narrow sleeves, cuffs, the hood's rim)
    gaps = np.linalg.norm(one.mesh.points[on_outline][:, None] - front[None], axis=-1).min(axis=1)
    assert gaps.max() < 1e-9

    # the interior lattice 1.4x coarser: 1 / 1.4^2 of its points; both layers then hold about
    # 1.1x the sheet's vertices (2 layers on the sheet's own mesh: 1.7x)
    def inner(count: int, mesh) -> int:  # vertices off the outline among the first ``count``
        return count - seam_vertices(mesh.points[:count], ring, (True,) * len(ring)).sum()

    ratio = inner(two.mesh.front, two.mesh) / inner(len(one.mesh.points), one.mesh)
    assert ratio == pytest.approx(1 / TWO.layer_mesh_scale**2, rel=0.25)
    assert 0.95 < len(two.flat_uv) / len(one.flat_uv) < 1.25
    with pytest.raises(ValueError, match=r"layer_mesh_scale must be in \[0.3, 3\], got 5"):
        _built("cloth_hat", dataclasses.replace(TWO, layer_mesh_scale=5.0))


def test_two_layer_garments_are_half_as_thick_per_layer_and_layer_radius_is_checked():
    world, model, _ = build("cloth_hat", options=TWO)
    assert world.built.radius == LAYER_RADIUS == RADIUS / 3 == model.flex_radius[0]
    # flat: the back one radius (plus 1 mm) over the table, the front two radii above it
    z = world.built.rest[:, 2]
    np.testing.assert_allclose([z.min(), z.max()], [0.002, 0.004], atol=1e-9)
    assert _built("towel").radius == RADIUS  # single sheets keep theirs
    thick = _built("cloth_hat", dataclasses.replace(TWO, layer_radius=RADIUS))
    assert np.ptp(thick.rest[:, 2]) == pytest.approx(2 * RADIUS)
    with pytest.raises(ValueError, match=r"layer_radius must be in \[0.0005, 0.005\] m, got 0.01"):
        _built("cloth_hat", dataclasses.replace(TWO, layer_radius=0.01))


def test_two_layer_goals_flip_the_folded_part():
    built = _built("short_T-shirt")
    sleeves, final = build_goals(
        built.flat_uv, built.regions, built.keypoints, FOLD_STEPS["short_T-shirt"], built.heights
    )
    mesh = built.mesh
    own = np.flatnonzero(mesh.twin != np.arange(mesh.front))  # front vertices off the seams
    folded = np.setdiff1d(np.intersect1d(own, final.moved), sleeves.moved)  # folded once
    stayed = np.setdiff1d(own, np.union1d(final.moved, sleeves.moved))
    assert len(folded) > 25 and len(stayed) > 25
    h = final.uvh[:, 2]
    # flat part: the front one gap above its back; folded part upside down: its back on top
    np.testing.assert_allclose(h[stayed] - h[mesh.twin[stayed]], LAYER_GAP)
    np.testing.assert_allclose(h[mesh.twin[folded]] - h[folded], LAYER_GAP)
    assert h[folded].min() >= LAYER_GAP  # on top of the stayed front layer


def test_layers_stay_apart_when_the_garment_settles_flat():
    world, _, _ = build("shorts", options=TWO)  # the smallest two-layer garment: 309 vertices
    world.settle(None, 0.3)
    p, mesh = world.positions(), world.built.mesh
    front = np.flatnonzero(mesh.twin != np.arange(mesh.front))
    gap = p[front, 2] - p[mesh.twin[front], 2]
    # contact holds the front one contact distance (2 x 1 mm radius) above the back
    assert gap.min() > 0.8 * LAYER_GAP and np.median(gap) == pytest.approx(LAYER_GAP, abs=5e-4)
    assert gap.max() < 1.5 * LAYER_GAP
    assert np.linalg.norm(p[front, :2] - p[mesh.twin[front], :2], axis=1).max() < 0.004
    assert p[:, 2].min() > 0.8 * LAYER_RADIUS  # the back rests on the floor plane, not through it


@pytest.mark.slow
def test_a_neat_fold_of_the_two_layer_tshirt_passes_each_step():
    world, _, _ = build("short_T-shirt", options=TWO)
    world.settle(None, 0.2)
    for measure in world.measures():
        fold_step(world, measure, lay=True)
        got = world.measure(measure)
        assert got.passed, got


@pytest.mark.slow
@pytest.mark.parametrize("radius", [LAYER_RADIUS, RADIUS])
def test_a_folded_two_layer_hood_lies_down_at_the_thin_layer_radius(radius):
    # at a crease the outer layer needs pi x gap more length than the inner one, and the hood's
    # seams tie both: with the sheet's 3 mm radius (6 mm gap) the folded hood stood up as a
    # tent (90th-percentile height 35 mm on this fixture, a single sheet 6 mm); at 1 mm it lies
    # as a single sheet does
    options = dataclasses.replace(TWO, layer_radius=radius)
    world, model, _ = build("cloth_hat", options=options)
    model.opt.timestep, model.opt.integrator = 0.004, mujoco.mjtIntegrator.mjINT_EULER  # the cell's
    world.settle(None, 0.3)
    fold_step(world, "hood_folded", lay=True)
    assert world.measure("hood_folded").passed
    height = np.percentile(world.positions()[:, 2] - radius, 90)
    if radius == LAYER_RADIUS:
        assert height < 0.012
    else:
        assert height > 0.02  # the tent: what the thin layers fix (a test that can fail)


@pytest.mark.slow
def test_a_dragged_two_layer_tshirt_fails_every_measure():
    world, _, _ = build("short_T-shirt", options=TWO)
    world.settle(None, 0.2)
    drag(world)
    for measure in world.measures():
        got = world.measure(measure)
        assert not got.passed, got


def test_two_layer_gt_is_the_front_layers_as_today(camera_for):
    # flat, the front is the visible layer: mask and heatmaps match the single sheet's, and the
    # flex's own segmentation (both layers rendered) agrees with the mask
    from tracer_bt.robots.world import render_frame

    maps = {}
    for options in (FLAT, TWO):
        world, model, data = build("cloth_hat", options=options)
        frame = render_frame(camera_for(model), data)
        mask = world.object_mask(frame)
        maps[options.layers] = (mask, world.affordance_map(frame, "grasp_sleeve"))
        flex = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, "obj_cloth")
        seg = frame.segmentation == model.ngeom + flex  # flexes are numbered after the geoms
        assert (mask & seg).sum() / (mask | seg).sum() > 0.9
    (mask1, heat1), (mask2, heat2) = maps[1], maps[2]
    assert (mask1 & mask2).sum() / (mask1 | mask2).sum() > 0.97
    assert heat2.max() > 0.7 and np.abs(heat1 - heat2).mean() < 0.01
