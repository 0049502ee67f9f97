#!/usr/bin/env bash
# Create .venv and install tracer-bt with everything the simulator, the tests and the
# benchmarks need. Idempotent: a second run only re-checks.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3.11}
command -v "$PY" >/dev/null || PY=python3
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
. .venv/bin/activate
python -m pip install -q --upgrade pip
# torch first with the exact pin: an open range would pull a multi-GB CUDA build.
python -m pip install -q "torch==2.13.0"
python -m pip install -q -e ".[sim,render,test]"
echo "tracer-bt installed in $(pwd)/.venv"
