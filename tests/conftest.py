"""Test-wide settings: offscreen MuJoCo rendering and a clean py_trees blackboard."""

import py_trees
import pytest
from tracer_bt.robots.gl import headless_gl

headless_gl()  # before any test module imports mujoco


@pytest.fixture(autouse=True)
def _clean_blackboard():
    """py_trees' blackboard is process-global: clear it around every test."""
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()
