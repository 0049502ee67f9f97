"""``validate`` and ``show`` stay light: no torch, mujoco, pinocchio, ruckig or cv2 at import.

Timing is measured by benchmarks/bench_startup.py; this checks the cause of slowness instead.
"""

import json
import subprocess
import sys
from pathlib import Path

from .snippets import run_python

DATA = Path(__file__).parent / "data"
HEAVY = ("torch", "mujoco", "pinocchio", "ruckig", "cv2")

PROBE = """
import json, sys, io, contextlib
import tracer_bt.testing
from tracer_bt.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    codes = [main(["validate", sys.argv[1]]), main(["show", sys.argv[1], "--style", "xml"])]
heavy = [m for m in {heavy!r} if m in sys.modules]
print(json.dumps({{"codes": codes, "heavy": heavy}}))
"""


def test_validate_and_show_import_no_heavy_library():
    probe = PROBE.format(heavy=HEAVY)
    out = subprocess.run(
        [sys.executable, "-c", probe, str(DATA / "scripted_task.yaml")],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result["codes"] == [0, 0]
    assert result["heavy"] == [], f"imported at validate/show time: {result['heavy']}"


def test_importing_the_runtime_modules_is_light():
    modules = (
        "tracer_bt.cli, tracer_bt.runner, tracer_bt.journal, tracer_bt.replay, tracer_bt.render"
    )
    code = f"import sys, {modules}; print([m for m in {HEAVY!r} if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_listing_plugin_verbs_imports_none_of_their_packages():
    """``--help`` finds ``tracer_bt.robots.world.cli`` on disk; importing robots.world costs tens
    of ms."""
    code = (
        "import os, sys\n"
        "os.environ['COLUMNS'] = '400'  # one help line per verb\n"
        "from tracer_bt.cli import build_parser\n"
        "from tracer_bt.cli.verbs import plugin_verbs\n"
        "text = build_parser([]).format_help()\n"
        "verbs = plugin_verbs()\n"
        "assert {'scene', 'abb-stub', 'bench'} <= set(verbs), verbs\n"
        "words = ' '.join(text.split())\n"
        "assert all(' '.join(v.help.split()) in words for v in verbs.values()), text\n"
        "modules = {m for v in verbs.values() for m in (v.module, v.module.rpartition('.')[0])}\n"
        "print(sorted(m for m in modules if m in sys.modules))\n"
    )
    assert run_python(code) == "[]"
