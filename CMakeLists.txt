cmake_minimum_required(VERSION 3.18)

# One version for C++ and Python: read it from pyproject.toml.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" _version_line
     REGEX "^version *= *\"[0-9]+\\.[0-9]+\\.[0-9]+\"")
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" SIMMODHELI_VERSION "${_version_line}")
if(NOT SIMMODHELI_VERSION)
  message(FATAL_ERROR "could not read the version from pyproject.toml")
endif()

project(simmodheli VERSION ${SIMMODHELI_VERSION} LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The C++ tests are on by default only in a top-level build on a machine with GoogleTest
# (libgtest-dev): a plain `cmake -S . -B build && cmake --build build && cmake --install
# build` works without it, and a parent project embedding this one does not build them.
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  set(_top_level ON)
else()
  set(_top_level OFF)
endif()
if(SKBUILD)
  set(_default_python ON)
  set(_default_tests OFF)
  set(_default_shared OFF)
else()
  set(_default_python OFF)
  set(_default_tests OFF)
  if(_top_level AND NOT DEFINED SIMMODHELI_BUILD_TESTS)
    find_package(GTest QUIET)
    if(GTest_FOUND)
      set(_default_tests ON)
    else()
      message(STATUS "simmodheli: GoogleTest not found, the C++ tests are off "
                     "(install libgtest-dev, or pass -DSIMMODHELI_BUILD_TESTS=ON to require them)")
    endif()
  endif()
  set(_default_shared ON)
endif()
option(SIMMODHELI_BUILD_PYTHON "Build the pybind11 module simmodheli._core" ${_default_python})
option(SIMMODHELI_BUILD_TESTS "Build the C++ tests (GoogleTest, ctest)" ${_default_tests})
option(BUILD_SHARED_LIBS "Build libsimmodheli as a shared library" ${_default_shared})
option(SIMMODHELI_BUILD_BENCH "Build the benchmarks in bench/ (bench/run.sh)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode arkode sunnonlinsolfixedpoint nvecserial sunmatrixdense sunlinsoldense)

# The FMU binary needs SUNDIALS' static archives and a linux64 target (ELF, x86_64).
if(TARGET SUNDIALS::cvode_static AND TARGET SUNDIALS::arkode_static AND CMAKE_SYSTEM_NAME STREQUAL "Linux"
   AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(_default_fmu ON)
else()
  set(_default_fmu OFF)
endif()
option(SIMMODHELI_BUILD_FMU "Build the FMI 2.0 Co-Simulation FMU (cpp/src/interop/fmu)" ${_default_fmu})

add_subdirectory(cpp)

if(SIMMODHELI_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()

if(SIMMODHELI_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(SIMMODHELI_BUILD_BENCH)
  add_subdirectory(bench)
endif()
