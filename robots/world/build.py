"""Add an object to a cell spec: the cloth as a flex, its texture, fixtures, grasp equalities.

The cloth is a ``flexcomp type="direct"`` (one body with 3 slide joints per vertex) parsed from a
small MJCF string and attached to the cell spec under the prefix ``obj_``. Its points are given
in world coordinates (flat rest shape, already placed), so a vertex's rest position is its body
position and its slide ``qpos`` is its displacement. ``<edge equality="true"/>`` keeps the edges
at rest length with any integrator (the cell uses implicitfast); ``selfcollide="auto"`` lets a
folded layer rest on the one below. Grasp equalities (``connect``) are declared inactive here,
``GRASP_SLOTS`` per gripper, and retargeted at run time by ``tracer_bt.robots.world.grasp`` (MuJoCo
cannot
add equalities after compile).

With ``layers=2`` a garment that has seams (``ObjectDef.seams``) is two sheets in the same flex:
the garment's mesh (its interior lattice ``WorldOptions.layer_mesh_scale`` coarser, the outline as
a single sheet's) is the front, a copy of its non-seam vertices the back, two vertex radii
below it, the seam vertices shared half way (``tracer_bt.robots.world.mesh.weld_layers``). Its
vertex radius is ``WorldOptions.layer_radius`` (1 mm, a third of the sheet's): each layer is a
third as thick, so a crease asks the outer layer for a third of the extra length (pi x the gap)
that its seams, tied to the inner layer, cannot give. The
front rests on the back through the flex's self-contacts (about 5 per front triangle, which is
what the back layer costs); MuJoCo 4.0.1 has no flex ``internal`` attribute to set. The
regions' predicates pick both layers' vertices (same flat coordinates); keypoints are front
vertices.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from tracer_bt.robots.world.mesh import Mesh2D, seam_vertices, triangulate, weld_layers
from tracer_bt.robots.world.objects import CURTAIN_ROD, TISSUE_BOX, ObjectDef

if TYPE_CHECKING:
    import mujoco
    from tracer_bt.robots.world.randomise import Placement

__all__ = [
    "ARMS",
    "BuiltObject",
    "FLEX_NAME",
    "GRASP_SLOTS",
    "LAYER_RADIUS",
    "PREFIX",
    "add_object",
    "has_layers",
    "table_xy",
]

PREFIX = "obj_"
FLEX_NAME = "cloth"
GRASP_SLOTS = 3
ARMS = ("left", "right")
RADIUS = 0.003  # [m] flex vertex radius: the cloth's half thickness for contacts
# Collision bit of the cloth and of what it touches (its floor plane, box, rod). The cell uses
# bits 1 (table, floor) and 2 (fingers, palms), so the cloth collides with neither the table box
# (a plane at z = 0 stands in for it: a flex on a plane makes one contact per vertex, on a box
# about three per triangle, which made grasped cloth 1.6x slower) nor the fingers (a grasp is an
# equality; fingers pressing the cloth into the table dragged and crumpled it).
CLOTH_BIT = 4
# [m] a two-layer garment's vertex radius (WorldOptions.layer_radius's default). Its front lies two
# radii over its back, flat: the distance at which their contacts (vertex radius plus element
# radius) hold them, so they start touching, not pressed (a larger rest gap sags to it anyway:
# tried 8 and 10 mm at the sheet's radius). At the sheet's 3 mm (a 6 mm gap) a folded hood puffed
# up into a pillow and folded sleeves stood on edge: at a crease the outer layer needs pi x gap
# more length than the inner one and the seams, shared by both, do not give it
# (docs/world.md, "Two-layer garments"); 1.5 mm still left sleeves standing and bulky final folds.
LAYER_RADIUS = 0.001


@dataclass
class BuiltObject:
    """What ``add_object`` put into the spec, in terms the world needs after compile."""

    odef: ObjectDef
    mesh: Mesh2D  # nominal flat mesh (u, v) [m]; a LayeredMesh for a two-layer garment
    flat_uv: np.ndarray  # (n, 2) scaled flat coordinates [m]
    rest: np.ndarray  # (n, 3) world rest positions [m]
    regions: dict[str, np.ndarray]  # region -> vertex indices
    keypoints: dict[str, int]  # keypoint -> vertex index
    grasp_equalities: dict[str, list[str]]  # arm -> equality names
    fixture_equalities: list[str] = field(default_factory=list)
    ring_joints: list[str] = field(default_factory=list)  # curtain rings' slide joints
    ring_vertices: list[int] = field(default_factory=list)  # the cloth vertex each ring holds
    flex_name: str = PREFIX + FLEX_NAME
    heights: np.ndarray | None = None  # (n,) [m] over the back layer, flat (two layers only)
    radius: float = RADIUS  # [m] the flex's vertex radius: a layer's half thickness

    @property
    def flat_heights(self) -> np.ndarray:
        """(n,) [m] each vertex's height over the lowest layer in the flat state (0: a sheet)."""
        return np.zeros(len(self.flat_uv)) if self.heights is None else self.heights


