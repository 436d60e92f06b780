"""The C++ package inside the installed wheel (pybind11's convention): the headers, the
static library and the CMake package config under simmodheli/{include,lib,cmake},
found by `python -m simmodheli --cmakedir`; docs/cpp.md's commands build and run
examples/cpp against it (not against the source tree)."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import simmodheli
import simmodheli.cmake_dir
from test_docs_examples import fences

REPO = Path(__file__).resolve().parents[2]
PAGE = REPO / "docs" / "cpp.md"

needs_cmake = pytest.mark.skipif(shutil.which("cmake") is None or shutil.which("c++") is None,
                                 reason="needs cmake and a C++ compiler")


def _fence(info: str) -> str:
    """The first ```info block of docs/cpp.md."""
    blocks = [t.content for t in fences(PAGE) if t.info.split()[:1] == [info]]
    assert blocks, f"docs/cpp.md has no ```{info} block"
    return blocks[0]


def test_cmakedir_is_the_installed_package():
    out = subprocess.run([sys.executable, "-m", "simmodheli", "--cmakedir"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    folder = Path(out.stdout.strip())
    assert str(folder) == simmodheli.get_cmake_dir()
    package = Path(simmodheli.__file__).resolve().parent
    assert folder == package / "cmake"
    assert REPO / "python" not in folder.parents, f"{folder}: the source tree, not an installed wheel"
    assert "site-packages" in folder.parts or "dist-packages" in folder.parts
    for f in ("cmake/simmodheliConfig.cmake", "cmake/simmodheliConfigVersion.cmake",
              "cmake/simmodheliTargets.cmake", "lib/libsimmodheli.a",
              "include/simmodheli/model/helicopter.hpp", "include/simmodheli/version.hpp"):
        assert (package / f).is_file(), f"the wheel lacks simmodheli/{f}"
    # relocatable: the exported targets name no absolute path of the build
    targets = "".join(p.read_text() for p in folder.glob("simmodheliTargets*.cmake"))
    assert "${_IMPORT_PREFIX}/simmodheli/lib/libsimmodheli.a" in targets
    assert str(package) not in targets and "/build/" not in targets


def test_cmakedir_says_when_the_package_has_no_cpp_part(monkeypatch):
    monkeypatch.setattr(simmodheli.cmake_dir, "_CMAKE_SUBDIR", "no-such-folder")
    with pytest.raises(FileNotFoundError, match="no-such-folder.*installed wheel"):
        simmodheli.get_cmake_dir()


def test_the_cmake_lines_of_the_page_are_the_example_project():
    project = (REPO / "examples" / "cpp" / "CMakeLists.txt").read_text(encoding="utf-8")
    for line in _fence("cmake").splitlines():
        code = line.split("#")[0].strip()
        if code:
            assert code in project, f"docs/cpp.md's cmake line {code!r} is not in examples/cpp/CMakeLists.txt"


@pytest.mark.full
@needs_cmake
def test_examples_build_against_the_wheel(tmp_path):
    # the page's commands, run as written from a folder holding examples/cpp, with the
    # interpreter of this package first on PATH (`python -m simmodheli --cmakedir`)
    (tmp_path / "examples").symlink_to(REPO / "examples", target_is_directory=True)
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
               CCACHE_BASEDIR=str(tmp_path))  # with ccache: a rerun is cache hits
    proc = subprocess.run(["bash", "-euo", "pipefail", "-c", _fence("bash")], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=1200)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    cache = (tmp_path / "build" / "example" / "CMakeCache.txt").read_text()
    assert f"simmodheli_DIR:PATH={simmodheli.get_cmake_dir()}" in cache  # the wheel's package
    assert f"simmodheli {simmodheli.__version__}: free fall" in proc.stdout
    assert "identical to the serial run: 8 of 8" in proc.stdout
    # the static library: nothing of the wheel to find at run time
    ldd = subprocess.run(["ldd", str(tmp_path / "build" / "example" / "simmodheli_example")],
                         capture_output=True, text=True, timeout=60)
    assert "simmodheli" not in ldd.stdout
