"""The public faces: every exported name imports; importing robots stays light."""

import importlib
import subprocess
import sys

import pytest

FACES = [
    "robots",
    "robots.models",
    "robots.mujoco",
    "robots.abb",
    "robots.kinematics",
    "robots.trajectory",
    "robots.camera",
    "robots.limits",
    "robots.motion",
    "robots.cartesian",
    "robots.collision",
]


@pytest.mark.parametrize("face", FACES)
def test_every_exported_name_imports(face):
    mod = importlib.import_module(face)
    for name in mod.__all__:
        assert getattr(mod, name) is not None, f"{face}.{name}"


def test_importing_robots_pulls_no_heavy_library():
    code = (
        "import sys, robots, robots.models, robots.limits, robots.camera; "
        "heavy = [m for m in ('mujoco', 'pinocchio', 'ruckig', 'cv2', 'torch') "
        "if m in sys.modules]; "
        "print(heavy)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
