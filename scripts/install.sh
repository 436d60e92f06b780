#!/usr/bin/env bash
# Installs everything SimModHeli needs on Debian 12: the system packages (as root, or
# through sudo) when they are missing, then the Python package into a virtual
# environment (./.venv, or $SIMMODHELI_VENV).
#   scripts/install.sh          the library and its command line
#   scripts/install.sh --test   also the test dependencies (the test extra)
# The package is built without build isolation, in the persistent build directory
# build/{wheel_tag}, with ccache: a rebuild compiles only what changed, and nothing is
# built when no file the package is built from changed (a stamp in the venv).
set -euo pipefail
cd "$(dirname "$0")/.."

want_test=0
for arg in "$@"; do
  case "$arg" in
    --test) want_test=1 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "install.sh: unknown argument '$arg'" >&2; exit 2 ;;
  esac
done

packages=(build-essential cmake pkg-config libeigen3-dev libsundials-dev libgtest-dev
          python3 python3-dev python3-venv python3-pip git ccache clang-format)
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

. scripts/build_env.sh

venv="${SIMMODHELI_VENV:-.venv}"
python="${PYTHON:-python3}"
if [ ! -x "$venv/bin/python" ]; then
  echo "install.sh: creating the virtual environment $venv with $("$python" --version)"
  "$python" -m venv "$venv"
  "$venv/bin/python" -m pip install -q --upgrade pip
fi
pip=("$venv/bin/python" -m pip install -q)
requirements() { "$venv/bin/python" scripts/pyproject_requirements.py "$1"; }  # one a line

# The package: rebuilt only when a file it is built from changed (a stamp of their
# contents in the venv). Built without build isolation, so that the paths of the build
# requirements stay the same and scikit-build-core's build directory is reused.
stamp_file="$venv/.simmodheli-build-stamp"
stamp="$( { "$venv/bin/python" --version;
            find cpp bindings python cmake CMakeLists.txt pyproject.toml -type f \
                 -not -path '*/__pycache__/*' -not -name '*.pyc' | LC_ALL=C sort | xargs sha1sum; } | sha1sum)"
if [ -f "$stamp_file" ] && [ "$(cat "$stamp_file")" = "$stamp" ] && "$venv/bin/python" -c "import simmodheli" 2>/dev/null; then
  echo "install.sh: the package is up to date in $venv (nothing changed since the last build)"
else
  rm -f "$stamp_file"
  "$venv/bin/python" -c "import tomllib" 2>/dev/null || "${pip[@]}" tomli
  mapfile -t build_requirements < <(requirements build)
  "${pip[@]}" "${build_requirements[@]}"
  echo "install.sh: pip install . into $venv (compiles the C++ core; only what changed)"
  "${pip[@]}" --no-build-isolation .
  echo "$stamp" > "$stamp_file"
fi

# The test extra: its requirements alone, so that adding it does not rebuild the package.
if [ "$want_test" -eq 1 ]; then
  extra_file="$venv/.simmodheli-test-stamp"
  extra_stamp="$(requirements test | sha1sum)"
  if [ ! -f "$extra_file" ] || [ "$(cat "$extra_file")" != "$extra_stamp" ]; then
    echo "install.sh: installing the test extra's requirements into $venv"
    mapfile -t test_requirements < <(requirements test)
    "${pip[@]}" "${test_requirements[@]}"
    echo "$extra_stamp" > "$extra_file"
  fi
fi
echo "install.sh: done; the command line is $venv/bin/simmodheli"