def _place(odef: ObjectDef, uv: np.ndarray, placement: Placement, radius: float) -> np.ndarray:
    """World rest positions (n, 3) of scaled flat points for the object's mount."""
    n = len(uv)
    if odef.mount == "box":
        x0, y0 = placement.centre
        return np.stack([np.full(n, x0), y0 + uv[:, 0], 0.006 + uv[:, 1]], axis=1)
    if odef.mount == "rod":
        y0 = placement.centre[1]
        top = CURTAIN_ROD["height"] - 0.01
        return np.stack(
            [np.full(n, CURTAIN_ROD["x"]), y0 + uv[:, 0], top - (uv[:, 1].max() - uv[:, 1])], axis=1
        )
    return np.column_stack([table_xy(uv, placement), np.full(n, radius + 0.001)])


def table_xy(uv: np.ndarray, placement: Placement) -> np.ndarray:
    """World (x, y) (n, 2) [m] of flat points on the table: v along +x, u along +y, then yaw."""
    c, s = np.cos(placement.yaw), np.sin(placement.yaw)
    x = placement.centre[0] + c * uv[:, 1] - s * uv[:, 0]
    y = placement.centre[1] + s * uv[:, 1] + c * uv[:, 0]
    return np.stack([x, y], axis=1)


def _flex_xml(
    points: np.ndarray, triangles: np.ndarray, texcoord: np.ndarray, mass: float, radius: float
) -> str:
    fmt = " ".join
    return f"""<mujoco><worldbody>
  <flexcomp name="{FLEX_NAME}" type="direct" dim="2" radius="{radius}" mass="{mass}"
      point="{fmt(f"{p:.5f}" for p in points.ravel())}"
      element="{fmt(str(i) for i in triangles.ravel())}"
      texcoord="{fmt(f"{t:.4f}" for t in texcoord.ravel())}" rgba="1 1 1 1">
    <edge equality="true" damping="0.002"/>
    <contact selfcollide="auto" contype="{CLOTH_BIT}" conaffinity="{CLOTH_BIT}" condim="3"
        friction="0.9 0.005 0.0001" solref="0.005 1" solimp="0.95 0.99 0.0001"/>
  </flexcomp>
</worldbody></mujoco>"""


def _connect(spec: mujoco.MjSpec, name: str, body1: str, body2: str, *, active: bool) -> None:
    """Declare a ``connect`` equality between two bodies (anchors computed at compile)."""
    import mujoco

    spec.add_equality(
        name=name,
        type=mujoco.mjtEq.mjEQ_CONNECT,
        objtype=mujoco.mjtObj.mjOBJ_BODY,
        name1=body1,
        name2=body2,
        data=np.zeros(12),
        active=active,
        solref=[0.01, 1.0],
    )


