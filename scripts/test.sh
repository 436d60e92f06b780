#!/usr/bin/env bash
# Installs what the tests need, then runs the suite: the C++ tests (ctest) and the Python
# tests (pytest). The last line gives the totals of both.
#   scripts/test.sh           everything, with the consumers of the installed C++ package
#                             and the documentation site's build
#   scripts/test.sh --quick   the inner loop after a change: the same minus those builds
# The package is rebuilt only when a file it is built from changed, and incrementally
# (scripts/install.sh); the C++ tests' build (build/cpp) takes the core's objects from
# ccache, where the package's build put them (scripts/build_env.sh; docs/development.md).
set -euo pipefail
cd "$(dirname "$0")/.."
quick=0
for arg in "$@"; do
  case "$arg" in
    --quick) quick=1 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "test.sh: unknown argument '$arg'" >&2; exit 2 ;;
  esac
done
SECONDS=0
scripts/install.sh --test
t_install=$SECONDS
. scripts/build_env.sh
venv="${SIMMODHELI_VENV:-.venv}"
jobs="$(nproc 2>/dev/null || echo 2)"
logs="$(mktemp -d)"
trap 'rm -rf "$logs"' EXIT
ctest_args=(); pytest_args=()
if [ "$quick" -eq 1 ]; then
  ctest_args=(-E installed_package_consumer)
  pytest_args=(-m "not full")   # the markers: pyproject.toml
fi

"${CMAKE_EXECUTABLE:-cmake}" -S . -B build/cpp -DCMAKE_BUILD_TYPE=Release -DSIMMODHELI_BUILD_TESTS=ON -DSIMMODHELI_BUILD_PYTHON=OFF
"${CMAKE_EXECUTABLE:-cmake}" --build build/cpp -j "$jobs"
t_build=$SECONDS
set +e
ctest --test-dir build/cpp --output-on-failure -j "$jobs" "${ctest_args[@]}" 2>&1 | tee "$logs/ctest"
ctest_rc=${PIPESTATUS[0]}
t_ctest=$SECONDS
"$venv/bin/python" -m pytest -q tests/python "${pytest_args[@]}" 2>&1 | tee "$logs/pytest"
pytest_rc=${PIPESTATUS[0]}
set -e
echo "test.sh: wall times: install $t_install s, C++ build $((t_build - t_install)) s," \
     "ctest $((t_ctest - t_build)) s, pytest $((SECONDS - t_ctest)) s"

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
