"""Where skills put their images in the run folder (the context's ``run_dir`` or the journal's).

Names sort in the order the images were made (``heatmaps/003_cuffs-to-hem_a1.png``), so the
folder reads as the story of the run.
"""

from __future__ import annotations

import re
from pathlib import Path

from tracer_bt.context import RunContext

__all__ = ["plan_image_path", "run_relative"]


def _run_dir(context: RunContext) -> Path | None:
    if context.run_dir is not None:
        return Path(context.run_dir)
    path = getattr(context.journal, "path", None)
    return Path(path).parent if path is not None else None


def run_relative(context: RunContext, path: Path) -> str:
    """``path`` relative to the run folder (as the journal names its files), else as given."""
    run_dir = _run_dir(context)
    try:
        return str(Path(path).relative_to(run_dir)) if run_dir is not None else str(path)
    except ValueError:
        return str(path)


def plan_image_path(context: RunContext, node: str, attempt: int) -> Path | None:
    """Next overlay path for ``node``'s ``attempt``, or ``None`` when the run has no folder.

    The folder is the context's ``run_dir``, else the journal's folder (the run folder).
    """
    run_dir = _run_dir(context)
    if run_dir is None:
        return None
    context.images_written += 1
    count = context.images_written
    slug = re.sub(r"[^A-Za-z0-9]+", "-", node).strip("-").lower() or "skill"
    return Path(run_dir) / "heatmaps" / f"{count:03d}_{slug}_a{attempt}.png"
