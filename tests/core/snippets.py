"""Running a Python snippet in a fresh interpreter (import-cost and process-exit checks)."""

import subprocess
import sys


def run_python(code: str, timeout_s: float = 60.0) -> str:
    """The snippet's stdout (stripped); fails the test on a non-zero exit or a hang."""
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout_s
    )
    assert done.returncode == 0, done.stderr
    return done.stdout.strip()
