"""Flat objects that lie on the table: towel, mask, hat, bag, socks, tie.

The towel is a multi-step object (flatten, then fold far edge to near edge); the others are
single-step objects whose one affordance (hang, pick, clip, roll, grasp_strap) is a region of a
simple cloth outline: a mask's ear straps, a cap's crown, a tote's handle loop (a hole in the
mesh), a sock's cuff, a tie's wide blade for rolling.
"""

from __future__ import annotations

import numpy as np
from tracer_bt.robots.world.objects.base import ObjectDef, band_u, box, disc

from tracer_bt.vocabulary import object_spec

__all__ = ["towel", "mask", "hat", "bag", "socks", "tie"]


def towel() -> ObjectDef:
    """``towel``: 0.36 x 0.28 m hand towel; corners, edges and the centre line."""
    w2, length, r = 0.18, 0.28, 0.04
    outline = np.array([(-w2, 0.0), (w2, 0.0), (w2, length), (-w2, length)])
    regions = {
        "far_left": disc(w2, length, r),
        "far_right": disc(-w2, length, r),
        "near_left": disc(w2, 0.0, r),
        "near_right": disc(-w2, 0.0, r),
        "near_edge": box(-w2, w2, -0.01, 0.03),
        "far_edge": box(-w2, w2, length - 0.03, length),
        "center_line": band_u(0.03, 0.03, length - 0.03),
    }
    far, near = ("far_left", "far_right"), ("near_left", "near_right")
    return ObjectDef(
        name="towel",
        rings=(outline,),
        spacing=0.026,
        regions=regions,
        affordances={
            "pick": far,
            "grasp_shoulder": far,
            "place": near,
            "put_hem": ("near_edge",),
            "put_center": ("center_line",),
            "hang": far,
        },
        keypoints={
            "far_left": (w2 - 0.01, length - 0.01),
            "far_right": (-w2 + 0.01, length - 0.01),
            "near_left": (w2 - 0.01, 0.01),
            "near_right": (-w2 + 0.01, 0.01),
        },
        facts=object_spec("towel").facts(),
        measures=("final_fold",),
        fold_pairs=(("far_left", "near_left"), ("far_right", "near_right")),
        coverage_band=(0.3, 0.7),
        mass=0.12,
    )


def _single(
    name: str,
    outline: np.ndarray,
    regions: dict,
    affordances: dict,
    *,
    spacing: float,
    measure: str = "lifted",
    holes: tuple = (),
    mass: float = 0.05,
    scale: tuple[float, float] = (0.9, 1.1),
) -> ObjectDef:
    return ObjectDef(
        name=name,
        rings=(outline, *holes),
        spacing=spacing,
        regions=regions,
        affordances=affordances,
        facts=object_spec(name).facts(),
        measures=(measure,),
        mass=mass,
        scale_range=scale,
    )


def mask() -> ObjectDef:
    """``mask``: a 0.17 x 0.10 m face mask with ear straps as side tabs; ``hang`` = straps."""
    w2, h, t = 0.085, 0.10, 0.05
    outline = np.array(
        [
            (-w2, 0.0),
            (w2, 0.0),
            (w2, 0.035),
            (w2 + t, 0.035),
            (w2 + t, 0.065),
            (w2, 0.065),
            (w2, h),
            (-w2, h),
            (-w2, 0.065),
            (-w2 - t, 0.065),
            (-w2 - t, 0.035),
            (-w2, 0.035),
        ]
    )
    regions = {
        "left_strap": box(w2 + 0.01, w2 + t + 0.01, 0.0, h),
        "right_strap": box(-w2 - t - 0.01, -w2 - 0.01, 0.0, h),
        "center": disc(0.0, h / 2, 0.03),
    }
    straps = ("left_strap", "right_strap")
    return _single(
        "mask",
        outline,
        regions,
        {"hang": straps, "grasp_strap": straps, "pick": ("center",)},
        spacing=0.014,
        mass=0.02,
    )


def hat() -> ObjectDef:
    """``hat``: a cap seen from above: round crown (far) and a brim bulging towards the robot."""
    t = np.radians(np.arange(0, 360, 12))
    r = 0.09 + 0.055 * np.clip(-np.sin(t), 0, None)
    outline = np.stack([r * np.cos(t), 0.15 + r * np.sin(t)], axis=1)
    regions = {"crown": disc(0.0, 0.19, 0.05), "brim": disc(0.0, 0.03, 0.05)}
    return _single(
        "hat",
        outline,
        regions,
        {"grasp_hat": ("crown",), "hang": ("crown",), "pick": ("brim",)},
        spacing=0.022,
        mass=0.06,
    )


def bag() -> ObjectDef:
    """``bag``: a 0.28 x 0.24 m tote with one handle loop (a hole in the mesh)."""
    w2, h = 0.14, 0.24
    outline = np.array(
        [
            (-w2, 0.0),
            (w2, 0.0),
            (w2, h),
            (0.08, h),
            (0.08, h + 0.10),
            (-0.08, h + 0.10),
            (-0.08, h),
            (-w2, h),
        ]
    )
    hole = np.array([(-0.05, h + 0.005), (0.05, h + 0.005), (0.05, h + 0.07), (-0.05, h + 0.07)])
    regions = {
        "handle": box(-0.08, 0.08, h + 0.01, h + 0.11),
        "opening": box(-w2, w2, h - 0.03, h + 0.005),
        "body": box(-w2, w2, 0.0, h),
    }
    return _single(
        "bag",
        outline,
        regions,
        {
            "grasp_strap": ("handle",),
            "hang": ("handle",),
            "pick": ("handle",),
            "clip": ("opening",),
        },
        spacing=0.022,
        holes=(hole,),
        mass=0.1,
    )


def socks() -> ObjectDef:
    """``socks``: one sock laid flat (leg up, foot to the left); ``clip`` / ``pick`` = cuff."""
    outline = np.array(
        [
            (-0.035, 0.20),
            (-0.035, 0.0),
            (0.08, 0.0),
            (0.10, 0.01),
            (0.11, 0.035),
            (0.10, 0.06),
            (0.08, 0.07),
            (0.035, 0.07),
            (0.035, 0.20),
        ]
    )
    regions = {
        "cuff": box(-0.04, 0.04, 0.175, 0.21),
        "toe": disc(0.095, 0.035, 0.03),
        "heel": disc(-0.02, 0.015, 0.03),
    }
    return _single(
        "socks",
        outline,
        regions,
        {"clip": ("cuff",), "pick": ("cuff",), "hang": ("cuff",), "roll": ("toe",)},
        spacing=0.015,
        mass=0.03,
    )


def tie() -> ObjectDef:
    """``tie``: a 0.46 m tie across the table (along u); ``roll`` starts at the wide blade."""
    outline = np.array(
        [(-0.23, 0.035), (-0.20, 0.0), (0.20, 0.017), (0.23, 0.035), (0.20, 0.053), (-0.20, 0.07)]
    )
    regions = {
        "wide_end": box(-0.24, -0.17, -0.01, 0.08),
        "narrow_end": box(0.17, 0.24, 0.0, 0.07),
        "middle": box(-0.04, 0.04, 0.0, 0.07),
    }
    return _single(
        "tie",
        outline,
        regions,
        {"roll": ("wide_end",), "pick": ("middle",), "hang": ("middle",), "clip": ("narrow_end",)},
        spacing=0.016,
        measure="rolled",
        mass=0.04,
    )
