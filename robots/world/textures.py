"""Procedural and file textures for cloth: the paper's point is that patterns break perception.

Every texture is an (H, W, 3) uint8 RGB image made from a seeded generator, so a scene's look is
reproducible from its seed. Kinds: solid, stripes, plaid, dots, print (scattered motifs), noise
(smoothed colour noise), or an image file (PNG, JPEG, BMP, GIF or WebP).

An image file is checked before it is decoded: its header must say one of those formats, and a
side of at most :data:`MAX_IMAGE_SIDE` pixels (a 20000 x 20000 PNG would decode into 1.2 GB).
Problems are :class:`TextureError` (a ``ValueError`` and a ``TracerError``: one line, exit 2).
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from tracer_bt.errors import TracerError

__all__ = [
    "MAX_IMAGE_SIDE",
    "TEXTURES",
    "TextureError",
    "image_size",
    "make_texture",
    "texture_kind",
]

TEXTURES = ("solid", "stripes", "plaid", "dots", "print", "noise")
SIZE = 256
#: Largest width or height of a texture image file [px], checked before decoding.
MAX_IMAGE_SIDE = 4096


class TextureError(TracerError, ValueError):
    """A texture that is neither a kind nor a readable image file of a sensible size."""


def _jpeg_size(head: bytes) -> tuple[int, int] | None:
    """``(width, height)`` from the first SOFn segment of a JPEG's first bytes."""
    i = 2
    while i + 9 < len(head):
        if head[i] != 0xFF:
            return None
        marker = head[i + 1]
        if marker in (0xD8, 0x01) or 0xD0 <= marker <= 0xD7:  # no length field
            i += 2
            continue
        length = struct.unpack(">H", head[i + 2 : i + 4])[0]
        if 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC):
            height, width = struct.unpack(">HH", head[i + 5 : i + 9])
            return width, height
        i += 2 + length
    return None


def image_size(path: str | Path) -> tuple[str, int, int]:
    """``(format, width, height)`` read from an image file's header, without decoding it.

    Raises:
        TextureError: the file cannot be read, or is not a PNG, JPEG, BMP, GIF or WebP image.
    """
    try:
        with open(path, "rb") as f:
            head = f.read(1 << 16)  # JPEG's size segment may follow large EXIF data
    except OSError as exc:
        raise TextureError(f"cannot read texture image {str(path)!r}: {exc.strerror}") from exc
    size: tuple[int, int] | None = None
    kind = ""
    if head.startswith(b"\x89PNG\r\n\x1a\n") and len(head) >= 24:
        kind, size = "PNG", struct.unpack(">II", head[16:24])
    elif head.startswith(b"\xff\xd8"):
        kind, size = "JPEG", _jpeg_size(head)
    elif head.startswith(b"BM") and len(head) >= 26:
        width, height = struct.unpack("<ii", head[18:26])
        kind, size = "BMP", (abs(width), abs(height))
    elif head[:6] in (b"GIF87a", b"GIF89a") and len(head) >= 10:
        kind, size = "GIF", struct.unpack("<HH", head[6:10])
    elif head.startswith(b"RIFF") and head[8:12] == b"WEBP" and len(head) >= 30:
        chunk = head[12:16]
        if chunk == b"VP8X":
            kind = "WebP"
            size = (
                1 + int.from_bytes(head[24:27], "little"),
                1 + int.from_bytes(head[27:30], "little"),
            )
        elif chunk == b"VP8 ":
            width, height = struct.unpack("<HH", head[26:30])
            kind, size = "WebP", (width & 0x3FFF, height & 0x3FFF)
        elif chunk == b"VP8L" and len(head) >= 25:
            bits = int.from_bytes(head[21:25], "little")
            kind, size = "WebP", ((bits & 0x3FFF) + 1, ((bits >> 14) & 0x3FFF) + 1)
    if size is None:
        raise TextureError(
            f"texture {str(path)!r} is not an image tracer-bt reads (PNG, JPEG, BMP, GIF, WebP)"
        )
    return kind, int(size[0]), int(size[1])


def _check_image(path: str) -> None:
    """An image file of a sensible size, checked from its header (nothing is decoded)."""
    kind, width, height = image_size(path)
    if not (0 < width <= MAX_IMAGE_SIDE and 0 < height <= MAX_IMAGE_SIDE):
        raise TextureError(
            f"texture {path!r} is a {width} x {height} {kind}; a texture image is at most "
            f"{MAX_IMAGE_SIDE} x {MAX_IMAGE_SIDE} (it is resized to {SIZE} x {SIZE} anyway)"
        )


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
    if texture in TEXTURES:
        return texture
    if Path(texture).is_file():
        _check_image(texture)
        return texture
    from tracer_bt.errors import did_you_mean

    hint = did_you_mean(texture, TEXTURES)
    raise TextureError(
        f"texture {texture!r} is neither a kind nor an existing file"
        f"{' (' + hint + ')' if hint else ''}; kinds: {', '.join(TEXTURES)}"
    )


def make_texture(kind: str, rng: np.random.Generator, size: int = SIZE) -> np.ndarray:
    """Draw a texture image (size, size, 3) uint8 RGB of ``kind`` (or load it from a file)."""
    import cv2

    if kind not in TEXTURES:
        _check_image(str(kind))  # before decoding: the header says the format and the size
        bgr = cv2.imread(str(kind), cv2.IMREAD_COLOR)
        if bgr is None:
            raise TextureError(f"cannot decode texture image {kind!r}")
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
