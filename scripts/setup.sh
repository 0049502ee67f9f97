#!/usr/bin/env bash
# Create .venv and install tracer-bt with everything the simulator, the tests and the
# benchmarks need. Idempotent: a second run only re-checks.
set -euo pipefail
cd "$(dirname "$0")/.."
# System libraries a few features use (Graphviz's dot for SVG trees, libusb for RealSense
# cameras); best effort: without them those features report what is missing and their tests skip.
need=()
command -v dot >/dev/null 2>&1 || need+=(graphviz)
ldconfig -p 2>/dev/null | grep -q "libusb-1.0.so.0" || need+=(libusb-1.0-0)
if [ ${#need[@]} -gt 0 ] && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  (apt-get update -qq && apt-get install -y -qq "${need[@]}" >/dev/null) \
    || echo "could not install ${need[*]}; the features and tests that need them will skip"
fi
PY=${PYTHON:-python3.11}
command -v "$PY" >/dev/null || PY=python3
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
. .venv/bin/activate
python -m pip install -q --upgrade pip
# torch first with the exact pin: an open range would pull a multi-GB CUDA build.
python -m pip install -q "torch==2.13.0"
python -m pip install -q -e ".[sim,render,realsense,test,bench,ray]"
echo "tracer-bt installed in $(pwd)/.venv"
