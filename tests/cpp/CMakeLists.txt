find_package(GTest)
if(NOT GTest_FOUND)
  message(FATAL_ERROR "SIMMODHELI_BUILD_TESTS=ON needs GoogleTest (Debian: libgtest-dev); "
                      "configure with -DSIMMODHELI_BUILD_TESTS=OFF to build without the tests")
endif()
include(GoogleTest)

add_executable(simmodheli_cpp_tests
  test_accuracy.cpp
  test_batch.cpp
  test_controller.cpp
  test_drivetrain.cpp
  test_dynamic_inflow.cpp
  test_ground.cpp
  test_dryden.cpp
  test_helicopter.cpp
  test_inflow.cpp
  test_integrator.cpp
  test_integrator_contract.cpp
  test_matvec.cpp
  test_step_doubling.cpp
  test_interrupts.cpp
  test_rk4_integrator.cpp
  test_exponential_integrator.cpp
  test_adaptive_exponential_integrator.cpp
  test_parameters.cpp
  test_rigid_body.cpp
  test_servo.cpp
  test_simulation.cpp
  test_simulator_batch.cpp
  test_simulator_batch_etdrk4.cpp
  test_state_table.cpp
  test_trim.cpp
  test_wind_interpolation.cpp
)
target_link_libraries(simmodheli_cpp_tests PRIVATE simmodheli::simmodheli GTest::gtest GTest::gtest_main)
gtest_discover_tests(simmodheli_cpp_tests DISCOVERY_TIMEOUT 60)

# Its own executable: it replaces the global operator new/delete and the malloc family
# to count allocations, which must not leak into the other tests. Off in the sanitizer
# build (CMakePresets.json "sanitize"), whose runtime replaces malloc itself.
option(SIMMODHELI_BUILD_ALLOCATION_TESTS "Build the allocation-counting test (not with sanitizers)" ON)
if(SIMMODHELI_BUILD_ALLOCATION_TESTS)
  add_executable(simmodheli_no_allocation_tests test_no_allocation.cpp)
  target_link_libraries(simmodheli_no_allocation_tests PRIVATE simmodheli::simmodheli GTest::gtest GTest::gtest_main)
  gtest_discover_tests(simmodheli_no_allocation_tests DISCOVERY_TIMEOUT 60)
endif()

# `cmake --install` of this build tree into a scratch prefix, then a separate CMake project
# linking the installed library through find_package (consumer_test.cmake): the example's
# files are compiled, the library is not built again. A machine without GoogleTest is
# covered by tests/python/test_cmake_configure.py, the wheel's copy by test_cpp_from_wheel.py.
add_test(NAME installed_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DEXAMPLE_DIR=${PROJECT_SOURCE_DIR}/examples/cpp
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
    -DBUILD_TYPE=$<CONFIG>
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)
set_tests_properties(installed_package_consumer PROPERTIES TIMEOUT 900)

# The FMU: its variable table, the instance logic, and the binary through dlopen.
if(SIMMODHELI_BUILD_FMU)
  add_executable(simmodheli_fmu_tests test_fmu.cpp)
  target_include_directories(simmodheli_fmu_tests PRIVATE ${PROJECT_SOURCE_DIR}/third_party/fmi2)
  target_compile_definitions(simmodheli_fmu_tests PRIVATE
    SIMMODHELI_FMU_BINARY="$<TARGET_FILE:simmodheli_fmu>"
    SIMMODHELI_FMU_RESOURCES="file://$<TARGET_FILE_DIR:simmodheli_fmu>/../../resources")
  target_link_libraries(simmodheli_fmu_tests PRIVATE simmodheli::simmodheli GTest::gtest GTest::gtest_main ${CMAKE_DL_LIBS})
  add_dependencies(simmodheli_fmu_tests simmodheli_fmu_archive)
  gtest_discover_tests(simmodheli_fmu_tests DISCOVERY_TIMEOUT 60)
endif()
