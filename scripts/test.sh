#!/usr/bin/env bash
# Installs what the tests need, then runs the whole suite: the C++ tests (ctest, with
# the installed-package consumer) and the Python tests (pytest). The package is rebuilt
# only when a file it is built from changed (scripts/install.sh keeps a stamp). The last
# line gives the totals of both.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install.sh --test
venv="${SIMMODHELI_VENV:-.venv}"
jobs="$(nproc 2>/dev/null || echo 2)"
logs="$(mktemp -d)"
trap 'rm -rf "$logs"' EXIT

cmake -S . -B build/cpp -DCMAKE_BUILD_TYPE=Release -DSIMMODHELI_BUILD_TESTS=ON -DSIMMODHELI_BUILD_PYTHON=OFF
cmake --build build/cpp -j "$jobs"
set +e
ctest --test-dir build/cpp --output-on-failure -j "$jobs" 2>&1 | tee "$logs/ctest"
ctest_rc=${PIPESTATUS[0]}
"$venv/bin/python" -m pytest -q tests/python 2>&1 | tee "$logs/pytest"
pytest_rc=${PIPESTATUS[0]}
set -e

# "100% tests passed, 0 tests failed out of 62" and "1046 passed, 2 skipped in 99.7s"
c_total=$(sed -n 's/.*tests failed out of \([0-9]*\).*/\1/p' "$logs/ctest" | tail -1)
c_failed=$(sed -n 's/.*, \([0-9]*\) tests failed out of.*/\1/p' "$logs/ctest" | tail -1)
c_total=${c_total:-0}; c_failed=${c_failed:-0}
p_line=$(grep -E '^[=]* *[0-9]+ (passed|failed)' "$logs/pytest" | tail -1 || true)
count() { echo "$p_line" | grep -oE "[0-9]+ $1" | grep -oE '[0-9]+' || echo 0; }
p_passed=$(count passed); p_failed=$(count failed); p_errors=$(count error); p_skipped=$(count skipped)
passed=$((c_total - c_failed + p_passed)); failed=$((c_failed + p_failed + p_errors))
echo "test.sh: ctest $((c_total - c_failed)) passed, $c_failed failed; pytest $p_passed passed, $((p_failed + p_errors)) failed, $p_skipped skipped"
echo "total: $passed passed, $failed failed, $p_skipped skipped"
[ "$ctest_rc" -eq 0 ] && [ "$pytest_rc" -eq 0 ]
