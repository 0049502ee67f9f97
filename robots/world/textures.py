"""Procedural and file textures for cloth: the paper's point is that patterns break perception.

Every texture is an (H, W, 3) uint8 RGB image made from a seeded generator, so a scene's look is
reproducible from its seed. Kinds: solid, stripes, plaid, dots, print (scattered motifs), noise
(smoothed colour noise), or any image file path.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["TEXTURES", "make_texture", "texture_kind"]

TEXTURES = ("solid", "stripes", "plaid", "dots", "print", "noise")
SIZE = 256


def _colour(rng: np.random.Generator) -> np.ndarray:
    """A saturated-enough RGB colour (3,) uint8 from HSV."""
    import cv2

    hsv = np.array(
        [[[rng.integers(0, 180), rng.integers(90, 255), rng.integers(90, 250)]]], dtype=np.uint8
    )
    return cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0]


def texture_kind(texture: str | None, rng: np.random.Generator) -> str:
    """The kind to draw: ``texture`` if given (a kind or a file path), else a random kind."""
    if texture is None:
        return TEXTURES[int(rng.integers(len(TEXTURES)))]
    if texture in TEXTURES or Path(texture).is_file():
        return texture
    from tracer_bt.errors import did_you_mean

    hint = did_you_mean(texture, TEXTURES)
    raise ValueError(
        f"texture {texture!r} is neither a kind nor an existing file"
        f"{' (' + hint + ')' if hint else ''}; kinds: {', '.join(TEXTURES)}"
    )


def make_texture(kind: str, rng: np.random.Generator, size: int = SIZE) -> np.ndarray:
    """Draw a texture image (size, size, 3) uint8 RGB of ``kind`` (or load it from a file)."""
    import cv2

    if kind not in TEXTURES:
        bgr = cv2.imread(str(kind), cv2.IMREAD_COLOR)
        if bgr is None:
            raise ValueError(f"cannot read texture image {kind!r}")
        return cv2.resize(
            cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), (size, size), interpolation=cv2.INTER_AREA
        )
    base, ink = _colour(rng), _colour(rng)
    img = np.empty((size, size, 3), np.uint8)
    img[:] = base
    yy, xx = np.mgrid[0:size, 0:size]
    if kind == "stripes":
        period = int(rng.integers(12, 40))
        img[(xx + yy * float(rng.uniform(-0.3, 0.3))).astype(int) % period < period // 2] = ink
    elif kind == "plaid":
        period, width = int(rng.integers(24, 64)), int(rng.integers(4, 12))
        third = _colour(rng)
        rows, cols = (yy % period) < width, (xx % period) < width
        img[rows] = ink
        img[cols] = (0.5 * img[cols] + 0.5 * ink).astype(np.uint8)
        img[(yy % period == period // 2) | (xx % period == period // 2)] = third
    elif kind == "dots":
        period = int(rng.integers(16, 40))
        radius = period * float(rng.uniform(0.15, 0.35))
        cy, cx = (yy % period) - period / 2, (xx % period) - period / 2
        img[np.hypot(cx, cy) < radius] = ink
    elif kind == "print":
        for _ in range(int(rng.integers(25, 60))):
            centre = tuple(int(c) for c in rng.integers(0, size, 2))
            colour = tuple(int(c) for c in _colour(rng))
            axes = tuple(int(a) for a in rng.integers(4, 20, 2))
            cv2.ellipse(img, centre, axes, float(rng.uniform(0, 180)), 0, 360, colour, -1)
    elif kind == "noise":
        small = rng.integers(0, 255, (8, 8, 3)).astype(np.uint8)
        noise = cv2.resize(small, (size, size), interpolation=cv2.INTER_CUBIC)
        img = (0.5 * img + 0.5 * noise).astype(np.uint8)
    return img
