"""Issue 13, build: a plain `cmake -S . -B build` configures on a machine without
GoogleTest (the tests are then off and the configure step says how to turn them on),
and a build that requires the tests without GoogleTest says how to turn them off."""
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.skipif(shutil.which("cmake") is None, reason="needs cmake")


def _configure(tmp_path, *args):
    # CMAKE_DISABLE_FIND_PACKAGE_GTest hides an installed GoogleTest: a machine without it.
    return subprocess.run(["cmake", "-S", str(ROOT), "-B", str(tmp_path / "build"),
                           "-DCMAKE_DISABLE_FIND_PACKAGE_GTest=ON", *args],
                          capture_output=True, text=True, timeout=300)


def test_plain_configure_without_googletest_turns_the_tests_off(tmp_path):
    proc = _configure(tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "GoogleTest not found, the C++ tests are off" in proc.stdout
    assert "-DSIMMODHELI_BUILD_TESTS=ON" in proc.stdout
    cache = (tmp_path / "build" / "CMakeCache.txt").read_text()
    assert "SIMMODHELI_BUILD_TESTS:BOOL=OFF" in cache
    # nothing fetched, no tests set up
    assert not (tmp_path / "build" / "_deps").exists() and not (tmp_path / "build" / "tests").exists()


def test_required_tests_without_googletest_say_how_to_turn_them_off(tmp_path):
    proc = _configure(tmp_path, "-DSIMMODHELI_BUILD_TESTS=ON")
    assert proc.returncode != 0
    assert "libgtest-dev" in proc.stderr and "-DSIMMODHELI_BUILD_TESTS=OFF" in proc.stderr
