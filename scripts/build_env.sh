# Sourced by scripts/install.sh and scripts/test.sh: one compiler launcher and one generator
# for every build of the core, so that the build of the tests (build/cpp) reuses the
# objects that the build of the Python package (build/{wheel_tag}) compiled. Both trees sit
# at the same depth under the clone; with ccache's paths made relative to the clone
# (CCACHE_BASEDIR) and the same generator, the core's compile commands are identical and
# the second build of each object is a cache hit. A variable already set is kept.
if command -v ccache > /dev/null; then
  export CMAKE_CXX_COMPILER_LAUNCHER="${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}"
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
fi
# scikit-build-core takes Ninja when it is on PATH and make otherwise: say so for both.
if [ -z "${CMAKE_GENERATOR:-}" ]; then
  if command -v ninja > /dev/null; then export CMAKE_GENERATOR=Ninja; else export CMAKE_GENERATOR="Unix Makefiles"; fi
fi
# scikit-build-core compiles with Python's recommended compiler (sysconfig's CXX, g++ on
# Debian) unless CXX is set; ccache's hash holds the compiler's name: the same for both.
if [ -z "${CXX:-}" ]; then
  CXX="$("${PYTHON:-python3}" -c 'import sysconfig; print((sysconfig.get_config_var("CXX") or "c++").split()[0])')"
  export CXX
fi
# One CMake for both: scikit-build-core would take the newest it finds, the `cmake` package
# that a dependency of the test extra (FMPy) puts into the venv included, which makes the
# package's next build configure afresh and recompile the bindings. It reads CMAKE_EXECUTABLE.
if [ -z "${CMAKE_EXECUTABLE:-}" ] && command -v cmake > /dev/null; then
  CMAKE_EXECUTABLE="$(command -v cmake)"
  export CMAKE_EXECUTABLE
fi
