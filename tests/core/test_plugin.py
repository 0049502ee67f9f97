"""A third-party package adds a skill through the ``tracer_bt.skills`` entry point.

The example plug-in is really built and installed by pip (into a temporary target folder, not
the venv), found through importlib.metadata, and its tree runs on the fake robot.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import tracer_bt.registry as registry
import tracer_bt.skill as skill_module
from tracer_bt.context import RunContext
from tracer_bt.providers import RunOptions
from tracer_bt.runner import Runner
from tracer_bt.testing import FakeRobot

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "tracer_bt_example_plugin"


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """pip-install a copy of the example (building in the repo would leave build/ behind)."""
    work = tmp_path_factory.mktemp("plugin")
    source = work / "src"
    shutil.copytree(EXAMPLE, source, ignore=shutil.ignore_patterns("build", "*.egg-info"))
    target = work / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
         "--no-index", "--target", str(target), str(source)],
        check=True,
        capture_output=True,
        timeout=180,
    )  # fmt: skip
    return target


def test_installed_plugin_skill_runs_in_a_tree(installed, monkeypatch):
    monkeypatch.setattr(skill_module, "_REGISTRY", dict(skill_module._REGISTRY))
    monkeypatch.setattr(registry, "_LOADED", dict(registry._LOADED))
    monkeypatch.syspath_prepend(str(installed))
    assert "wave_arm" not in skill_module._REGISTRY
    loaded_plugins = registry.load_plugins()
    assert loaded_plugins["example"] == ("wave_arm",)
    info = registry.skill_info(registry.get_skill("wave_arm"))
    assert "distribution tracer-bt-example-plugin" in info.source
    assert [p.name for p in info.params] == ["arm", "times", "amplitude"]

    from tracer_bt.loader import load_tree

    tree_file = installed / "tracer_bt_example_plugin" / "trees" / "wave.yaml"
    loaded = load_tree(str(tree_file))
    robot = FakeRobot(max_speed=1.0)
    result = Runner(loaded.root, RunContext(robot=robot), RunOptions(rate_hz=50)).run()
    assert result.outcome == "success" and result.actions == 2
    moves = [args for name, args in robot.calls if name == "move_joints"]
    # left: out, back, out, back (0.3 rad); right: out, back (0.2 rad)
    assert [(list(m)[0], round(list(m.values())[0][0], 6)) for m in moves] == [
        ("left", 0.3), ("left", 0.0), ("left", 0.3), ("left", 0.0), ("right", 0.2), ("right", 0.0)
    ]  # fmt: skip
    assert robot.q["left"][0] == pytest.approx(0.0) and robot.q["right"][0] == pytest.approx(0.0)
    # 4 x 0.3 rad + 2 x 0.2 rad at 1 rad/s = 1.6 s of motion, plus one tick per motion handover
    assert 1.6 <= result.sim_time_s <= 1.6 + 8 * 0.02
    for name in [m for m in sys.modules if m.startswith("tracer_bt_example_plugin")]:
        del sys.modules[name]


def test_installed_plugin_is_listed_and_validated_by_the_cli(installed):
    """What a user types after ``pip install``: a fresh ``tracer-bt`` process finds the skill."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(installed), *sys.path])}
    tree_file = installed / "tracer_bt_example_plugin" / "trees" / "wave.yaml"

    def cli(*args):
        return subprocess.run(
            [sys.executable, "-m", "tracer_bt", *args],
            capture_output=True, text=True, env=env, timeout=60,
        )  # fmt: skip

    listed = cli("skills", "wave_arm")
    assert listed.returncode == 0, listed.stderr
    lines = listed.stdout.splitlines()
    assert lines[0].startswith("wave_arm  (tracer_bt_example_plugin.skills.WaveArm)")
    assert "entry point 'example'" in lines[0] and "tracer-bt-example-plugin" in lines[0]
    assert lines[2].startswith("    parameters: Which arm, how often, how far")
    assert lines[3:] == [
        "    arm: Literal['left', 'right'] (default 'left')",
        "        the arm that waves.",
        "    times: int (default 2)",
        "        out-and-back swings.",
        "    amplitude: float (default 0.3)",
        "        swing of the first joint from where it started [rad].",
    ]
    assert cli("validate", str(tree_file)).stdout.strip() == "ok: 1 file(s) valid"
    without = subprocess.run(
        [sys.executable, "-m", "tracer_bt", "validate", str(tree_file)],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert without.returncode == 1 and "unknown skill 'wave_arm'" in without.stdout
