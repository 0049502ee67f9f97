"""How a scene is drawn: randomisation of placement, deformation, lights and camera, the grasp
model and the GT heatmaps' softness (``WorldOptions``).

The simulated session builds it from ``--set world.FIELD=VALUE`` settings (``world.grasp.*``
fill the nested :class:`~tracer_bt.robots.world.grasp.GraspOptions`); ``make_world`` and the
World read it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from tracer_bt.robots.world.build import LAYER_RADIUS
from tracer_bt.robots.world.grasp import GraspOptions

__all__ = ["WorldOptions"]


@dataclass(frozen=True)
class WorldOptions:
    """Scene randomisation and grasp model (defaults: mild, the tasks can handle them).

    Attributes:
        max_yaw_deg: placement yaw range +- [deg].
        jitter: placement offset range +- [m] around the workspace centre.
        fold_probability: chance of a corner folded over at the start.
        wrinkle_probability: chance of a wrinkle band at the start.
        light_jitter: relative jitter of the lights' intensity and position.
        camera_jitter: +- [m] offset of ``ego_camera`` (0: off; the hand-eye file stays nominal,
            so a jittered camera also models a calibration error).
        grasp: the grasp model.
        heatmap_tau_px: sigmoid temperature [px at 640 wide] of the GT soft masks.
        mesh_scale: multiplies the object's mesh spacing (0.7 gives about twice the vertices:
            finer folds, slower physics).
        layers: 1 (every object a single sheet) or 2 (tops, dresses, pants, shorts and the
            hoodie are a front and a back layer sewn at the seams; the other objects stay one
            sheet). See docs/world.md, "Two-layer garments".
        layer_mesh_scale: a two-layer garment's interior lattice is this much coarser than its
            outline's samples, which stay the single sheet's (single sheets ignore it). 1.4:
            both layers hold 1.1-1.2x the sheet's vertices, not 1.7-1.8x, and the contacts
            between them cost about 2x less (docs/world.md, "Two-layer garments").
        layer_radius: a two-layer garment's flex vertex radius [m], each layer's half
            thickness (the front lies two radii over the back). 1 mm, a third of a single
            sheet's, so folded hoods and sleeves lie down (at the sheet's 3 mm a folded hood
            puffed up and folded sleeves stood on edge).
    """

    max_yaw_deg: float = 12.0
    jitter: float = 0.04
    fold_probability: float = 0.2
    wrinkle_probability: float = 0.5
    light_jitter: float = 0.2
    camera_jitter: float = 0.0
    grasp: GraspOptions = field(default_factory=GraspOptions)
    heatmap_tau_px: float = 3.0
    mesh_scale: float = 1.0
    layers: int = 1
    layer_mesh_scale: float = 1.4
    layer_radius: float = LAYER_RADIUS
