#!/usr/bin/env bash
# Installs everything SimModHeli needs on Debian 12: the system packages (as root, or
# through sudo) when they are missing, then the Python package into a virtual
# environment (./.venv, or $SIMMODHELI_VENV).
#   scripts/install.sh          the library and its command line
#   scripts/install.sh --test   also the test dependencies (pytest, hypothesis)
set -euo pipefail
cd "$(dirname "$0")/.."

want_test=0
for arg in "$@"; do
  case "$arg" in
    --test) want_test=1 ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    *) echo "install.sh: unknown argument '$arg'" >&2; exit 2 ;;
  esac
done

packages=(build-essential cmake pkg-config libeigen3-dev libsundials-dev libgtest-dev
          python3 python3-dev python3-venv python3-pip git)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install.sh: installing Debian packages: ${missing[*]}"
  if [ "$(id -u)" -eq 0 ]; then sudo=(); else sudo=(sudo); fi
  "${sudo[@]}" apt-get update -q
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

venv="${SIMMODHELI_VENV:-.venv}"
python="${PYTHON:-python3}"
if [ ! -x "$venv/bin/python" ]; then
  echo "install.sh: creating the virtual environment $venv with $("$python" --version)"
  "$python" -m venv "$venv"
fi
if [ "$want_test" -eq 1 ]; then target=".[test]"; else target="."; fi
# Rebuild only when a file the package is built from changed: a stamp of their contents
# (and of the target) in the venv. The build directory (build/{wheel_tag}) persists, so
# a rebuild is incremental.
stamp_file="$venv/.simmodheli-build-stamp"
stamp="$( { echo "$target"; "$venv/bin/python" --version;
            find cpp bindings python cmake CMakeLists.txt pyproject.toml -type f \
                 -not -path '*/__pycache__/*' -not -name '*.pyc' | LC_ALL=C sort | xargs sha1sum; } | sha1sum)"
if [ -f "$stamp_file" ] && [ "$(cat "$stamp_file")" = "$stamp" ] && "$venv/bin/python" -c "import simmodheli" 2>/dev/null; then
  echo "install.sh: $target is up to date in $venv (nothing changed since the last build)"
  exit 0
fi
rm -f "$stamp_file"
"$venv/bin/python" -m pip install -q --upgrade pip
echo "install.sh: pip install $target into $venv (compiles the C++ core)"
"$venv/bin/python" -m pip install -q "$target"
echo "$stamp" > "$stamp_file"
echo "install.sh: done; the command line is $venv/bin/simmodheli"
