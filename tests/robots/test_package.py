"""The public faces: every exported name imports; importing robots stays light."""

import importlib
import subprocess
import sys

import pytest

FACES = [
    "tracer_bt.robots",
    "tracer_bt.robots.models",
    "tracer_bt.robots.mujoco",
    "tracer_bt.robots.abb",
    "tracer_bt.robots.kinematics",
    "tracer_bt.robots.trajectory",
    "tracer_bt.robots.camera",
    "tracer_bt.robots.limits",
    "tracer_bt.robots.motion",
    "tracer_bt.robots.cartesian",
    "tracer_bt.robots.collision",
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
