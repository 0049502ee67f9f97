"""Heatmap overlays with the chosen pick and place points, saved as PNG for the run folder.

A failed fold is explained by looking at what the skill saw: the camera image under each
affordance heatmap, the candidate regions' outlines, and the pixels it chose (pick: filled
circle, place: cross, an arrow from each arm's pick to its place; ``L`` / ``R`` for the arm).
The heat is drawn opaque enough to read at a glance (a floor of opacity wherever there is heat,
more where it is hotter) and a colour bar on the right gives the scale.
"""

from __future__ import annotations

import concurrent.futures
import threading
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "colour_bar",
    "flush_overlays",
    "heat_overlay",
    "save_in_background",
    "save_pick_place_overlay",
]

_ARM_COLOURS = {"left": (255, 80, 40), "right": (40, 160, 255)}  # RGB


def heat_overlay(
    rgb: np.ndarray, heat: np.ndarray, alpha: float = 0.75, floor: float = 0.3
) -> np.ndarray:
    """Blend a JET-coloured heatmap (H, W) in [0, 1] onto an RGB image (H, W, 3) uint8.

    Args:
        rgb: the camera image.
        heat: the heatmap, resized to the image when its size differs.
        alpha: opacity of the hottest heat.
        floor: opacity of the faintest visible heat (above 2 %), so weak heat still shows.
    """
    import cv2

    heat8 = np.clip(np.asarray(heat, dtype=np.float32) * 255.0, 0, 255).astype(np.uint8)
    if heat8.shape != rgb.shape[:2]:
        heat8 = cv2.resize(heat8, (rgb.shape[1], rgb.shape[0]), interpolation=cv2.INTER_LINEAR)
    colour = cv2.cvtColor(cv2.applyColorMap(heat8, cv2.COLORMAP_JET), cv2.COLOR_BGR2RGB)
    level = heat8.astype(np.float32) / 255.0
    weight = np.where(level > 0.02, floor + (alpha - floor) * level, 0.0)[..., None]
    return (rgb.astype(np.float32) * (1 - weight) + colour.astype(np.float32) * weight).astype(
        np.uint8
    )


def colour_bar(height: int, width: int = 46) -> np.ndarray:
    """A vertical JET scale (1 at the top, 0 at the bottom) with tick labels, (height, width, 3)."""
    import cv2

    bar = np.full((height, width, 3), 255, np.uint8)
    top, bottom = 22, height - 8
    ramp = np.linspace(255, 0, max(bottom - top, 2)).astype(np.uint8)[:, None]
    strip = cv2.applyColorMap(np.repeat(ramp, 12, axis=1), cv2.COLORMAP_JET)
    bar[top:bottom, 4:16] = cv2.cvtColor(strip, cv2.COLOR_BGR2RGB)
    cv2.putText(bar, "heat", (2, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1)
    for value in (1.0, 0.5, 0.0):
        y = int(round(top + (1.0 - value) * (bottom - top - 1)))
        cv2.line(bar, (16, y), (19, y), (0, 0, 0), 1)
        cv2.putText(bar, f"{value:.1f}", (21, y + 4), cv2.FONT_HERSHEY_SIMPLEX, 0.33, (0, 0, 0), 1)
    return bar


def _panel(
    rgb: np.ndarray,
    heat: np.ndarray,
    title: str,
    threshold: float,
    points: Mapping[str, tuple[int, int]],
    marker: str,
) -> np.ndarray:
    import cv2

    img = heat_overlay(rgb, heat).copy()
    binary = (np.asarray(heat) >= threshold).astype(np.uint8)
    contours, _ = cv2.findContours(binary, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    cv2.drawContours(img, contours, -1, (255, 255, 255), 1)
    for arm, (u, v) in points.items():
        c = _ARM_COLOURS.get(arm, (255, 255, 0))
        if marker == "pick":
            cv2.circle(img, (u, v), 6, c, -1)
            cv2.circle(img, (u, v), 6, (0, 0, 0), 1)
        else:
            cv2.drawMarker(img, (u, v), c, cv2.MARKER_CROSS, 14, 2)
        cv2.putText(img, arm[0].upper(), (u + 7, v - 7), cv2.FONT_HERSHEY_SIMPLEX, 0.5, c, 2)
    cv2.putText(img, title, (8, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (255, 255, 255), 2)
    return img


def save_pick_place_overlay(
    path: Path,
    rgb: np.ndarray,
    pick_heat: np.ndarray,
    place_heat: np.ndarray,
    picks: Mapping[str, tuple[int, int]],
    places: Mapping[str, tuple[int, int]],
    titles: tuple[str, str] = ("pick", "place"),
    threshold: float = 0.5,
) -> Path:
    """Save [pick heatmap + picks | place heatmap + places + arrows | colour bar] as a PNG.

    Returns:
        The path written (parents are created).
    """
    import cv2

    left = _panel(rgb, pick_heat, titles[0], threshold, picks, "pick")
    right = _panel(rgb, place_heat, titles[1], threshold, places, "place")
    for arm, start in picks.items():
        if arm in places:
            for img in (left, right):
                cv2.arrowedLine(img, start, places[arm], _ARM_COLOURS.get(arm, (255, 255, 0)), 2)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    image = np.concatenate([left, right, colour_bar(left.shape[0])], axis=1)
    if not cv2.imwrite(str(path), cv2.cvtColor(image, cv2.COLOR_RGB2BGR)):
        raise OSError(f"could not write overlay image {path}")
    return path


_POOL: concurrent.futures.ThreadPoolExecutor | None = None
_PENDING: list[concurrent.futures.Future] = []
_LOCK = threading.Lock()


def save_in_background(path: Path, *args: Any, **kwargs: Any) -> concurrent.futures.Future:
    """:func:`save_pick_place_overlay` on a worker thread (drawing + PNG ~20 ms, off the tick).

    The arrays passed must not be changed afterwards (a skill passes a fresh frame's image and
    fresh heatmaps).
    """
    global _POOL
    with _LOCK:
        if _POOL is None:
            _POOL = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="tracer-overlay")
        future = _POOL.submit(save_pick_place_overlay, path, *args, **kwargs)
        _PENDING[:] = [f for f in _PENDING if not f.done()] + [future]
    return future


def flush_overlays(timeout_s: float = 10.0) -> None:
    """Wait until every overlay submitted so far is written (end of a run, tests)."""
    with _LOCK:
        pending = list(_PENDING)
    concurrent.futures.wait(pending, timeout=timeout_s)
