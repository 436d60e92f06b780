#!/usr/bin/env bash
# The C++ tests under AddressSanitizer and UndefinedBehaviorSanitizer (CMake preset
# "sanitize", build/sanitize; docs/development.md): a leak, an invalid access or any
# undefined behaviour fails. Left out: the allocation-counting test (it replaces malloc),
# the installed-package consumer and the FMU (linked statically for importers). Prints
# the time taken.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
cmake --preset sanitize > /dev/null
cmake --build --preset sanitize
built=$(date +%s)
ctest --preset sanitize
end=$(date +%s)
echo "sanitize.sh: build $((built - start)) s, tests $((end - built)) s"
