"""Where the installed package keeps its C++ package for CMake (pybind11's convention).

The wheel ships the C++ headers, the static library and the CMake package config under
``simmodheli/include``, ``simmodheli/lib`` and ``simmodheli/cmake``; a CMake project finds
them with ``find_package(simmodheli CONFIG)`` and
``-DCMAKE_PREFIX_PATH="$(python -m simmodheli --cmakedir)"`` (docs/cpp.md).
"""
from __future__ import annotations

from pathlib import Path

#: The package config's folder, relative to the package (pyproject.toml and
#: cpp/CMakeLists.txt install it there).
_CMAKE_SUBDIR = "cmake"


def get_cmake_dir() -> str:
    """The folder of ``simmodheliConfig.cmake`` in the installed package.

    Raises FileNotFoundError when the package has no C++ part there, as when it is
    imported from the source tree instead of an installed wheel."""
    folder = Path(__file__).resolve().parent / _CMAKE_SUBDIR
    config = folder / "simmodheliConfig.cmake"
    if not config.is_file():
        raise FileNotFoundError(
            f"no CMake package config at {config}: the C++ package is part of an installed "
            "wheel (pip install simmodheli, or scripts/install.sh), not of the source tree")
    return str(folder)
