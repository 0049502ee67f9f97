"""Test-wide settings: offscreen MuJoCo rendering and a clean py_trees blackboard."""

import signal
import threading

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


@pytest.fixture
def absorb_stray_sigint():
    """Tests that send themselves SIGINT from a timer: a signal landing after the run already
    ended (a slow, loaded machine) must fail that test, never stop the whole pytest session.
    The runner installs its own handler while it runs and restores this one afterwards."""
    previous = signal.signal(signal.SIGINT, lambda *_: None)
    yield
    for thread in threading.enumerate():  # timers of this test: let them fire into the no-op
        if isinstance(thread, threading.Timer):
            thread.join(timeout=5.0)
    signal.signal(signal.SIGINT, previous)
