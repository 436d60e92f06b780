find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

# No link-time optimisation of the module (pybind11 adds it by default): the bindings are
# thin wrappers of the library, whose objects are not LTO objects, and the LTO link alone
# took about 20 s of wall time, a third of the module's build (docs/development.md).
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
pybind11_add_module(_core
  module.cpp
  errors.cpp
  integrator.cpp
  parameters.cpp
  rigid_body.cpp
  helicopter.cpp
  simulation.cpp
  trim.cpp
  control.cpp
  closed_form.cpp
  simulator_batch.cpp
  wind.cpp
  fmu.cpp
  run_batch.cpp
)
# A unity build in two units of seven files: each binding file alone spends most of its 6 to
# 39 s of compile CPU on pybind11's headers and its templates, which two units instantiate
# once each instead of fourteen times (docs/development.md, build times).
set_target_properties(_core PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 7)
target_link_libraries(_core PRIVATE simmodheli::simmodheli)
target_compile_definitions(_core PRIVATE SIMMODHELI_VERSION_INFO="${PROJECT_VERSION}")
install(TARGETS _core LIBRARY DESTINATION simmodheli COMPONENT python)

# Typed stubs (PEP 561) of the module just built, by pybind11-stubgen through
# generate_stubs.py, installed beside it: they cannot drift from the bindings
# (docs/development.md). On in the Python package's build (pybind11-stubgen and numpy are
# build requirements); elsewhere on when pybind11-stubgen is importable.
if(SKBUILD)
  set(_default_stubs ON)
else()
  execute_process(COMMAND "${Python_EXECUTABLE}" -c "import pybind11_stubgen, numpy"
                  RESULT_VARIABLE _stubgen_missing OUTPUT_QUIET ERROR_QUIET)
  if(_stubgen_missing)
    set(_default_stubs OFF)
  else()
    set(_default_stubs ON)
  endif()
endif()
option(SIMMODHELI_BUILD_STUBS "Generate the typed stubs of simmodheli._core (needs pybind11-stubgen, numpy)"
       ${_default_stubs})
if(SIMMODHELI_BUILD_STUBS)
  set(_stubs "${CMAKE_CURRENT_BINARY_DIR}/stubs")
  add_custom_command(
    OUTPUT "${_stubs}/simmodheli/_core/__init__.pyi"
    COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/generate_stubs.py"
            --module "$<TARGET_FILE:_core>" -o "${_stubs}"
    DEPENDS _core "${CMAKE_CURRENT_SOURCE_DIR}/generate_stubs.py"
    COMMENT "Generating the typed stubs of simmodheli._core (pybind11-stubgen)"
    VERBATIM)
  add_custom_target(simmodheli_stubs ALL DEPENDS "${_stubs}/simmodheli/_core/__init__.pyi")
  install(DIRECTORY "${_stubs}/simmodheli/_core" DESTINATION simmodheli COMPONENT python)
endif()
