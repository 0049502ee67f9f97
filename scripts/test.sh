#!/usr/bin/env bash
# Set up (if needed) and run lint and the whole test suite, as CI does.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
. .venv/bin/activate
export MUJOCO_GL=${MUJOCO_GL:-egl}
ruff check .
ruff format --check .
mypy  # the core, robots/abb, robots/cameras and the example plug-in, strict ([tool.mypy] in pyproject.toml)
python -m pytest -q "$@"
