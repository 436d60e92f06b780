include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Where the C++ package (component cpp) is installed: the usual prefix layout, or, in the
# Python wheel (scikit-build-core), inside the package as pybind11 does, so that
# `python -m simmodheli --cmakedir` finds it in site-packages. Every destination is relative:
# the exported targets locate the headers and the library from their own folder.
if(SKBUILD)
  set(SIMMODHELI_INSTALL_INCLUDEDIR simmodheli/include)
  set(SIMMODHELI_INSTALL_LIBDIR simmodheli/lib)
  set(SIMMODHELI_INSTALL_CMAKEDIR simmodheli/cmake)
else()
  set(SIMMODHELI_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR})
  set(SIMMODHELI_INSTALL_LIBDIR ${CMAKE_INSTALL_LIBDIR})
  set(SIMMODHELI_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/simmodheli)
endif()

configure_file(include/simmodheli/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/simmodheli/version.hpp @ONLY)

# The library's objects, compiled once (position independent) and linked into the library
# and, with static SUNDIALS, into the FMU binary (src/interop/fmu).
add_library(simmodheli_objects OBJECT
  src/errors.cpp
  src/components/inflow.cpp
  src/components/dryden.cpp
  src/components/rigid_body.cpp
  src/model/helicopter.cpp
  src/model/jacobian_paper.cpp
  src/model/jacobian_one_extension.cpp
  src/model/jacobian_full.cpp
  src/parameters/helicopter_parameters.cpp
  src/parameters/xcell60_parameters.cpp
  src/model/state_table.cpp
  src/simulation/accuracy.cpp
  src/numerics/integrator.cpp
  src/numerics/make_integrator.cpp
  src/numerics/sundials_support.cpp
  src/numerics/cvode_integrator.cpp
  src/numerics/arkode_integrator.cpp
  src/numerics/fixed_step_integrator.cpp
  src/numerics/rk4_integrator.cpp
  src/numerics/matvec.cpp
  src/numerics/etdrk4_step.cpp
  src/numerics/exponential_integrator.cpp
  src/numerics/adaptive_exponential_integrator.cpp
  src/numerics/linear_part.cpp
  src/numerics/phi_functions.cpp
  src/simulation/simulation.cpp
  src/simulation/solver_settings.cpp
  src/control/closed_loop.cpp
  src/simulation/wind_interpolation.cpp
  src/analysis/trim.cpp
  src/control/controller.cpp
  src/batch/simulator_batch.cpp
  src/batch/thread_pool.cpp
  src/batch/run_batch.cpp
  src/batch/env_step.cpp
  src/batch/env_fleet.cpp
  src/interop/fmu_variables.cpp
  src/interop/fmu_slave.cpp
)
set_target_properties(simmodheli_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(simmodheli_objects PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_BINARY_DIR}/include)
target_compile_features(simmodheli_objects PUBLIC cxx_std_17)
find_package(Threads REQUIRED)  # the batch runner's thread pool
target_link_libraries(simmodheli_objects PUBLIC Eigen3::Eigen Threads::Threads PRIVATE SUNDIALS::cvode SUNDIALS::arkode)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(simmodheli_objects PRIVATE -Wall -Wextra -Wpedantic)
  # The library never reads errno: without it the compiler may treat sqrt, sin, cos as pure
  # (inlined sqrt, shared sin/cos of one angle), as clang does by default on Darwin.
  target_compile_options(simmodheli_objects PRIVATE -fno-math-errno)
  # The environments' arithmetic equals numpy's bit for bit: no fused multiply-adds.
  set_source_files_properties(src/batch/env_step.cpp src/batch/env_fleet.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
  # The exact Jacobians (the model in forward-mode AD: 26 directions for the paper's model,
  # more with the options) below -O3 in Release, measured (docs/development.md, build times):
  # -O2 runs a third faster than -O3 and compiles a quarter faster; -O1 compiles the paper's
  # and the one-extension units a quarter faster again and runs them as fast as -O2, but
  # not the full unit (the same compile time, its Jacobian a few per cent slower): -O2 there.
  set_source_files_properties(src/model/jacobian_paper.cpp src/model/jacobian_one_extension.cpp
                              PROPERTIES COMPILE_OPTIONS $<$<CONFIG:Release>:-O1>)
  set_source_files_properties(src/model/jacobian_full.cpp PROPERTIES COMPILE_OPTIONS $<$<CONFIG:Release>:-O2>)
endif()

add_library(simmodheli $<TARGET_OBJECTS:simmodheli_objects>)
add_library(simmodheli::simmodheli ALIAS simmodheli)
set_target_properties(simmodheli PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(simmodheli PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${SIMMODHELI_INSTALL_INCLUDEDIR}>)
target_compile_features(simmodheli PUBLIC cxx_std_17)
target_link_libraries(simmodheli
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE SUNDIALS::cvode SUNDIALS::arkode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)

if(SIMMODHELI_BUILD_FMU)
  add_subdirectory(src/interop/fmu)
endif()

# The installable, exported CMake package: find_package(simmodheli CONFIG). In the wheel the
# library is the static archive the Python module links (position independent): a program
# built from it needs no RPATH into site-packages, only SUNDIALS, found by the package config.
install(TARGETS simmodheli EXPORT simmodheliTargets
  ARCHIVE DESTINATION ${SIMMODHELI_INSTALL_LIBDIR} COMPONENT cpp
  LIBRARY DESTINATION ${SIMMODHELI_INSTALL_LIBDIR} COMPONENT cpp
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT cpp)
install(DIRECTORY include/simmodheli DESTINATION ${SIMMODHELI_INSTALL_INCLUDEDIR}
  COMPONENT cpp FILES_MATCHING PATTERN "*.hpp")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/simmodheli/version.hpp
  DESTINATION ${SIMMODHELI_INSTALL_INCLUDEDIR}/simmodheli COMPONENT cpp)
install(EXPORT simmodheliTargets NAMESPACE simmodheli:: DESTINATION ${SIMMODHELI_INSTALL_CMAKEDIR}
  COMPONENT cpp)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/simmodheliConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/simmodheliConfig.cmake INSTALL_DESTINATION ${SIMMODHELI_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/simmodheliConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/simmodheliConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/simmodheliConfigVersion.cmake
  DESTINATION ${SIMMODHELI_INSTALL_CMAKEDIR} COMPONENT cpp)
