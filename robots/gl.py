"""The one place that chooses MuJoCo's OpenGL backend (``MUJOCO_GL``).

Without a display MuJoCo's default, GLFW, cannot create a context and the first render aborts
the whole process; EGL renders offscreen on a GPU or with Mesa. The choice is read once, when
``mujoco`` is first imported, so :func:`headless_gl` must run before that: importing
``tracer_bt.robots`` calls it (every backend, the world and the renderer live below it), and
scripts that import ``mujoco`` themselves call it first. A user's own ``MUJOCO_GL`` (``egl``,
``osmesa``, ``glfw``) always wins.
"""

from __future__ import annotations

import os

__all__ = ["headless_gl"]


def headless_gl() -> str | None:
    """Set ``MUJOCO_GL=egl`` unless a display exists or the user chose; returns the value now."""
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        os.environ.setdefault("MUJOCO_GL", "egl")
    return os.environ.get("MUJOCO_GL")