def _add_tissue_box(spec: mujoco.MjSpec, centre: tuple[float, float]) -> None:
    """A fixed box, open slot on top (along y), walls that the tissue collides with."""
    import mujoco

    b = TISSUE_BOX
    body = spec.worldbody.add_body(name=PREFIX + "tissue_box", pos=[centre[0], centre[1], 0.0])
    wall, h = b["wall"], b["height"]
    half_gap = b["slot"] / 2 + wall

    def add(size: list, pos: list, **kw) -> None:
        body.add_geom(
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=size,
            pos=pos,
            rgba=[0.85, 0.85, 0.9, 1.0],
            contype=CLOTH_BIT | 1,
            conaffinity=CLOTH_BIT | 1,
            **kw,
        )

    add([b["half_x"], b["half_y"], 0.003], [0, 0, 0.003], name=PREFIX + "box_floor")
    span = (b["half_x"] - half_gap) / 2
    for side in (-1, 1):  # slot walls, outer walls, end walls, and the top plates
        add([wall / 2, b["half_y"], h / 2], [side * (half_gap - wall / 2), 0, h / 2])
        add([wall / 2, b["half_y"], h / 2], [side * (b["half_x"] - wall / 2), 0, h / 2])
        add([b["half_x"], wall / 2, h / 2], [0, side * (b["half_y"] - wall / 2), h / 2])
        add([span, b["half_y"], wall / 2], [side * (half_gap + span), 0, h - wall / 2])


def _add_rod(
    spec: mujoco.MjSpec,
    built_rest: np.ndarray,
    top: np.ndarray,
    centre_y: float,
    built: BuiltObject,
) -> None:
    import mujoco

    x, z = CURTAIN_ROD["x"], CURTAIN_ROD["height"]
    spec.worldbody.add_geom(
        name=PREFIX + "rod",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[x, centre_y - 0.3, z, x, centre_y + 0.3, z],
        size=[0.006],
        rgba=[0.6, 0.6, 0.6, 1],
        contype=0,
        conaffinity=0,
    )
    for k, i in enumerate(top):
        ring = spec.worldbody.add_body(name=f"{PREFIX}ring_{k}", pos=list(built_rest[i]))
        ring.add_joint(
            name=f"{PREFIX}ring_{k}",
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=[0, 1, 0],
            damping=0.05,
            frictionloss=0.002,
            range=[-0.3, 0.3],
        )
        ring.add_geom(
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[0.008],
            mass=0.005,
            contype=0,
            conaffinity=0,
            rgba=[0.4, 0.4, 0.4, 1],
        )
        name = f"{PREFIX}ring_hold_{k}"
        _connect(spec, name, f"{PREFIX}ring_{k}", f"{PREFIX}{FLEX_NAME}_{i}", active=True)
        built.fixture_equalities.append(name)
        built.ring_joints.append(f"{PREFIX}ring_{k}")
        built.ring_vertices.append(int(i))


def has_layers(odef: ObjectDef) -> bool:
    """Whether ``layers=2`` makes ``odef`` two sheets: a garment with seams lying on the table."""
    return bool(odef.seams) and odef.mount == "table"


def _layered(mesh: Mesh2D, odef: ObjectDef, gap: float) -> tuple[Mesh2D, np.ndarray]:
    """The two-layer mesh of a garment with seams and its flat heights, front ``gap`` up."""
    mesh = weld_layers(mesh, seam_vertices(mesh.points, odef.rings[0], odef.seams))
    heights = np.where(mesh.back, 0.0, gap)
    heights[mesh.seam] = gap / 2
    return mesh, heights


