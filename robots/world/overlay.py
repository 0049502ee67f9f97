"""Pictures of a scene's ground truth for a person: mask, regions and heatmaps over the RGB."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from tracer_bt.robots.world.gt import project

from tracer_bt.protocols import CameraFrame

if TYPE_CHECKING:
    from tracer_bt.robots.world.world import World

__all__ = ["overlay_sheet"]


def _label(img: np.ndarray, text: str) -> np.ndarray:
    import cv2

    cv2.rectangle(img, (0, 0), (img.shape[1], 18), (0, 0, 0), -1)
    cv2.putText(img, text, (4, 13), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 1, cv2.LINE_AA)
    return img


def _regions_panel(world: World, frame: CameraFrame) -> np.ndarray:
    import cv2

    img = frame.rgb.copy()
    mask = world.object_mask(frame)
    img[mask] = (0.6 * img[mask] + 0.4 * np.array([255, 255, 255])).astype(np.uint8)
    rng = np.random.default_rng(0)
    for name in world.regions():
        colour = tuple(int(c) for c in rng.integers(40, 255, 3))
        uv, _ = project(world.region_points(name), frame)
        for u, v in uv:
            cv2.circle(img, (int(round(u)), int(round(v))), 2, colour, -1)
        c = uv.mean(axis=0)
        cv2.putText(
            img,
            name,
            (int(c[0]), int(c[1])),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.35,
            colour,
            1,
            cv2.LINE_AA,
        )
    return _label(img, "mask + regions")


def _heat_panel(frame: CameraFrame, heat: np.ndarray, title: str) -> np.ndarray:
    import cv2

    colour = cv2.applyColorMap((heat * 255).astype(np.uint8), cv2.COLORMAP_JET)[..., ::-1]
    alpha = (0.7 * heat)[..., None]
    img = (frame.rgb * (1 - alpha) + colour * alpha).astype(np.uint8)
    return _label(img, title)


def overlay_sheet(
    world: World, frame: CameraFrame, columns: int = 3, panel: tuple[int, int] = (320, 240)
) -> np.ndarray:
    """A contact sheet (H, W, 3) uint8 RGB: the image, mask + regions, each applicable heatmap."""
    import cv2

    panels = [
        _label(frame.rgb.copy(), f"{world.object_name} seed {world.seed} {world.texture}"),
        _regions_panel(world, frame),
    ]
    for affordance, regions in sorted(world.built.odef.affordances.items()):
        if regions:
            panels.append(_heat_panel(frame, world.affordance_map(frame, affordance), affordance))
    panels = [cv2.resize(p, panel, interpolation=cv2.INTER_AREA) for p in panels]
    while len(panels) % columns:
        panels.append(np.zeros_like(panels[0]))
    rows = [np.concatenate(panels[i : i + columns], axis=1) for i in range(0, len(panels), columns)]
    return np.concatenate(rows, axis=0)
