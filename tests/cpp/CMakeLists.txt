find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(simmodheli_cpp_tests
  test_helicopter.cpp
  test_inflow.cpp
  test_integrator.cpp
  test_parameters.cpp
  test_rigid_body.cpp
)
target_link_libraries(simmodheli_cpp_tests PRIVATE simmodheli::simmodheli GTest::gtest GTest::gtest_main)
gtest_discover_tests(simmodheli_cpp_tests DISCOVERY_TIMEOUT 60)

# A separate CMake project links the installed library through find_package.
add_test(NAME installed_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DEXAMPLE_DIR=${PROJECT_SOURCE_DIR}/examples/cpp
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
    -DBUILD_TYPE=$<CONFIG>
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)
set_tests_properties(installed_package_consumer PROPERTIES TIMEOUT 600)