def add_object(
    spec: mujoco.MjSpec,
    odef: ObjectDef,
    placement: Placement,
    texture: np.ndarray,
    layers: int = 1,
    interior: float = 1.0,
    layer_radius: float = LAYER_RADIUS,
) -> BuiltObject:
    """Add ``odef`` to ``spec`` at ``placement`` with ``texture`` (H, W, 3) uint8 RGB.

    ``layers=2`` makes a garment with seams two sheets sewn together (module doc), its mesh's
    interior lattice ``interior`` times coarser than the outline's samples, its vertex radius
    ``layer_radius`` [m]; an object without seams stays one sheet (both unused).
    """
    import mujoco

    for arm in ARMS:
        if spec.body(f"{arm}_gripper") is None:
            raise ValueError(
                f"spec has no body '{arm}_gripper': make_world needs the cell's "
                "gripper bodies left_gripper and right_gripper (docs/contracts.md)"
            )
    if layers not in (1, 2):
        raise ValueError(f"layers must be 1 or 2, got {layers}")
    mesh, heights, radius = triangulate(list(odef.rings), odef.spacing), None, RADIUS
    if layers == 2 and has_layers(odef):
        mesh = triangulate(list(odef.rings), odef.spacing, interior * odef.spacing)
        radius = layer_radius
        mesh, heights = _layered(mesh, odef, 2 * radius)
    uv = mesh.points * placement.scale
    rest = _place(odef, uv, placement, radius)
    if heights is not None:
        rest[:, 2] += heights
    lo, span = uv.min(axis=0), np.ptp(uv, axis=0)
    texcoord = (uv - lo) / span.max()
    child = mujoco.MjSpec.from_string(_flex_xml(rest, mesh.triangles, texcoord, odef.mass, radius))
    spec.attach(child, frame=spec.worldbody.add_frame(), prefix=PREFIX)
    spec.worldbody.add_geom(
        name=PREFIX + "floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0.45, 0.6, 0.01],
        pos=[0.55, 0.0, 0.0],
        group=4,
        rgba=[0, 0, 0, 0],
        contype=CLOTH_BIT,
        conaffinity=CLOTH_BIT,
        friction=[0.8, 0.005, 0.0001],
    )

    tex_name, mat_name = PREFIX + "cloth_tex", PREFIX + "cloth_mat"
    tex = spec.add_texture(
        name=tex_name,
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        width=texture.shape[1],
        height=texture.shape[0],
        nchannel=3,
    )
    tex.data = np.ascontiguousarray(texture[::-1]).tobytes()
    mat = spec.add_material(name=mat_name, specular=0.05, shininess=0.1)
    textures = [""] * len(mat.textures) if len(mat.textures) else [""] * 10
    textures[int(mujoco.mjtTextureRole.mjTEXROLE_RGB)] = tex_name
    mat.textures = textures
    flex = spec.flex(PREFIX + FLEX_NAME)
    flex.material = mat_name

    regions = {name: np.flatnonzero(fn(mesh.points)) for name, fn in odef.regions.items()}
    keypoints = {
        name: int(np.argmin(np.hypot(*(mesh.points - np.asarray(p)).T)))
        for name, p in odef.keypoints.items()
    }
    grasp = {}
    for arm in ARMS:
        grasp[arm] = []
        for k in range(GRASP_SLOTS):
            name = f"{PREFIX}{arm}_grasp_{k}"  # retargeted to a vertex at grasp time
            _connect(spec, name, f"{arm}_gripper", f"{PREFIX}{FLEX_NAME}_0", active=False)
            grasp[arm].append(name)
    built = BuiltObject(
        odef=odef,
        mesh=mesh,
        flat_uv=uv,
        rest=rest,
        regions=regions,
        keypoints=keypoints,
        grasp_equalities=grasp,
        heights=heights,
        radius=radius,
    )
    if odef.mount == "box":
        _add_tissue_box(spec, placement.centre)
    elif odef.mount == "rod":
        top = np.flatnonzero(uv[:, 1] >= uv[:, 1].max() - 1e-6)
        _add_rod(spec, rest, top, placement.centre[1], built)
    return built
