#!/usr/bin/env bash
# Installs what the tests need, then runs the whole suite: the C++ tests (ctest, with
# the installed-package consumer) and the Python tests (pytest).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install.sh --test
venv="${SIMMODHELI_VENV:-.venv}"
jobs="$(nproc 2>/dev/null || echo 2)"

cmake -S . -B build/cpp -DCMAKE_BUILD_TYPE=Release -DSIMMODHELI_BUILD_TESTS=ON -DSIMMODHELI_BUILD_PYTHON=OFF
cmake --build build/cpp -j "$jobs"
ctest --test-dir build/cpp --output-on-failure -j "$jobs"

"$venv/bin/python" -m pytest -q tests/python
