# Sourced by scripts/format.sh: the files the style covers, one a line, from git (tracked
# files; third_party/ is not ours). tests/python/test_style.py reads the same lists through it.
style_cpp_files() {
  git ls-files -- 'cpp/*.hpp' 'cpp/*.cpp' 'bindings/*.hpp' 'bindings/*.cpp' \
                  'tests/cpp/*.hpp' 'tests/cpp/*.cpp' 'examples/cpp/*.hpp' 'examples/cpp/*.cpp'
}
style_python_files() {
  git ls-files -- 'python/*.py' 'tests/*.py' 'tools/*.py' 'bench/*.py' 'scripts/*.py' \
                  'bindings/*.py' 'docs/*.py' 'examples/*.py'
}
