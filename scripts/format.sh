#!/usr/bin/env bash
# Formats the sources in place: clang-format (.clang-format) over the C++ of cpp/, bindings/,
# tests/cpp/ and examples/cpp/, and `ruff check --fix` ([tool.ruff] in pyproject.toml) over the
# Python. Idempotent: a second run changes nothing. tests/python/test_style.py checks the same
# files the same way (scripts/style_files.sh lists them).
#   scripts/format.sh          format everything
#   scripts/format.sh --check  change nothing; exit 1 naming the files that need formatting
set -euo pipefail
cd "$(dirname "$0")/.."
check=0
for arg in "$@"; do
  case "$arg" in
    --check) check=1 ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    *) echo "format.sh: unknown argument '$arg'" >&2; exit 2 ;;
  esac
done
. scripts/style_files.sh
venv="${SIMMODHELI_VENV:-.venv}"
clang_format="${CLANG_FORMAT:-clang-format}"
ruff="${RUFF:-$venv/bin/ruff}"
[ -x "$ruff" ] || ruff="$(command -v ruff || true)"
command -v "$clang_format" >/dev/null || { echo "format.sh: $clang_format not found (Debian: apt-get install clang-format)" >&2; exit 2; }
[ -n "$ruff" ] || { echo "format.sh: ruff not found (scripts/install.sh --test installs it into $venv)" >&2; exit 2; }

mapfile -t cpp < <(style_cpp_files)
mapfile -t py < <(style_python_files)
if [ "$check" -eq 1 ]; then
  rc=0
  "$clang_format" --style=file --dry-run -Werror "${cpp[@]}" || rc=1
  "$ruff" check --no-fix "${py[@]}" || rc=1
  [ "$rc" -eq 0 ] || echo "format.sh: run scripts/format.sh" >&2
  exit "$rc"
fi
"$clang_format" --style=file -i "${cpp[@]}"
"$ruff" check --fix --quiet "${py[@]}" || { echo "format.sh: ruff found what it cannot fix (above): fix it by hand" >&2; exit 1; }
echo "format.sh: formatted ${#cpp[@]} C++ files and ${#py[@]} Python files"
