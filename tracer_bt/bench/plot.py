"""The bench's PNG: success rate by texture family, one bar per task x providers.

Drawn with OpenCV (already a dependency of the simulator), not a plotting library: a grouped
bar chart with the 95 % Wilson interval of each cell as a whisker, a 0-100 % axis and a legend.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["plot_success"]

#: Bar colours (BGR), Tableau's ten.
_COLOURS = [
    (180, 119, 31), (14, 127, 255), (44, 160, 44), (40, 39, 214), (189, 103, 148),
    (75, 86, 140), (194, 119, 227), (127, 127, 127), (34, 189, 188), (207, 190, 23),
]  # fmt: skip
_FONT = 0  # cv2.FONT_HERSHEY_SIMPLEX


def _text(img: np.ndarray, text: str, org: tuple[int, int], scale: float = 0.45,
          colour: tuple[int, int, int] = (40, 40, 40), centre: bool = False) -> None:  # fmt: skip
    import cv2

    if centre:
        (w, _), _ = cv2.getTextSize(text, _FONT, scale, 1)
        org = (org[0] - w // 2, org[1])
    cv2.putText(img, text, org, _FONT, scale, colour, 1, cv2.LINE_AA)


def plot_success(
    table: dict[str, Any], path: str | Path, title: str = "Success by texture"
) -> Path:
    """Draw :func:`tracer_bt.bench.table.success_table`'s cells into a PNG at ``path``."""
    import cv2

    textures = table["textures"]
    rows = [(r["task"], r["perception"], r["vlm"]) for r in table["rows"]]
    cells = {(c["task"], c["texture"], c["perception"], c["vlm"]): c for c in table["cells"]}
    left, right, top, bottom, gap = 60, 20, 50, 60, 24
    width = max(560, left + right + len(textures) * (len(rows) * 18 + gap))
    group_w = (width - left - right) // max(1, len(textures))
    bar_w = max(6, min(48, (group_w - gap) // max(1, len(rows))))
    legend_h = 18 * len(rows) + 10
    height = top + 300 + bottom + legend_h
    img = np.full((height, width, 3), 255, np.uint8)
    y0, y1 = top, top + 300  # 100 % at y0, 0 % at y1

    def y(rate: float) -> int:
        return int(round(y1 - rate * (y1 - y0)))

    for pct in range(0, 101, 20):
        cv2.line(img, (left, y(pct / 100)), (width - right, y(pct / 100)), (225, 225, 225), 1)
        _text(img, f"{pct}%", (8, y(pct / 100) + 5))
    cv2.line(img, (left, y0), (left, y1), (80, 80, 80), 1)
    cv2.line(img, (left, y1), (width - right, y1), (80, 80, 80), 1)
    _text(img, title, (left, 28), 0.6)
    for g, texture in enumerate(textures):
        x_group = left + (group_w - len(rows) * bar_w) // 2 + g * group_w
        for b, (task, perception, vlm) in enumerate(rows):
            cell = cells.get((task, texture, perception, vlm))
            if cell is None:
                continue
            x = x_group + b * bar_w
            colour = _COLOURS[b % len(_COLOURS)]
            cv2.rectangle(img, (x + 2, y(cell["success_rate"])), (x + bar_w - 2, y1), colour, -1)
            low, high = cell["ci95"]
            mid = x + bar_w // 2
            cv2.line(img, (mid, y(low)), (mid, y(high)), (30, 30, 30), 1)
            for end in (low, high):
                cv2.line(img, (mid - 3, y(end)), (mid + 3, y(end)), (30, 30, 30), 1)
            label = f"{100 * cell['success_rate']:.0f}"
            _text(img, label, (mid, min(y(high), y(cell["success_rate"])) - 5), 0.35, centre=True)
        _text(img, texture, (x_group + len(rows) * bar_w // 2, y1 + 20), centre=True)
    for b, (task, perception, vlm) in enumerate(rows):
        ly = y1 + 45 + 18 * b
        cv2.rectangle(img, (left, ly - 10), (left + 12, ly), _COLOURS[b % len(_COLOURS)], -1)
        _text(img, f"{task}  {perception} + {vlm}", (left + 20, ly))
    path = Path(path)
    if not cv2.imwrite(str(path), img):
        raise OSError(f"could not write {path}")
    return path
