#!/usr/bin/env bash
# Set up (if needed) and run the main job: fold a simulated hoodie.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
. .venv/bin/activate
export MUJOCO_GL=${MUJOCO_GL:-egl}
exec tracer-bt run fold_hoodie "$@"
